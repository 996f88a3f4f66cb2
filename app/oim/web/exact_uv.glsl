// The page's map coordinate: interpolated across the triangle from its three corners, per pixel,
// in place of the rasteriser's own interpolation. Browsers interpolate with their own sub-pixel
// snapping; llvmpipe (oim shot) evaluates float plane equations at the pixel centre. Where a map
// changes fast, the difference moves the 8-bit filter's weights by a step and the pass by 1 LSB;
// this computes the plane equations' value itself, perspective-correct, from the float corners
// (the atlas coordinate of the maps, or the base colour's for the eighth pass).
#if defined VERTEX_SHADER
in vec3 corner_a;  // the triangle's corners, the same at each of its three vertices
in vec3 corner_b;
in vec3 corner_c;
in vec2 corner_uv_a;
in vec2 corner_uv_b;
in vec2 corner_uv_c;
in vec2 corner_texture_uv_a;  // the base colour's coordinates at the corners
in vec2 corner_texture_uv_b;
in vec2 corner_texture_uv_c;
flat out vec4 clip_a;
flat out vec4 clip_b;
flat out vec4 clip_c;
flat out vec2 uv_a;
flat out vec2 uv_b;
flat out vec2 uv_c;
void page_corners() {
    clip_a = model_view_projection * vec4(corner_a, 1.0);
    clip_b = model_view_projection * vec4(corner_b, 1.0);
    clip_c = model_view_projection * vec4(corner_c, 1.0);
    uv_a = use_texture_uv ? corner_texture_uv_a : corner_uv_a;
    uv_b = use_texture_uv ? corner_texture_uv_b : corner_uv_b;
    uv_c = use_texture_uv ? corner_texture_uv_c : corner_uv_c;
}

#elif defined FRAGMENT_SHADER
uniform vec2 viewport_size;
flat in vec4 clip_a;
flat in vec4 clip_b;
flat in vec4 clip_c;
flat in vec2 uv_a;
flat in vec2 uv_b;
flat in vec2 uv_c;

vec2 corner_window(vec4 clip) {
    return (clip.xy / clip.w * 0.5 + 0.5) * viewport_size;
}

float edge_function(vec2 p, vec2 v0, vec2 v1) {
    return (v1.x - v0.x) * (p.y - v0.y) - (v1.y - v0.y) * (p.x - v0.x);
}

vec2 exact_map_uv() {
    vec2 a = corner_window(clip_a), b = corner_window(clip_b), c = corner_window(clip_c), p = gl_FragCoord.xy;
    float la = edge_function(p, b, c) / edge_function(a, b, c);
    float lb = edge_function(p, c, a) / edge_function(b, c, a);
    vec3 weights = vec3(la / clip_a.w, lb / clip_b.w, (1.0 - la - lb) / clip_c.w);
    return (weights.x * uv_a + weights.y * uv_b + weights.z * uv_c) / (weights.x + weights.y + weights.z);
}
#endif
