"""The scene of the original demo: a fractal terrain, full-resolution maps over geometry subsampled by 16.

Everitt's terrain took about 20 s a frame at full resolution; with OIM its geometry was subsampled by
16 "without impact on the lighting". Here the full-resolution heightfield is the high-poly source
of the bake and of the reference, and every 16th sample of it the mesh that OIM and per-vertex draw.
The terrain is z-up in its object space (so a heightfield never needs Nz-); its model matrix turns
it to the viewer's y-up world, and the light comes into object space through that matrix.
"""

from __future__ import annotations

import numpy as np

from oim.core.mesh.model import SMOOTH_ALL_DEG, Model, build_model

TERRAIN_SAMPLES = 513  # 2^9 + 1 per side: 524,288 triangles at full resolution
TERRAIN_SUBSAMPLE = 16  # the original demo's factor: 33 x 33 samples, 2,048 triangles
Z_UP_TO_Y_UP = np.array([[1, 0, 0, 0], [0, 0, 1, 0], [0, -1, 0, 0], [0, 0, 0, 1]], dtype=np.float64)  # rotate -90 deg about x


def fractal_heights(samples: int = TERRAIN_SAMPLES, roughness: float = 2.1, seed: int = 1999) -> np.ndarray:
    """(samples, samples) heights in [-1, 1]: white noise filtered to a 1/f^roughness spectrum (fBm)."""
    rng = np.random.default_rng(seed)
    frequency = np.fft.fftfreq(samples)
    radius = np.hypot(frequency[:, None], frequency[None, :])
    radius[0, 0] = 1.0
    spectrum = np.fft.fft2(rng.normal(size=(samples, samples))) / radius ** roughness
    spectrum[0, 0] = 0.0
    heights = np.real(np.fft.ifft2(spectrum))
    return heights / np.abs(heights).max()


def heightfield_mesh(heights: np.ndarray, step: int = 1, relief: float = 0.18) -> Model:
    """The grid of every `step`-th sample over [-1, 1]^2, z = relief * height; own UVs (x, y)."""
    grid = heights[::step, ::step]
    count = grid.shape[0]
    x, y = np.meshgrid(np.linspace(-1, 1, count), np.linspace(-1, 1, count), indexing="ij")
    positions = np.stack([x.ravel(), y.ravel(), relief * grid.ravel()], -1)
    index = np.arange(count * count).reshape(count, count)
    a, b, c, d = index[:-1, :-1], index[1:, :-1], index[1:, 1:], index[:-1, 1:]
    faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    uvs = np.stack([(x.ravel() + 1) / 2, (y.ravel() + 1) / 2], -1)
    return build_model("terrain", positions, faces, None, uvs, normalise=False, crease_deg=SMOOTH_ALL_DEG)  # a sampled smooth surface


def terrain_models(samples: int = TERRAIN_SAMPLES, subsample: int = TERRAIN_SUBSAMPLE) -> tuple[Model, Model]:
    """(full resolution, subsampled): the same surface, the second with every `subsample`-th sample."""
    heights = fractal_heights(samples)
    return heightfield_mesh(heights), heightfield_mesh(heights, subsample)
