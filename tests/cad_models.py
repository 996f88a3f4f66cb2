"""A CAD part as users bring one: a spur gear with teeth, a hub hole and ribs, flat facets meeting at
hard edges, exported without normals (an STL), made with numpy and trimesh here."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def gear_mesh(teeth: int = 40, samples_per_tooth: int = 40, wall_rows: int = 4, ribs: int = 12,
              rib_subdivisions: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """(positions, faces) of a gear about 41k faces large at the defaults: the tooth profile
    (flanks, tips and roots with sharp corners) extruded between two flat sides, a hub hole, and
    radial ribs on one side. Every triangle is its own three vertices (as an STL's are)."""
    import trimesh

    angle = np.linspace(0, 2 * np.pi, teeth * samples_per_tooth, endpoint=False)
    phase = (angle * teeth / (2 * np.pi)) % 1.0
    # Root 0.85, tip 1.0 in each period: curved flanks (as an involute bulges), a rounded tip and a
    # flat root, with sharp corners where they meet.
    rise = np.clip((phase - 0.15) / 0.2, 0, 1)
    fall = np.clip((0.65 - phase) / 0.2, 0, 1)
    flank = np.where(phase < 0.35, rise, np.where(phase > 0.5, fall, 1.0))
    tip = np.where((phase >= 0.35) & (phase <= 0.5), 0.01 * np.sin((phase - 0.35) / 0.15 * np.pi), 0.0)
    outer = 0.85 + 0.15 * np.sqrt(flank) + tip
    inner = np.full_like(angle, 0.3)
    half = 0.12
    ring = len(angle)
    heights = np.linspace(-half, half, wall_rows + 1)

    def loop(radius, z):
        return np.stack([radius * np.cos(angle), radius * np.sin(angle), np.full(ring, z)], -1)

    triangles = []
    nxt = np.roll(np.arange(ring), -1)
    here = np.arange(ring)
    for radius, outward in ((outer, True), (inner, False)):  # the walls, in rows
        for z0, z1 in zip(heights[:-1], heights[1:]):
            a, b = loop(radius, z0), loop(radius, z1)
            quads = [a[here], a[nxt], b[nxt], b[here]]
            first, second = (quads[0], quads[1], quads[2]), (quads[0], quads[2], quads[3])
            if not outward:
                first, second = (quads[0], quads[2], quads[1]), (quads[0], quads[3], quads[2])
            triangles += [np.stack(first, 1), np.stack(second, 1)]
    for z, up in ((half, True), (-half, False)):  # the two flat sides, outer profile to hub
        o, i = loop(outer, z), loop(inner, z)
        first, second = (o[here], o[nxt], i[nxt]), (o[here], i[nxt], i[here])
        if not up:
            first, second = (first[0], first[2], first[1]), (second[0], second[2], second[1])
        triangles += [np.stack(first, 1), np.stack(second, 1)]
    for k in range(ribs):  # radial ribs standing on the top side
        rib = trimesh.creation.box(extents=(0.5, 0.04, 0.06))
        for _ in range(rib_subdivisions):
            rib = rib.subdivide()
        rib.apply_translation((0.57, 0, half + 0.02))  # sunk 0.01 into the side: no face coplanar with it
        rib.apply_transform(trimesh.transformations.rotation_matrix(2 * np.pi * k / ribs, (0, 0, 1)))
        triangles.append(np.asarray(rib.vertices)[np.asarray(rib.faces)])
    corners = np.concatenate(triangles)
    return corners.reshape(-1, 3), np.arange(len(corners) * 3).reshape(-1, 3)


def gear_stl(path: Path, chamfered: bool = False, **options) -> Path:
    import trimesh

    positions, faces = (chamfered_gear_mesh if chamfered else gear_mesh)(**options)
    trimesh.Trimesh(positions, faces, process=False).export(path)
    return path


def chamfered_gear_mesh(teeth: int = 60, samples_per_tooth: int = 60, chamfer: float = 0.006) -> tuple[np.ndarray, np.ndarray]:
    """A gear as a CAD tool tessellates one: curved flanks, and a narrow 45-degree chamfer band
    between each side and each wall. 100,800 faces, each triangle its own three vertices; unwrapped
    in pieces (more than 30,000 faces), its chamfers break into thousands of charts, the
    smallest a tenth of a texel at 1024."""
    angle = np.linspace(0, 2 * np.pi, teeth * samples_per_tooth, endpoint=False)
    phase = (angle * teeth / (2 * np.pi)) % 1.0
    rise, fall = np.clip((phase - 0.15) / 0.2, 0, 1), np.clip((0.65 - phase) / 0.2, 0, 1)
    outer = 0.85 + 0.15 * np.sqrt(np.where(phase < 0.35, rise, np.where(phase > 0.5, fall, 1.0)))
    inner = np.full_like(angle, 0.3)
    half, ring = 0.12, len(angle)
    here, nxt = np.arange(ring), np.roll(np.arange(ring), -1)
    triangles = []

    def loop(radius, z):
        return np.stack([radius * np.cos(angle), radius * np.sin(angle), np.full(ring, z)], -1)

    def band(a, b, inward=False):  # quads between two loops, facing out (or in, for the hub)
        quad = [a[here], a[nxt], b[nxt], b[here]]
        order = ((0, 2, 1), (0, 3, 2)) if inward else ((0, 1, 2), (0, 2, 3))
        triangles.extend(np.stack([quad[k] for k in corners], 1) for corners in order)

    rows = np.linspace(-half + chamfer, half - chamfer, 5)
    for radius, step, inward in ((outer, -chamfer, False), (inner, chamfer, True)):
        for z0, z1 in zip(rows[:-1], rows[1:]):
            band(loop(radius, z0), loop(radius, z1), inward)
        band(loop(radius, half - chamfer), loop(radius + step, half), inward)
        band(loop(radius + step, -half), loop(radius, -half + chamfer), inward)
    band(loop(outer - chamfer, half), loop(inner + chamfer, half))
    band(loop(inner + chamfer, -half), loop(outer - chamfer, -half))
    corners = np.concatenate(triangles)
    return corners.reshape(-1, 3), np.arange(len(corners) * 3).reshape(-1, 3)
