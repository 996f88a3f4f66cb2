#version 330 core
// Writes, for each pixel, the six illumination-map values the OIM passes would read there, with
// the same sampler state. The CPU emulator takes these texels and replays the blending arithmetic.

#if defined VERTEX_SHADER
uniform mat4 model_view_projection;
in vec3 in_position;
in vec2 in_uv;
in vec2 in_texture_uv;
out vec2 map_uv;
out vec2 texture_uv;
void main() {
    gl_Position = model_view_projection * vec4(in_position, 1.0);
    map_uv = in_uv;
    texture_uv = in_texture_uv;
}

#elif defined FRAGMENT_SHADER
uniform sampler2D illumination_maps[6];
uniform sampler2D base_colour;
uniform bool two_sided;  // a back face reads each map's partner (Nx- for Nx+), as the OIM pass does
in vec2 map_uv;
in vec2 texture_uv;
layout(location = 0) out vec4 maps_0123;
layout(location = 1) out vec4 maps_45;
layout(location = 2) out vec4 base_colour_texel;
void main() {
    base_colour_texel = texture(base_colour, texture_uv);
    vec4 maps_0123_read = vec4(texture(illumination_maps[0], map_uv).r, texture(illumination_maps[1], map_uv).r,
                               texture(illumination_maps[2], map_uv).r, texture(illumination_maps[3], map_uv).r);
    vec2 maps_45_read = vec2(texture(illumination_maps[4], map_uv).r, texture(illumination_maps[5], map_uv).r);
    bool partner = two_sided && !gl_FrontFacing;
    maps_0123 = partner ? maps_0123_read.yxwz : maps_0123_read;
    maps_45 = vec4(partner ? maps_45_read.yx : maps_45_read, partner ? 1.0 : 0.0, 1.0);  // z: a back face, lit two-sided
}
#endif
