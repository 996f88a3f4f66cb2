"""A reader for the simplest binary PLY files, so a cold start need not import trimesh (and scipy with it).

Only one layout is read: binary little- or big-endian, `element vertex` with float32 properties
among x, y, z, nx, ny, nz (x, y, z present), and `element face` with the single property
`list uchar int|uint vertex_indices`, every face a triangle, no other element. This is what
trimesh, Blender and MeshLab write for a plain mesh, and what the bundled models are. Anything
else, or anything odd in the data (truncated, non-finite, an index out of range), returns None and
the file goes to trimesh, whose errors the loader turns into its one-line messages. The arrays
are what app/oim/core/mesh/model.py's `_read_scene` gets from trimesh for such a file, bit for bit
(tests/test_speed_paths.py compares the two on the bundled models).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

POSITION = ("x", "y", "z")
NORMAL = ("nx", "ny", "nz")
MAX_HEADER_BYTES = 4096


def read_simple_ply(path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, None, None] | None:
    """(positions (V, 3) float64, faces (F, 3) int64, normals (V, 3) float64 or None, no UVs, no
    texture), as the loader's `_read_scene` returns them; None when the file is not this layout."""
    try:
        return _read(path)
    except (OSError, ValueError):  # trimesh reads it again and says what is wrong
        return None


def _read(path: Path):
    with open(path, "rb") as stream:
        head = stream.read(MAX_HEADER_BYTES)
        end = head.find(b"end_header\n")
        if not head.startswith(b"ply\n") or end < 0:
            return None
        layout = _layout(head[:end].decode("ascii", errors="replace").splitlines()[1:])
        if layout is None:
            return None
        order, vertex_count, properties, face_count, index_type = layout
        stream.seek(end + len(b"end_header\n"))
        data = stream.read()
    vertex_type = np.dtype([(name, order + "f4") for name in properties])
    face_type = np.dtype([("count", "u1"), ("indices", order + index_type, (3,))])
    if len(data) != vertex_count * vertex_type.itemsize + face_count * face_type.itemsize:
        return None  # truncated, trailing bytes, or faces that are not all triangles
    vertices = np.frombuffer(data, vertex_type, vertex_count)
    face_records = np.frombuffer(data, face_type, face_count, offset=vertex_count * vertex_type.itemsize)
    if (face_records["count"] != 3).any():
        return None
    faces = face_records["indices"].astype(np.int64)
    if face_count == 0 or faces.min() < 0 or faces.max() >= vertex_count:
        return None
    file_positions = np.stack([vertices[name] for name in POSITION], axis=1).astype(np.float64)
    if not np.isfinite(file_positions).all():
        return None
    # As _read_scene applies the (identity) node transform: the same operations give the same
    # bits, signed zeros included.
    identity = np.eye(4)
    positions = file_positions @ identity[:3, :3].T + identity[:3, 3]
    normals = None
    if all(name in properties for name in NORMAL):
        normals = np.stack([vertices[name] for name in NORMAL], axis=1).astype(np.float64) @ np.linalg.inv(identity[:3, :3])
    return positions, faces, normals, None, None


def _layout(lines: list[str]):
    """(byte order, vertex count, vertex properties, face count, index type) or None."""
    elements: list[tuple[str, int, list[list[str]]]] = []
    order = None
    for line in lines:
        words = line.split()
        if not words or words[0] in ("comment", "obj_info"):
            continue
        if words[0] == "format" and len(words) == 3 and words[2] == "1.0":
            order = {"binary_little_endian": "<", "binary_big_endian": ">"}.get(words[1])
        elif words[0] == "element" and len(words) == 3 and words[2].isdigit():
            elements.append((words[1], int(words[2]), []))
        elif words[0] == "property" and elements:
            elements[-1][2].append(words[1:])
        else:
            return None
    if order is None or [name for name, _, _ in elements] != ["vertex", "face"]:
        return None
    (_, vertex_count, vertex_properties), (_, face_count, face_properties) = elements
    properties = [words[1] if len(words) == 2 and words[0] in ("float", "float32") else None for words in vertex_properties]
    if None in properties or len(set(properties)) != len(properties) or not set(properties) <= set(POSITION + NORMAL) \
            or not set(POSITION) <= set(properties):
        return None
    if len(face_properties) != 1:
        return None
    face = face_properties[0]
    index_types = {"int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4"}
    if len(face) != 4 or face[0] != "list" or face[1] not in ("uchar", "uint8") or face[2] not in index_types \
            or face[3] not in ("vertex_indices", "vertex_index"):
        return None
    return order, vertex_count, properties, face_count, index_types[face[2]]
