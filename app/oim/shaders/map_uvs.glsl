#version 400 core
// Writes, for each pixel, the atlas UV the OIM passes read the maps at, and the level of detail
// the GPU chooses there for a map (textureQueryLod): the CPU samples the stored maps itself from
// these, so that a fault of the GL sampler shows as a difference from the CPU's sample.

#if defined VERTEX_SHADER
#include "atlas_vertex.glsl"

#elif defined FRAGMENT_SHADER
uniform sampler2D illumination_map;  // any of the six: they share size and sampler state
in vec2 map_uv;
out vec4 uv_and_level;
void main() {
    uv_and_level = vec4(map_uv, textureQueryLod(illumination_map, map_uv));
}
#endif
