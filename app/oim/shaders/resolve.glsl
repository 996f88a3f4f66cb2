#version 330 core
// Copy a float render target into an 8-bit one. A float target does not clamp, so the max(0, .)
// that fixed point gives the subtractive OIM passes for free is applied here, explicitly.
// With several lights the same program adds each light's clamped result into the sum (ceiling
// then lets values above 1 through; the final resolve clamps them).

#if defined VERTEX_SHADER
#include "fullscreen_triangle.glsl"

#elif defined FRAGMENT_SHADER
uniform sampler2D source;
uniform float ceiling;
out vec4 frag_colour;
void main() {
    frag_colour = clamp(texelFetch(source, ivec2(gl_FragCoord.xy), 0), 0.0, ceiling);
}
#endif
