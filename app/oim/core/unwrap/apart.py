"""Faces that xatlas joined across a hard edge, taken apart for the next unwrap (GL-free).

oim.core.unwrap.atlas._unwrap_cut_at_hard_edges marks them: found the first time, in groups with
the faces found that share their vertices; found again, alone. This module makes the model that
xatlas then sees, each group and each lone face moved away from everything else.
"""

from __future__ import annotations

import numpy as np

from oim.core.mesh.graph import connected_components
from oim.core.mesh.model import Model

APART_NOT, APART_GROUPED, APART_ALONE = 0, 1, 2  # how atlas._unwrap_cut_at_hard_edges unwraps a face


def with_faces_apart(model: Model, apart: np.ndarray) -> tuple[Model, np.ndarray]:
    """The model with the faces marked in `apart` given vertices of their own and moved apart, and
    `origin`: vertex i of it is vertex origin[i] of the model.

    APART_GROUPED faces go in groups, the faces of a group sharing model vertices (so no hard edge
    inside one: a crease splits the vertices), each group with its own copies of its vertices and
    their normals; an APART_ALONE face gets three vertices of its own carrying its face normal.
    """
    grouped, alone = np.flatnonzero(apart == APART_GROUPED), np.flatnonzero(apart == APART_ALONE)
    vertex_count = len(model.positions)
    # Groups: the components of the grouped faces joined through their shared vertices.
    corners = model.faces[grouped].astype(np.int64)
    _, labels = connected_components(len(grouped) + vertex_count, np.repeat(np.arange(len(grouped)), 3), len(grouped) + corners.reshape(-1))
    group_of_face = np.unique(labels[: len(grouped)], return_inverse=True)[1].reshape(-1) if len(grouped) else np.zeros(0, np.int64)
    groups = int(group_of_face.max()) + 1 if len(grouped) else 0
    # One copy of each (group, vertex) pair.
    pair = group_of_face[:, None] * vertex_count + corners
    pairs, copy_index = np.unique(pair.reshape(-1), return_inverse=True)
    group_vertices = pairs % vertex_count
    group_cell = pairs // vertex_count
    faces = model.faces.astype(np.int64)
    faces[grouped] = vertex_count + copy_index.reshape(-1, 3)
    first_alone = vertex_count + len(pairs)
    faces[alone] = first_alone + np.arange(3 * len(alone)).reshape(-1, 3)
    origin = np.concatenate([np.arange(vertex_count), group_vertices, model.faces[alone].reshape(-1)]).astype(np.uint32)
    triangle = model.positions[model.faces[alone]].astype(np.float64)
    face_normal = np.cross(triangle[:, 1] - triangle[:, 0], triangle[:, 2] - triangle[:, 0])
    face_normal /= np.maximum(np.linalg.norm(face_normal, axis=1, keepdims=True), 1e-300)
    normals = np.concatenate([model.normals, model.normals[group_vertices], np.repeat(face_normal, 3, axis=0)]).astype(np.float32)
    # xatlas welds vertices at one position and may still join their faces into a chart, whatever
    # their normals: so each group and each lone face is also moved away, to a cell of its own on
    # a 3D grid (a translation: its chart keeps its shape and size). The grid stays small, so
    # float32 keeps the faces' shape to about 1e-6 of the model's size.
    positions = model.positions[origin].astype(np.float64)
    extent = float(np.ptp(model.positions, axis=0).max()) * 2 + 1e-6
    cells = groups + len(alone)
    side = int(np.ceil(np.cbrt(cells + 1)))
    index = np.concatenate([group_cell, groups + np.repeat(np.arange(len(alone)), 3)])
    cell = np.stack([index % side, (index // side) % side, index // (side * side)], axis=1) + 1
    positions[vertex_count:] += cell * extent
    return Model(model.path, positions.astype(np.float32), normals, faces.astype(model.faces.dtype), None, model.normals_source), origin
