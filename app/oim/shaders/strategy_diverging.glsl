#version 330 core
// The accumulation buffer of the accum strategy in the pass strip: its signed value (whole steps of
// 1 / ACCUM_ONE, the channels' mean) in a diverging colour map: orange for positive, blue for
// negative, black at 0, full colour at +-1. ACCUM_ONE comes from Python (core/lighting/strategies.py).

#if defined VERTEX_SHADER
#include "fullscreen_triangle.glsl"

#elif defined FRAGMENT_SHADER
uniform sampler2D source;
out vec4 frag_colour;
void main() {
    vec3 value = texelFetch(source, ivec2(gl_FragCoord.xy), 0).rgb / ACCUM_ONE;
    float signed_value = clamp((value.r + value.g + value.b) / 3.0, -1.0, 1.0);
    vec3 positive = vec3(1.0, 0.6, 0.2);
    vec3 negative = vec3(0.25, 0.55, 1.0);
    frag_colour = vec4(signed_value >= 0.0 ? positive * signed_value : negative * -signed_value, 1.0);
}
#endif
