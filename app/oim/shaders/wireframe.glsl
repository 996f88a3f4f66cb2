#version 330 core
// The tessellation drawn over a render: the mesh once as depth only (pushed back by a polygon
// offset), then its triangles' edges as lines that pass the depth test where they are in front.
// LINE_COLOUR (r, g, b, a) comes from Python (app/oim/gl/wireframe.py).

#if defined VERTEX_SHADER
uniform mat4 model_view_projection;
in vec3 in_position;
void main() {
    gl_Position = model_view_projection * vec4(in_position, 1.0);
}

#elif defined FRAGMENT_SHADER
out vec4 frag_colour;
void main() {
    frag_colour = vec4(LINE_COLOUR);
}
#endif
