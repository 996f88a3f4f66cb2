#version 330 core
// A point light's vertex weight as the OIM pass interpolates it, written out in float for the CPU
// model (the interpolated vertex colour each pixel's pass multiplies by: gl/scene.py, local_lights.py).

#if defined VERTEX_SHADER
uniform mat4 model_view_projection;
in vec3 in_position;
in float in_vertex_weight;
out float vertex_weight;
void main() {
    gl_Position = model_view_projection * vec4(in_position, 1.0);
    vertex_weight = in_vertex_weight;
}

#elif defined FRAGMENT_SHADER
in float vertex_weight;
out vec4 frag_colour;
void main() {
    frag_colour = vec4(vertex_weight, 0.0, 0.0, 1.0);
}
#endif
