#version 330 core
// One pass, float: rebuild N from the six maps (N_i = N_i+ - N_i-) and light it with the shared
// lighting include. Not OIM (it has the dot product); it reads the same maps, so comparing it with
// OIM separates the error of the maps from the error of the multipass blending arithmetic.
#include "lighting.glsl"

#if defined VERTEX_SHADER
#include "atlas_vertex.glsl"

#elif defined FRAGMENT_SHADER
uniform sampler2D illumination_maps[6];
uniform vec3 material_colour;
uniform vec3 ambient_colour;
uniform bool two_sided;
in vec2 map_uv;
out vec4 frag_colour;
void main() {
    vec3 normal = vec3(texture(illumination_maps[0], map_uv).r - texture(illumination_maps[1], map_uv).r,
                       texture(illumination_maps[2], map_uv).r - texture(illumination_maps[3], map_uv).r,
                       texture(illumination_maps[4], map_uv).r - texture(illumination_maps[5], map_uv).r);
    if (two_sided && !gl_FrontFacing) normal = -normal;
    frag_colour = vec4(lit_colour(normal, material_colour, ambient_colour), 1.0);  // no base colour: the maps alone
}
#endif
