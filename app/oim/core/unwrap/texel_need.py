"""How many texels a model's normals need: the map size chosen when none is asked for.

GL-free. A map holds the normal field bilinearly between texel centres, so a normal that varies
linearly across a face is held at any size; what a map loses is where the field bends: at an edge
between two faces whose normal gradients differ. A bend of k radians per texel is blurred by about
k / 4 radians (the chord of a kink one texel wide), which on the ridged torus at 512 (bends up to
0.48 rad per texel) gives OIM's largest errors, 16 LSB. On a dense noisy scan the bends are the
noise itself, on faces about a texel large and thinner than one (a UV sphere's polar caps, its
rings of slivers round the poles), and single pixels there are far off. So when a mesh has more than
UNHELD_SURFACE_SHARE of its surface on bends sharper than KINK_LIMIT_RAD_PER_TEXEL, the map is
doubled until it has no more, up to the largest allowed; what is left then is detail finer than
any map OIM bakes (docs/BENCHMARKS.md, "Models users bring").
"""

from __future__ import annotations

import numpy as np

from oim.core.mesh.graph import manifold_edge_pairs
from oim.core.mesh.model import Model

KINK_LIMIT_RAD_PER_TEXEL = 0.5  # the ridged torus's sharpest bends at 512 (0.48), where OIM's max is 16 LSB
UNHELD_SURFACE_SHARE = 0.01  # what the 99th percentile of a picture's error leaves out


def normal_bends(model: Model, map_size: int) -> tuple[np.ndarray, np.ndarray]:
    """Each face's sharpest bend of the normal at its edges, in radians per texel at `map_size`,
    and each face's area (3D), both (F,). Edges between charts (no shared UV vertices) are not bends
    the map has to follow: each chart is baked on its own."""
    faces = model.faces.astype(np.int64)
    corners = np.asarray(model.uvs)[faces].astype(np.float64) * map_size
    normals = model.normals[faces].astype(np.float64)
    du, dv = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
    det = du[:, 0] * dv[:, 1] - du[:, 1] * dv[:, 0]
    # The normal's gradient in texel space, d n / d (s, t) = [n1 - n0, n2 - n0] [du dv]^-1: (F, 3, 2).
    # A face collapsed in UV (a CAD sliver) reads its chart's texels and bends nothing.
    inverse = np.stack([np.stack([dv[:, 1], -dv[:, 0]], -1), np.stack([-du[:, 1], du[:, 0]], -1)], -2)
    inverse /= np.where(np.abs(det) > 1e-12, det, np.inf)[:, None, None]
    gradient = np.stack([normals[:, 1] - normals[:, 0], normals[:, 2] - normals[:, 0]], -1) @ inverse
    first, second = manifold_edge_pairs(faces)
    bend = np.linalg.norm(gradient[first // 3] - gradient[second // 3], axis=(1, 2))  # Frobenius: no SVD per edge
    sharpest = np.zeros(len(faces))
    np.maximum.at(sharpest, first // 3, bend)
    np.maximum.at(sharpest, second // 3, bend)
    triangle = model.positions[faces].astype(np.float64)
    area = np.linalg.norm(np.cross(triangle[:, 1] - triangle[:, 0], triangle[:, 2] - triangle[:, 0]), axis=1) / 2
    return sharpest, area


def map_size_by_texel_need(model: Model, requested: int, largest: int) -> tuple[int, str | None]:
    """The smallest power-of-two map from `requested` up to `largest` on which at most
    UNHELD_SURFACE_SHARE of the surface bends faster than KINK_LIMIT_RAD_PER_TEXEL, and a one-line
    note when that is not `requested`, or when even `largest` leaves more (what OIM cannot add)."""
    if model.uvs is None or len(model.faces) == 0:
        return requested, None
    bend, area = normal_bends(model, requested)
    total = max(float(area.sum()), 1e-300)

    def unheld(size: int) -> float:  # bends scale as 1 / size: the same UVs, more texels
        return float(area[bend * requested / size > KINK_LIMIT_RAD_PER_TEXEL].sum() / total)

    size = requested
    while size < largest and unheld(size) > UNHELD_SURFACE_SHARE:
        size *= 2
    if size == requested:
        return requested, None
    why = (f"{unheld(requested):.1%} of the surface bends its normal by more than {KINK_LIMIT_RAD_PER_TEXEL:g} rad per texel "
           f"at {requested} (detail finer than its texels)")
    if unheld(size) > UNHELD_SURFACE_SHARE:
        return size, (f"map size {size} instead of {requested}: {why}; {unheld(size):.1%} still does at {size}, "
                      "detail finer than any map OIM bakes (per-vertex lighting holds it)")
    return size, f"map size {size} instead of {requested}: {why}, {unheld(size):.1%} at {size}"
