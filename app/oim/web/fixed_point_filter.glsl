// The page's texture read for the OIM maps, in place of texture() in oim_pass.glsl: bilinear
// filtering as Mesa llvmpipe (the reference renderer of `oim shot` and of the golden images)
// filters an 8-bit texture: coordinates rounded to 1/256 texel, 8-bit weights, each lerp
// v0 + floor((w (v1 - v0) + 128) / 256) kept at 8 bits, the result an 8-bit texel. A browser's own float
// filter differs by up to half an LSB a pass, up to 3 LSB over six passes; this one matches.
// fixed_point_filter false (nearest or mip-mapped maps, the base colour): the browser's texture().
uniform bool fixed_point_filter;

int texel8(sampler2D map, ivec2 texel) {
    return int(texelFetch(map, texel, 0).r * 255.0 + 0.5);
}

int lerp8(int v0, int v1, int weight) {
    int product = weight * (v1 - v0) + 128;  // rounded, as SSSE3's pmulhrsw rounds it
    return v0 + (product >= 0 ? product / 256 : -((-product + 255) / 256));  // floor(product / 256)
}

vec4 page_texture(sampler2D map, vec2 uv) {
    if (!fixed_point_filter) return texture(map, uv);
    ivec2 size = textureSize(map, 0);
    ivec2 position = ivec2(floor(uv * vec2(size * 256) + 0.5)) - 128;  // in 1/256 texel, minus half a texel
    ivec2 weight = position & 255;
    ivec2 first = clamp((position - weight) / 256, ivec2(0), size - 1);
    ivec2 second = clamp((position - weight) / 256 + 1, ivec2(0), size - 1);
    int bottom = lerp8(texel8(map, first), texel8(map, ivec2(second.x, first.y)), weight.x);
    int top = lerp8(texel8(map, ivec2(first.x, second.y)), texel8(map, second), weight.x);
    float value = float(lerp8(bottom, top, weight.y)) / 255.0;
    return vec4(value, value, value, 1.0);
}
