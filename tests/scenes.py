"""Small test models made in code, so every test says exactly what geometry it lights."""

from __future__ import annotations

import numpy as np

from app.core.model import Model, build_model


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
