#version 330 core
// Rasterise the mesh in UV space: each texel gets the renormalised object-space normal there.

#if defined VERTEX_SHADER
in vec2 in_uv;
in vec3 in_normal;
in vec3 in_face_normal;
in vec3 in_position;
in vec3 in_barycentric;  // of this corner in the triangle as unwrapped (outside it for a grown corner)
in vec3 in_altitude;  // the triangle's heights over its three edges, in UV units
out vec3 surface_normal;
out vec3 surface_position;
out vec3 barycentric;
flat out vec3 face_normal;
flat out vec3 altitude;
void main() {
    gl_Position = vec4(in_uv * 2.0 - 1.0, 0.0, 1.0);
    surface_normal = in_normal;
    surface_position = in_position;
    barycentric = in_barycentric;
    face_normal = in_face_normal;
    altitude = in_altitude;
}

#elif defined FRAGMENT_SHADER
in vec3 surface_normal;
in vec3 surface_position;
in vec3 barycentric;
flat in vec3 face_normal;
flat in vec3 altitude;
// The farthest a grown triangle reaches beyond its edges, in UV units: depth 1 there.
uniform float grown_reach;
layout(location = 0) out vec4 texel;
layout(location = 1) out vec4 texel_position;  // where the texel lies on the surface: high-to-low rays start there
void main() {
    // Depth is how far outside its own triangle the texel lies: 0 inside, so where grown triangles
    // overlap the nearest triangle's extrapolation is kept, not the last one drawn (a triangle
    // one row in from a chart's border reached past it, its normal extrapolated across three texels).
    vec3 outside = -barycentric * altitude;
    gl_FragDepth = clamp(max(max(outside.x, outside.y), outside.z) / grown_reach, 0.0, 1.0);
    texel_position = vec4(surface_position, 1.0);
    // Opposite vertex normals can interpolate to zero inside a triangle: use its face normal there.
    float len = length(surface_normal);
    vec3 normal = len > 1e-6 ? surface_normal / len : face_normal;
    texel = vec4(normal, 1.0);  // alpha 1 marks a covered texel for the dilation
}
#endif
