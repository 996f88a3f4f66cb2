"""Tell a scan's noise from a part's edges before the crease angle splits the normals.

GL-free. On a dense scan without normals, noise tilts neighbouring faces by tens of degrees here
and there: at the default crease of 30 degrees thousands of edges come out hard, every one of
them a chart border for the unwrap (5 times its time) and a seam in the picture, with no edge
of the object behind it. An edge of a machined part runs on: sharp edges meet other sharp edges
at both ends (a rim, a corner of three). A noise crease stands alone or in a short dash, so many
of its ends lie in smooth surface. Where the share of such dangling ends is high the crease is
raised, step by step, until what stays hard runs on (a scanned box keeps its 90-degree edges),
or everything is smooth.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Machined parts: 0 to 7 % of hard-edge ends dangle (tests/test_hard_edges.py's part, the ridged
# torus's ridges); a scan with radial noise of 0.08 edge lengths: 38 % at 30 degrees.
DANGLING_NOISE = 0.25
# Hard edges below this share of all edges are too few to cost anything, whatever they are.
HARD_SHARE_IGNORED = 0.002
RAISED_CREASES_DEG = (45.0, 60.0, 90.0, 120.0)


@dataclass(frozen=True)
class CreaseChoice:
    crease_deg: float  # the angle to split at (180: smooth everywhere)
    note: str | None  # why it is not the one asked for


def hard_edge_ends(positions: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(dihedral angle in degrees, start, end welded vertex) of every edge two faces share."""
    from oim.core.mesh.graph import manifold_edge_pairs

    weld = np.unique(positions, axis=0, return_inverse=True)[1].reshape(-1)[np.asarray(faces, np.int64)]
    corners = np.asarray(positions, np.float64)[faces]
    normal = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-300)
    first, second = manifold_edge_pairs(weld)
    cosine = np.clip((normal[first // 3] * normal[second // 3]).sum(axis=1), -1.0, 1.0)
    start, end = weld.reshape(-1)[first], weld[:, [1, 2, 0]].reshape(-1)[first]
    return np.degrees(np.arccos(cosine)), start, end


def dangling_share(angle: np.ndarray, start: np.ndarray, end: np.ndarray, crease_deg: float) -> tuple[int, float]:
    """(hard edges at this crease, the share of their end vertices where no other hard edge goes on)."""
    hard = angle > crease_deg
    if not hard.any():
        return 0, 0.0
    ends = np.concatenate([start[hard], end[hard]])
    degree = np.bincount(ends)
    return int(hard.sum()), float((degree == 1).sum() / max((degree > 0).sum(), 1))


def crease_for_surface(positions: np.ndarray, faces: np.ndarray, crease_deg: float) -> CreaseChoice:
    """`crease_deg`, or a larger angle where its hard edges look like scan noise (see the module).

    Decided by what the surface is, at any face count: a 16k-face scan's noise split at 30 degrees
    made 1,665 charts, the smallest a fifth of a texel, and speckles in OIM (max 88 LSB against
    p99 2); a coarse part's facets are edges that run on, and stay."""
    angle, start, end = hard_edge_ends(positions, faces)
    hard, dangling = dangling_share(angle, start, end, crease_deg)
    if hard <= HARD_SHARE_IGNORED * len(angle) or dangling < DANGLING_NOISE:
        return CreaseChoice(crease_deg, None)
    chosen, kept = 180.0, 0
    for candidate in RAISED_CREASES_DEG:
        if candidate <= crease_deg:
            continue
        count, share = dangling_share(angle, start, end, candidate)
        if count <= HARD_SHARE_IGNORED * len(angle) or share < DANGLING_NOISE:
            chosen, kept = (candidate, count) if count > HARD_SHARE_IGNORED * len(angle) else (180.0, 0)
            break
    then = f"split at {chosen:g}° instead ({kept:,} edges stay hard)" if chosen < 180 else "smooth everywhere instead"
    return CreaseChoice(chosen, f"{hard:,} edges are sharper than the crease of {crease_deg:g}°, and {dangling:.0%} of their ends "
                                f"lie in smooth surface: scan noise, not a part's edges, so the normals are {then}")
