"""Consistent winding for files without normals: the computed normals follow the winding, so a
face wound the wrong way is lit from behind (black where its neighbours are lit).

GL-free. Faces are joined across every edge exactly two of them share (positions welded, so a
triangle soup counts); across such an edge two consistently wound faces run it in opposite
directions. Each connected surface is turned so that its faces agree, and then outward where it
is closed (positive enclosed volume); an open surface keeps the winding most of its area has.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class OrientationRepair:
    faces: np.ndarray  # (F, 3) the faces, some reversed
    flipped: int  # how many faces were reversed
    surfaces: int  # connected surfaces (across shared edges)
    inverted_closed: int  # closed surfaces that were wound inward as a whole
    non_orientable: int  # faces on a surface with no consistent winding (a Moebius strip): left as they were

    def note(self, face_count: int) -> str | None:
        """The one line that tells the user what was turned, or None when nothing was."""
        if not self.flipped:
            return None
        if self.inverted_closed and self.flipped == face_count:
            what = f"all {face_count:,} faces were wound inward"
        else:
            inward = f", {self.inverted_closed:,} closed surface{'s' if self.inverted_closed != 1 else ''} inward" if self.inverted_closed else ""
            what = f"{self.flipped:,} of {face_count:,} faces were wound against their neighbours{inward}"
        return f"{what}: turned to one outward winding, since the file has no normals to say which side is out"


def repair_orientation(positions: np.ndarray, faces: np.ndarray) -> OrientationRepair:
    """The faces wound consistently (outward on closed surfaces); positions (V, 3), faces (F, 3)."""
    from oim.core.mesh.graph import connected_components, manifold_edge_pairs

    faces = np.asarray(faces, dtype=np.int64)
    count = len(faces)
    weld = np.unique(positions, axis=0, return_inverse=True)[1].reshape(-1)[faces]
    first, second = manifold_edge_pairs(weld)
    start = weld.reshape(-1)
    same_direction = start[first] == start[second]  # both faces run the edge one way: one of them is flipped
    f, g = first // 3, second // 3
    # Two states per face (kept, reversed): an edge joins (f, s) to (g, s xor same_direction).
    rows = np.concatenate([f, f + count])
    cols = np.concatenate([np.where(same_direction, g + count, g), np.where(same_direction, g, g + count)])
    _, state = connected_components(2 * count, rows, cols)
    kept, reversed_ = state[:count], state[count:]
    non_orientable = kept == reversed_
    # Within a surface the labels are shared, so "reverse where the reversed state has the smaller
    # label" is one consistent choice per surface (its faces then agree); which of the two is fixed below.
    flip = (reversed_ < kept) & ~non_orientable
    surface = np.minimum(kept, reversed_)
    surface = np.unique(surface, return_inverse=True)[1].reshape(-1)
    surfaces = int(surface.max()) + 1

    corners = np.asarray(positions, dtype=np.float64)[faces]
    doubled = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    area = np.linalg.norm(doubled, axis=1)
    sign = np.where(flip, -1.0, 1.0)
    # Closed: every edge of the surface is shared by exactly two faces.
    paired = np.zeros(3 * count, bool)
    paired[first] = paired[second] = True
    closed = np.bincount(surface, (~paired.reshape(count, 3)).any(axis=1), minlength=surfaces) == 0
    centre: np.ndarray = np.stack([np.bincount(surface, area * corners[:, :, axis].mean(axis=1), minlength=surfaces) for axis in range(3)], 1)
    centre /= np.maximum(np.bincount(surface, area, minlength=surfaces), 1e-300)[:, None]
    relative = corners - centre[surface][:, None, :]
    volume = np.bincount(surface, sign * np.einsum("fk,fk->f", relative[:, 0], np.cross(relative[:, 1], relative[:, 2])),
                         minlength=surfaces)
    # Open surfaces: the winding most of the file's area already has (kept faces against reversed ones).
    agreeing = np.bincount(surface, np.where(flip, -area, area), minlength=surfaces)
    turn = np.where(closed, volume < 0, agreeing < 0)
    flip ^= turn[surface] & ~non_orientable
    # A closed surface was wound inward when most of its area had to be reversed.
    reversed_area = np.bincount(surface, np.where(flip, area, 0.0), minlength=surfaces)
    inverted_closed = int((closed & (2 * reversed_area > np.bincount(surface, area, minlength=surfaces))).sum())
    repaired = np.where(flip[:, None], faces[:, ::-1], faces)
    return OrientationRepair(repaired, int(flip.sum()), surfaces, inverted_closed, int(non_orientable.sum()))
