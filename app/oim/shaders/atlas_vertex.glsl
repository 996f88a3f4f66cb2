// The vertex stage of the one-pass programs that read the maps at the atlas UV (the float maps-dot
// pass, the strategies' draws, the UV and level read-back): the mesh with the frame's matrix.
uniform mat4 model_view_projection;
in vec3 in_position;
in vec2 in_uv;
out vec2 map_uv;
void main() {
    gl_Position = model_view_projection * vec4(in_position, 1.0);
    map_uv = in_uv;
}
