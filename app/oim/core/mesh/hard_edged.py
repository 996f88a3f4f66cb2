"""Hard-edged test models made in code: where the normal jumps across an edge, OIM's atlas must cut.

GL-free. Used by `oim bench` (the hard-edge series) and by the tests, so both light the same shapes:
- `flat_icosphere`: per-face normals (flat shading) and its own UVs, charts that span many faces;
- `net_cube`: a cube with hard normals and its own UVs, the unfolded cross, continuous across edges;
- `cad_part`: a plate with bosses (cylinders: 90-degree rims, smooth sides), rounded studs and fins,
  no normals and no UVs, so the crease angle decides its normals and xatlas its charts.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from oim.core.mesh.model import Model, build_model


def flat_icosphere(subdivisions: int = 2, timeout_s: float = 60.0) -> Model:
    """An icosphere lit flat: every face has its own three vertices carrying its face normal.

    Its UVs come from xatlas run on the smooth, welded sphere (normal seams not respected), so
    charts span dozens of faces, as a colour texture's UVs do on a flat-shaded game model.
    """
    import trimesh

    from oim.core.unwrap.atlas import XATLAS_DEFAULT_NORMAL_SEAM_WEIGHT, unwrap_with_xatlas

    sphere = trimesh.creation.icosphere(subdivisions=subdivisions)
    smooth = build_model(f"icosphere-{subdivisions}", sphere.vertices, sphere.faces, sphere.vertices)
    vertex_map, faces, uvs, _, _ = unwrap_with_xatlas(smooth, timeout_s, XATLAS_DEFAULT_NORMAL_SEAM_WEIGHT)
    corners = faces.reshape(-1)
    positions = smooth.positions[vertex_map][corners].astype(np.float64)
    triangles = positions.reshape(-1, 3, 3)
    face_normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    normals = np.repeat(face_normals / np.linalg.norm(face_normals, axis=1, keepdims=True), 3, axis=0)
    return build_model(f"flat-icosphere-{len(faces)}", positions, np.arange(len(corners)).reshape(-1, 3), normals, uvs[corners])


def net_cube() -> Model:
    """A cube, each face its own four vertices and normal; UVs: the cross-shaped net, 1/4 a cell.

    Row 1 holds -X, +Z, +X, -Z; +Y sits above +Z and -Y below. Neighbouring faces of the net share
    their UV edge, so a chart (the whole net) spans five of the cube's twelve edges.
    """
    import trimesh

    box = trimesh.creation.box(extents=(2.0, 2.0, 2.0))
    positions = np.asarray(box.vertices, dtype=np.float64)[box.faces].reshape(-1, 3)
    face_normals = np.repeat(np.asarray(box.face_normals), 3, axis=0)
    x, y, z = positions.T
    cell = 0.25
    a = lambda t: (t + 1) / 2 * cell  # noqa: E731 - a coordinate in [-1, 1] to its offset in a cell
    nets = {  # face normal -> (u, v) of its corners
        (0, 0, 1): (cell + a(x), cell + a(y)),
        (1, 0, 0): (2 * cell + a(-z), cell + a(y)),
        (-1, 0, 0): (cell - a(-z), cell + a(y)),
        (0, 0, -1): (3 * cell + a(-x), cell + a(y)),
        (0, 1, 0): (cell + a(x), 2 * cell + a(-z)),
        (0, -1, 0): (cell + a(x), cell - a(-z)),
    }
    uvs = np.zeros((len(positions), 2))
    for normal, (u, v) in nets.items():
        chosen = np.all(np.isclose(face_normals, normal), axis=1)
        uvs[chosen] = np.stack([u, v], axis=1)[chosen]
    return build_model("net-cube", positions, np.arange(len(positions)).reshape(-1, 3), face_normals, uvs)


def cad_part(crease_deg: float = 30.0) -> Model:
    """A machined plate: 4 x 6 bosses (16-sided cylinders), 6 rounded studs and 5 thin fins on top.

    No normals and no UVs: the crease angle splits the normals at the rims and edges (90 degrees)
    and keeps the cylinders' sides smooth (22.5 degrees between facets); xatlas makes the charts.
    The parts are only placed on the plate, not merged with it (hidden faces are harmless here).
    """
    import trimesh

    parts = [trimesh.creation.box(extents=(2.0, 0.3, 1.4))]
    for i in range(4):
        for j in range(6):
            boss = trimesh.creation.cylinder(radius=0.045, height=0.12, sections=16)
            boss.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, (1, 0, 0)))
            boss.apply_translation((-0.8 + 0.22 * j, 0.15 + 0.06, -0.55 + 0.16 * i))
            parts.append(boss)
    for k in range(6):
        stud = trimesh.creation.capsule(height=0.06, radius=0.04, count=(12, 12))
        stud.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, (1, 0, 0)))
        stud.apply_translation((0.55 + 0.12 * (k % 2), 0.15 + 0.03, -0.5 + 0.2 * k))
        parts.append(stud)
    for k in range(5):
        fin = trimesh.creation.box(extents=(0.02, 0.14, 0.5))
        fin.apply_translation((0.85 + 0.03 * k, 0.15 + 0.07, 0.3))
        parts.append(fin)
    mesh: Any = trimesh.util.concatenate(parts)  # a trimesh.Trimesh
    return build_model("cad-part", np.asarray(mesh.vertices), np.asarray(mesh.faces), crease_deg=crease_deg)


HARD_EDGED_MODELS = {"flat icosphere": flat_icosphere, "net cube": net_cube, "CAD part": cad_part}
