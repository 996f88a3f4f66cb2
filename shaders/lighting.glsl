// Diffuse light from one directional source: C = max(0, N.L) Cl Cd  (Equation 1 of the OIM draft),
// plus an ambient term Ca Cd. Included by the per-vertex and the per-pixel reference programs, so
// they differ only in where this is evaluated. The OIM programs never include it: they have no
// dot product at all.
vec3 diffuse_directional(vec3 normal, vec3 light_direction, vec3 light_colour, vec3 material_colour) {
    return max(dot(normal, light_direction), 0.0) * light_colour * material_colour;
}

vec3 lit_colour(vec3 normal, vec3 light_direction, vec3 light_colour, vec3 material_colour, vec3 ambient_colour) {
    return ambient_colour * material_colour + diffuse_directional(normal, light_direction, light_colour, material_colour);
}
