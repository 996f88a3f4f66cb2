"""The six orthogonal illumination maps of a normal (Equation 3 of the draft), written once.

Ni+ = clamp(Ni, 0, 1), Ni- = clamp(-Ni, 0, 1), in the order Nx+, Nx-, Ny+, Ny-, Nz+, Nz-
(MAP_NAMES). The bake, the CPU emulator and the tests all split a normal here.
"""

from __future__ import annotations

import numpy as np


def map_plane(normals: np.ndarray, index: int) -> np.ndarray:
    """Map `index` (MAP_NAMES order: axis index // 2, the negative half when odd) of normals (..., 3),
    in the normals' own float type."""
    sign = -1.0 if index % 2 else 1.0
    plane: np.ndarray = np.clip(sign * normals[..., index // 2], 0.0, 1.0)
    return plane


def six_maps(normals: np.ndarray) -> np.ndarray:
    """(6, ...) the six map values of normals (..., 3), unrounded."""
    return np.stack([map_plane(normals, index) for index in range(6)])


def stored_8bit(plane: np.ndarray) -> np.ndarray:
    """A map plane as an 8-bit unorm texture stores it: round(255 v) (v already in [0, 1])."""
    stored: np.ndarray = np.round(plane * 255.0).astype(np.uint8)
    return stored


def partner_map_index(map_index: int) -> int:
    """The map of the opposite normal: Nx+ (0) <-> Nx- (1), Ny+ <-> Ny-, Nz+ <-> Nz- (a back face
    lit two-sided reads it, for its normal is -N)."""
    return map_index ^ 1
