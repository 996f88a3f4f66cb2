#version 330 core
// The dot3 strategy, one pass of ARB_texture_env_dot3 (2001, after EXT_texture_env_dot3, 2000):
// stage 0 DOT3_RGB of the RGB normal map, (N + 1) / 2, with the light given as a colour, (L + 1) / 2:
// 4((r - .5)(lr - .5) + (g - .5)(lg - .5) + (b - .5)(lb - .5)), clamped to [0, 1] and stored in
// 8 bits at 8-bit precision (the combiner's result register); stage 1 MODULATE by Cl Cd; the
// framebuffer then adds the fragment. Float precisions keep the dot in float and clamp it at 0 once.
// EIGHT_BIT_STAGES comes from Python (core/lighting/strategies.py).

#if defined VERTEX_SHADER
#include "atlas_vertex.glsl"

#elif defined FRAGMENT_SHADER
uniform sampler2D normal_map;   // RGB: (N + 1) / 2, 8 bits at 8bit and 16f
uniform vec3 light_as_colour;   // (L + 1) / 2, rounded to 8 bits on the CPU where colours are
uniform vec3 dot3_colour;       // Cl Cd, scaled with the plan
// Two-sided lighting: a back face is lit as a front face by the light negated, (-L + 1) / 2
// ((-N).L = N.(-L)), rounded as light_as_colour is.
uniform vec3 back_light_as_colour;
uniform bool two_sided;
in vec2 map_uv;
out vec4 frag_colour;
void main() {
    vec3 normal = texture(normal_map, map_uv).rgb;
    vec3 light = two_sided && !gl_FrontFacing ? back_light_as_colour : light_as_colour;
    float dot3 = 4.0 * dot(normal - 0.5, light - 0.5);
#if EIGHT_BIT_STAGES
    dot3 = roundEven(clamp(dot3, 0.0, 1.0) * 255.0) / 255.0;
#else
    dot3 = max(dot3, 0.0);
#endif
    frag_colour = vec4(dot3 * dot3_colour, 0.0);
}
#endif
