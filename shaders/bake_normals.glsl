#version 330 core
// Rasterise the mesh in UV space: each texel gets the renormalised object-space normal there.

#if defined VERTEX_SHADER
in vec2 in_uv;
in vec3 in_normal;
in vec3 in_face_normal;
in vec3 in_position;
out vec3 surface_normal;
out vec3 surface_position;
flat out vec3 face_normal;
void main() {
    gl_Position = vec4(in_uv * 2.0 - 1.0, 0.0, 1.0);
    surface_normal = in_normal;
    surface_position = in_position;
    face_normal = in_face_normal;
}

#elif defined FRAGMENT_SHADER
in vec3 surface_normal;
in vec3 surface_position;
flat in vec3 face_normal;
layout(location = 0) out vec4 texel;
layout(location = 1) out vec4 texel_position;  // where the texel lies on the surface: high-to-low rays start there
void main() {
    texel_position = vec4(surface_position, 1.0);
    // Opposite vertex normals can interpolate to zero inside a triangle: use its face normal there.
    float len = length(surface_normal);
    vec3 normal = len > 1e-6 ? surface_normal / len : face_normal;
    texel = vec4(normal, 1.0);  // alpha 1 marks a covered texel for the dilation
}
#endif
