#version 330 core
// The accum strategy's glAccum steps as full-screen programs (the term itself is drawn into a
// colour buffer by the blend pass program, oim_pass.glsl). The accumulation buffer is modelled in an
// RGBA32F target holding whole steps of 1 / ACCUM_ONE (16 bits signed: 1.0 is 32767 steps), which a
// float32 holds exactly, so blending ONE, ONE adds them exactly as fixed point would:
//   RETURN_STEP 0, GL_ACCUM: round(value x colour buffer x ACCUM_ONE), value = +-w, blended ONE, ONE
//     into the accumulation target;
//   RETURN_STEP 1, GL_RETURN: accumulation / ACCUM_ONE x gain, clamped to [0, ceiling] (1 for an
//     8-bit target, which then rounds; a float target keeps values above 1 for the final resolve),
//     written over the target with blending off, as GL_RETURN replaces the colour buffer.
// A real 16-bit buffer saturates (the spec leaves values outside [-1, 1] undefined); a scaled plan
// stays within it up to the maps' rounding (docs/strategies.md). ACCUM_ONE and RETURN_STEP come from Python.

#if defined VERTEX_SHADER
#include "fullscreen_triangle.glsl"

#elif defined FRAGMENT_SHADER
uniform sampler2D source;  // GL_ACCUM: the colour buffer; GL_RETURN: the accumulation
uniform float accumulate_value;
uniform float return_gain;
uniform float ceiling;
out vec4 frag_colour;
void main() {
    vec3 texel = texelFetch(source, ivec2(gl_FragCoord.xy), 0).rgb;
#if RETURN_STEP
    frag_colour = vec4(clamp(texel / ACCUM_ONE * return_gain, 0.0, ceiling), 0.0);
#else
    frag_colour = vec4(roundEven(texel * (accumulate_value * ACCUM_ONE)), 0.0);
#endif
}
#endif
