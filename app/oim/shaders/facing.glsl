#version 330 core
// A diagnostic, not a mode: 1 where the lit normal faces away from every light and from the
// camera, 0 elsewhere. On a closed surface seen from outside almost no pixel does both; most
// pixels doing both means faces wound inward or normals pointing in, which light the model black.
#include "lighting.glsl"

#if defined VERTEX_SHADER
uniform mat4 model_view_projection;
in vec3 in_position;
in vec3 in_normal;
out vec3 surface_normal;
out vec3 surface_position;
void main() {
    gl_Position = model_view_projection * vec4(in_position, 1.0);
    surface_normal = in_normal;
    surface_position = in_position;
}

#elif defined FRAGMENT_SHADER
uniform vec3 eye;  // the camera, in object space
uniform bool two_sided;
in vec3 surface_normal;
in vec3 surface_position;
out vec4 frag_colour;
void main() {
    vec3 normal = two_sided && !gl_FrontFacing ? -normalize(surface_normal) : normalize(surface_normal);
    vec3 lit = lit_colour(normal, vec3(1.0), vec3(0.0));
    bool away = max(lit.r, max(lit.g, lit.b)) <= 0.0 && dot(normal, eye - surface_position) < 0.0;
    frag_colour = vec4(away ? 1.0 : 0.0, 0.0, 0.0, 1.0);
}
#endif
