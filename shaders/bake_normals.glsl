#version 330 core
// Rasterise the mesh in UV space: each texel gets the renormalised object-space normal there.

#if defined VERTEX_SHADER
in vec2 in_uv;
in vec3 in_normal;
in vec3 in_face_normal;
out vec3 surface_normal;
flat out vec3 face_normal;
void main() {
    gl_Position = vec4(in_uv * 2.0 - 1.0, 0.0, 1.0);
    surface_normal = in_normal;
    face_normal = in_face_normal;
}

#elif defined FRAGMENT_SHADER
in vec3 surface_normal;
flat in vec3 face_normal;
out vec4 texel;
void main() {
    // Opposite vertex normals can interpolate to zero inside a triangle: use its face normal there.
    float len = length(surface_normal);
    vec3 normal = len > 1e-6 ? surface_normal / len : face_normal;
    texel = vec4(normal, 1.0);  // alpha 1 marks a covered texel for the dilation
}
#endif
