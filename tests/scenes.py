"""Small test models made in code, so every test says exactly what geometry it lights."""

from __future__ import annotations

import numpy as np

from oim.core.mesh.model import Model, build_model


def uv_sphere(segments: int, rings: int) -> Model:
    """A latitude-longitude sphere with its own (u, v) atlas and exact normals (the positions)."""
    u, v = np.meshgrid(np.linspace(0, 1, segments + 1), np.linspace(0, 1, rings + 1), indexing="ij")
    theta, phi = 2 * np.pi * u.ravel(), np.pi * v.ravel()
    positions = np.stack([np.sin(phi) * np.cos(theta), -np.cos(phi), np.sin(phi) * np.sin(theta)], -1)
    index = np.arange(len(positions)).reshape(segments + 1, rings + 1)
    a, b, c, d = index[:-1, :-1], index[1:, :-1], index[1:, 1:], index[:-1, 1:]
    faces = np.concatenate([np.stack([a, c, b], -1).reshape(-1, 3), np.stack([a, d, c], -1).reshape(-1, 3)])
    model = build_model(f"uv-sphere-{segments}x{rings}", positions, faces, positions, np.stack([u.ravel(), v.ravel()], -1))
    return model


def heightfield(cells: int = 48, seed: int = 3) -> Model:
    """z = h(x, y) over the unit square, its own UVs; every normal has nz > 0, so Nz- is empty."""
    x, y = np.meshgrid(np.linspace(-1, 1, cells + 1), np.linspace(-1, 1, cells + 1), indexing="ij")
    rng = np.random.default_rng(seed)
    height = sum(0.08 * rng.uniform(0.5, 1) * np.sin(f * x + rng.uniform(0, 6)) * np.cos(f * y + rng.uniform(0, 6)) for f in (2, 5, 9))
    positions = np.stack([x.ravel(), y.ravel(), height.ravel()], -1)
    index = np.arange(len(positions)).reshape(cells + 1, cells + 1)
    a, b, c, d = index[:-1, :-1], index[1:, :-1], index[1:, 1:], index[:-1, 1:]
    faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    uvs = np.stack([(x.ravel() + 1) / 2, (y.ravel() + 1) / 2], -1)
    return build_model(f"heightfield-{cells}", positions, faces, None, uvs)


def low_against_high(ctx, low: Model, high: Model, maps, camera, lighting, size, model_matrix=None):
    """Per-vertex and OIM on `low` against the per-pixel reference of `high` (the same camera and
    light), over the pixels both cover: (vertex metrics, OIM metrics, mask, frame of `low`)."""
    from oim.core.lighting.precision import PRECISIONS
    from oim.core.metrics import error_metrics
    from oim.gl.modes import ModeName
    from oim.gl.scene import SceneRenderer, reference_and_mask

    scene = SceneRenderer(ctx, low, maps, PRECISIONS["8bit"], "bilinear", size, model_matrix)
    reference_scene = scene.drawing(high)
    try:
        frame = scene.frame(camera, lighting)
        reference, mask = reference_and_mask(scene, reference_scene, frame)
        vertex = error_metrics(scene.image(ModeName.VERTEX, frame), reference, mask)
        oim = error_metrics(scene.image(ModeName.OIM, frame), reference, mask)
    finally:
        scene.release()
        reference_scene.release()
    return vertex, oim, mask, frame


def render_oim(ctx, model: Model, maps, lighting, camera=None, precision: str = "8bit", size=(256, 256)):
    """One frame of `model`: (frame, OIM image, float reference, coverage mask, texels sampled on the CPU)."""
    from oim.core.camera import OrbitCamera
    from oim.core.lighting.precision import PRECISIONS
    from oim.gl.modes import ModeName
    from oim.gl.scene import SceneRenderer

    scene = SceneRenderer(ctx, model, maps, PRECISIONS[precision], "bilinear", size)
    try:
        frame = scene.frame(camera or OrbitCamera(), lighting)
        reference, mask = scene.reference_float(frame)
        oim = scene.image(ModeName.OIM, frame)
        texels = scene.cpu_sampled_texels(frame)
    finally:
        scene.release()
    return frame, oim, reference, mask, texels
