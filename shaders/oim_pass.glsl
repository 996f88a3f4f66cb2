#version 330 core
// One OIM pass: the illumination map times the pass colour |Li| Cl Cd, nothing else (GL_MODULATE).
// The sign of Li is not here: it selects the blend equation (add or reverse-subtract) on the CPU.

#if defined VERTEX_SHADER
uniform mat4 model_view_projection;
uniform bool use_texture_uv;  // the colour-texture pass reads the material's UVs, the others the atlas
in vec3 in_position;
in vec2 in_uv;
in vec2 in_texture_uv;
out vec2 map_uv;
void main() {
    gl_Position = model_view_projection * vec4(in_position, 1.0);
    map_uv = use_texture_uv ? in_texture_uv : in_uv;
}

#elif defined FRAGMENT_SHADER
uniform sampler2D illumination_map;  // one of Nx+ ... Nz- (grey: swizzled RRR1), or the base colour
uniform vec3 pass_colour;
in vec2 map_uv;
out vec4 frag_colour;
void main() {
    // Alpha 0: blending leaves the target's alpha alone; coverage is read from depth instead.
    frag_colour = vec4(texture(illumination_map, map_uv).rgb * pass_colour, 0.0);
}
#endif
