#version 330 core
// Show rendered panes in the window: one texture, or two split by the wipe divider, or the error
// heatmap of one render against the float reference (its ramp and scale come from Python).
// SHOW (0 one image, 1 wipe, 2 heatmap) is a define, one program each: on llvmpipe a branch on a
// uniform still costs every pixel, and this shader fills the window's panes every frame.

#if defined VERTEX_SHADER
#include "fullscreen_triangle.glsl"

#elif defined FRAGMENT_SHADER
uniform sampler2D left_image;
uniform sampler2D right_image;   // the wipe's second mode; the reference (float) for a heatmap
uniform float divider;           // wipe: fraction of the pane width
uniform float full_scale_lsb;    // heatmap: error shown white
uniform vec3 ramp[RAMP_SIZE];    // heatmap colours, black to white, from app/oim/core/metrics.py
uniform vec3 background;
in vec2 uv;
out vec4 frag_colour;

vec3 heat(float error_lsb) {
    float scaled = clamp(error_lsb / full_scale_lsb, 0.0, 1.0) * float(RAMP_SIZE - 1);
    int low = min(int(scaled), RAMP_SIZE - 2);
    return mix(ramp[low], ramp[low + 1], scaled - float(low));
}

void main() {
    vec4 left = texture(left_image, uv);
#if SHOW == 1
    frag_colour = uv.x < divider ? left : texture(right_image, uv);
    if (abs(uv.x - divider) < 0.002) frag_colour = vec4(1.0, 0.85, 0.2, 1.0);
#elif SHOW == 2
    vec4 reference = texture(right_image, uv);
    bool covered = reference.a > 0.5;
    vec3 error = abs(left.rgb - clamp(reference.rgb, 0.0, 1.0)) * 255.0;
    frag_colour = vec4(covered ? heat(max(error.r, max(error.g, error.b))) : background, 1.0);
#else
    frag_colour = left;
#endif
}
#endif
