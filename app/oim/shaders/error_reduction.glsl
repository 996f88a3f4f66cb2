#version 330 core
// The live error figures of the viewer, on the GPU: a tree of block reductions over the error of
// an 8-bit render against the float reference, so only one texel is read back, not the image.
// Each fragment folds a BLOCK x BLOCK block of its source into (max, sum of squares, count):
//   FROM_IMAGES: the source is the render and the reference; the error is per channel in LSB,
//                over the pixels the reference covers (alpha > 0.5, as the heatmap in pane.glsl);
//   otherwise:   the source is the previous level: max of .r, sums of .g and .b.
// BLOCK and LSB_PER_UNIT come from app/oim/gl/error_reduction.py.

#if defined VERTEX_SHADER
#include "fullscreen_triangle.glsl"

#elif defined FRAGMENT_SHADER
uniform sampler2D source;     // FROM_IMAGES: the 8-bit render; otherwise the previous level
uniform sampler2D reference;  // FROM_IMAGES: the float reference (RGBA32F, alpha = coverage)
out vec4 folded;              // (max error LSB, sum of squared channel errors LSB^2, pixels, 0)

void main() {
    ivec2 size = textureSize(source, 0);
    ivec2 first = ivec2(gl_FragCoord.xy) * BLOCK;
    float worst = 0.0, squares = 0.0, pixels = 0.0;
    for (int y = 0; y < BLOCK; ++y) {
        for (int x = 0; x < BLOCK; ++x) {
            ivec2 texel = first + ivec2(x, y);
            if (texel.x >= size.x || texel.y >= size.y) continue;
#if defined FROM_IMAGES
            vec4 expected = texelFetch(reference, texel, 0);
            if (expected.a <= 0.5) continue;
            vec3 error = abs(texelFetch(source, texel, 0).rgb - clamp(expected.rgb, 0.0, 1.0)) * LSB_PER_UNIT;
            worst = max(worst, max(error.r, max(error.g, error.b)));
            squares += dot(error, error);
            pixels += 1.0;
#else
            vec4 part = texelFetch(source, texel, 0);
            worst = max(worst, part.r);
            squares += part.g;
            pixels += part.b;
#endif
        }
    }
    folded = vec4(worst, squares, pixels, 0.0);
}
#endif
