"""Texture sampling on the CPU: the six stored maps read as GL's nearest, bilinear and trilinear
filters read them, at the atlas UVs (and mip levels) of each pixel (GL-free).

The emulator's texels come from here rather than from the GPU's own sampler, so that a sampler
fault (nearest drawing bilinear, mip levels built and never read) shows as a difference.
Addressing is clamp-to-edge (the maps do not repeat); row 0 of a map is at v = 0.
"""

from __future__ import annotations

import numpy as np

from oim.defaults import FILTERINGS

# llvmpipe interpolates 8-bit textures with fixed-point weights of this many bits (the sub-texel
# position is rounded to 1/256 of a texel): modelled so, the CPU's bilinear texel equals the GPU's.
WEIGHT_BITS = 8


# llvmpipe turns an 8-bit unorm k into a float as k x float32(1/255), which is not float32(k / 255)
# for 126 of the 256 levels (242: 0.9490197 against 0.9490196). A float32 sum a pass stores at 16f
# can sit within that ulp of a half-float boundary: modelled as k / 255, 28 pixels of the bunny at
# 256 x 256 over 16 lights and three filterings were 1 LSB off the GPU; modelled so, none.
UNORM8_STEP = np.float32(1.0 / 255.0)


def unorm8_to_float(levels: np.ndarray) -> np.ndarray:
    """What the GPU's sampler gives for 8-bit levels k (any integer array): k x float32(1/255), as float64."""
    return (np.asarray(levels).astype(np.float32) * UNORM8_STEP).astype(np.float64)


def texel_values(stored: np.ndarray) -> np.ndarray:
    """The maps as the sampler reads them, float64: an 8-bit unorm k is unorm8_to_float(k), a float is itself."""
    stored = np.asarray(stored)
    return unorm8_to_float(stored) if stored.dtype == np.uint8 else stored.astype(np.float64)


def mip_levels(stored: np.ndarray, max_level: int) -> list[np.ndarray]:
    """Levels 0 ... max_level of (6, S, S) stored maps, each from the one before as glGenerateMipmap
    makes it on llvmpipe: the bilinear filter at the centre of each 2 x 2 texels (for 8-bit maps
    two rounded fixed-point lerps of weight 1/2, measured equal to the GPU's levels at every
    texel; for float maps the mean), stored in the maps' format."""
    levels = [np.asarray(stored)]
    for _ in range(max_level):
        finer = levels[-1]
        size = finer.shape[-1] // 2
        if finer.dtype == np.uint8:
            quad = finer.astype(np.int64).reshape(finer.shape[0], size, 2, size, 2)
            half = 2 ** (WEIGHT_BITS - 1)
            rows = [_lerp_8bit(quad[:, :, row, :, 0], quad[:, :, row, :, 1], half) for row in (0, 1)]
            levels.append(_lerp_8bit(rows[0], rows[1], half).astype(np.uint8))
        else:
            mean = finer.astype(np.float64).reshape(finer.shape[0], size, 2, size, 2).mean(axis=(2, 4))
            levels.append(mean.astype(finer.dtype))
    return levels


def sample_nearest(stored: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """(6, N): the texel whose square holds each uv (N, 2)."""
    planes = texel_values(stored)
    size = planes.shape[-1]
    column, row = (np.clip(np.floor(uv[:, axis] * size), 0, size - 1).astype(np.int64) for axis in (0, 1))
    return planes[:, row, column]


def sample_bilinear(stored: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """(6, N): the four texels around each uv (N, 2) weighted by distance.

    8-bit maps as llvmpipe filters them, in fixed point: the weights rounded to 1/256, each lerp
    v0 + (w (v1 - v0) + 128) >> 8 rounded to 8 bits, along u first, then v (measured: this equals
    the GPU's texel at every pixel). Float maps with exact weights.
    """
    size = stored.shape[-1]
    position = uv * size - 0.5  # texel centres at (i + 0.5) / size
    low = np.floor(position)
    weight = position - low
    c0, r0 = np.clip(low, 0, size - 1).astype(np.int64).T
    c1, r1 = np.clip(low + 1, 0, size - 1).astype(np.int64).T
    if stored.dtype == np.uint8:
        planes = stored.astype(np.int64)
        wx, wy = (np.round(weight[:, axis] * 2**WEIGHT_BITS).astype(np.int64) for axis in (0, 1))
        top, bottom = _lerp_8bit(planes[:, r0, c0], planes[:, r0, c1], wx), _lerp_8bit(planes[:, r1, c0], planes[:, r1, c1], wx)
        return unorm8_to_float(_lerp_8bit(top, bottom, wy))
    planes = texel_values(stored)
    wx, wy = weight[:, 0], weight[:, 1]
    top = planes[:, r0, c0] * (1 - wx) + planes[:, r0, c1] * wx
    bottom = planes[:, r1, c0] * (1 - wx) + planes[:, r1, c1] * wx
    mixed: np.ndarray = top * (1 - wy) + bottom * wy
    return mixed


def _lerp_8bit(low: np.ndarray, high: np.ndarray, weight: np.ndarray) -> np.ndarray:
    """Fixed-point lerp of 8-bit values by a weight in 1/256ths, rounded."""
    lerped: np.ndarray = low + (((high - low) * weight + 2 ** (WEIGHT_BITS - 1)) >> WEIGHT_BITS)
    return lerped


def sample_trilinear(levels: list[np.ndarray], uv: np.ndarray, level: np.ndarray) -> np.ndarray:
    """(6, N): LINEAR_MIPMAP_LINEAR at mip `level` (N,) (the fractional level GL accesses, already
    clamped to the levels there are): bilinear in the two levels around it, mixed by its fraction
    (for 8-bit maps in fixed point, as bilinear is). At level 0 or below, bilinear on level 0."""
    level = np.clip(level, 0.0, len(levels) - 1)
    finer = np.floor(level).astype(np.int64)
    fraction = level - finer
    result = np.zeros((levels[0].shape[0], len(uv)))
    for index in np.unique(finer):
        here = finer == index
        value = sample_bilinear(levels[index], uv[here])
        if index + 1 < len(levels):
            coarser = sample_bilinear(levels[index + 1], uv[here])
            if levels[0].dtype == np.uint8:
                weight = np.floor(fraction[here] * 2**WEIGHT_BITS).astype(np.int64)  # truncated, unlike the bilinear weights (measured)
                value = unorm8_to_float(_lerp_8bit(np.round(value * 255).astype(np.int64), np.round(coarser * 255).astype(np.int64), weight))
            else:
                value = value * (1 - fraction[here]) + coarser * fraction[here]
        result[:, here] = value
    return result


class MapSampler:
    """The six stored maps (6, S, S), as the GPU stores them, read with one filtering: "nearest",
    "bilinear" or "mipmap" (LINEAR_MIPMAP_LINEAR over levels 0 ... max_level, built once)."""

    def __init__(self, stored: np.ndarray, filtering: str, max_level: int):
        if filtering not in FILTERINGS:
            raise ValueError(f"filtering must be nearest, bilinear or mipmap, got {filtering!r}")
        self.stored, self.filtering, self.max_level = stored, filtering, max_level
        self._levels: list[np.ndarray] | None = None

    def sample(self, uv_and_level: np.ndarray, covered: np.ndarray) -> np.ndarray:
        """(6, ...) float64: what each covered pixel reads from each map, 0 elsewhere.

        uv_and_level: (..., 4) each pixel's atlas UV, and in column 3 its level of detail as the
        GPU computes it from the UV's derivatives (unclamped, whatever the filter: so a map that is
        drawn without its mip levels differs); covered: (...) bool.
        """
        uv = uv_and_level[covered][:, :2].astype(np.float64)
        if self.filtering == "nearest":
            values = sample_nearest(self.stored, uv)
        elif self.filtering == "bilinear":
            values = sample_bilinear(self.stored, uv)
        else:
            if self._levels is None:
                self._levels = mip_levels(self.stored, self.max_level)
            level = np.clip(uv_and_level[covered][:, 3].astype(np.float64), 0.0, self.max_level)
            values = sample_trilinear(self._levels, uv, level)
        texels = np.zeros((len(self.stored),) + covered.shape)
        texels[:, covered] = values
        return texels


def sample_maps(stored: np.ndarray, uv_and_level: np.ndarray, covered: np.ndarray, filtering: str, max_level: int) -> np.ndarray:
    """(6, H, W): MapSampler(stored, filtering, max_level).sample(uv_and_level, covered)."""
    return MapSampler(stored, filtering, max_level).sample(uv_and_level, covered)
