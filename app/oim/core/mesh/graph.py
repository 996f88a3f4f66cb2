"""Connected components of an undirected graph, and the face-adjacency graph of a mesh, in numpy.

The fans of crease normals, the patches of texel density and the charts of an atlas are each the
components of a graph of faces and corners. scipy.sparse.csgraph finds them, but importing
scipy.sparse takes about 0.25 s, as long as a whole warm screenshot, and a cold start used to pay it
before xatlas could begin. The labels are scipy's (components numbered in the order of their
smallest node), so the maps baked from them do not change.
"""

from __future__ import annotations

import numpy as np


def connected_components(count: int, first, second) -> tuple[int, np.ndarray]:
    """(components, label of each of the `count` nodes), for the edges first[i] -- second[i].

    Each round hooks every root to the smallest root an edge reaches from it, then points every
    node straight at its root. The smallest node of a component is never hooked (a root only hooks
    to a smaller one), so it ends as the component's root, and ranking the roots numbers the
    components in the order of their smallest node, as scipy does. Rounds end when no edge joins
    two roots; each one merges every component that has a neighbour, so there are few.
    """
    root = np.arange(count, dtype=np.int64)
    first = np.asarray(first, dtype=np.int64).reshape(-1)
    second = np.asarray(second, dtype=np.int64).reshape(-1)
    while True:
        a, b = root[first], root[second]
        apart = a != b
        if not apart.any():
            break
        first, second, a, b = first[apart], second[apart], a[apart], b[apart]
        np.minimum.at(root, np.maximum(a, b), np.minimum(a, b))
        while True:  # pointer jumping: a chain of hooks halves in length each time
            jumped = root[root]
            if np.array_equal(jumped, root):
                break
            root = jumped
    ranks, labels = np.unique(root, return_inverse=True)
    return len(ranks), labels.reshape(-1)


def manifold_edge_pairs(weld_faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The two half-edges of every edge that exactly two faces share, as indices into the F x 3 corners.

    weld_faces: (F, 3) vertex ids after welding by position; half-edge 3 f + k runs from corner k of
    face f to corner k + 1. Edges used once (borders) or more than twice (non-manifold) are left out.
    """
    start, end = weld_faces.reshape(-1), weld_faces[:, [1, 2, 0]].reshape(-1)
    key = np.minimum(start, end) * (int(weld_faces.max()) + 1) + np.maximum(start, end)  # one int64 per edge: a fast unique
    _, edge_id, uses = np.unique(key, return_inverse=True, return_counts=True)
    edge_id = edge_id.reshape(-1)
    order = np.argsort(edge_id, kind="stable")
    twice = uses[edge_id[order]] == 2
    return order[twice][0::2], order[twice][1::2]
