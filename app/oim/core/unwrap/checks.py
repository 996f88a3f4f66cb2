"""Checks of a UV atlas: whether it can hold the maps at all, how much of the map it covers and how
often, its charts, and where a chart spans a hard edge (so filtering would blend the normals of its
two sides).

GL-free; `oim.core.unwrap.atlas` decides with these which atlas to bake into.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from oim.core.mesh.model import Model

# Across a hard edge the two sides' texels must stay apart: the bake grows each triangle by 1.5
# texels and bilinear filtering reads up to 1.5 texels (a diagonal) beyond an edge, so 3 texels at
# a 1024 map keep each side's filter footprint clean (mip levels are capped by the gutter).
HARD_EDGE_GAP_UV = 3 / 1024
SAME_NORMAL_COSINE = 1 - 1e-6  # vertex normals closer than this (0.08 degrees) are the same: not a hard edge
OVERLAP_CHECK_SIZE = 512
# Faces with zero area in UV space may hold at most this share of the surface (slivers hold ~1e-7).
COLLAPSED_SURFACE_SHARE = 0.001
OVERLAP_TOLERANCE = 0.001  # fraction of covered texels that may be covered twice (rounding at shared edges)


def uv_coverage(uvs: np.ndarray, faces: np.ndarray, size: int) -> np.ndarray:
    """How many triangles strictly contain each texel centre of a size x size grid: (size, size) int32, [row, column].

    Scan conversion, vectorised over (triangle, texel row) pairs: a row's centre line crosses a
    triangle between its long edge (lowest to highest corner) and one short edge, and the centres
    strictly between the two crossings are inside. Each span is added to a difference array and a
    cumulative sum along the rows counts them: the work is one step a row a triangle, where testing
    every texel of each bounding box cost a tenth of a second on the bunny's atlas.
    """
    triangles = uvs[faces].astype(np.float64) * size  # (F, 3, 2) in texels
    order = np.argsort(triangles[:, :, 1], axis=1, kind="stable")
    low, middle, high = np.moveaxis(np.take_along_axis(triangles, order[:, :, None], axis=1), 1, 0)  # by y
    # Rows whose centre y + 0.5 lies strictly between the lowest and highest corner.
    first = np.maximum(np.floor(low[:, 1] - 0.5).astype(np.int64) + 1, 0)
    last = np.minimum(np.ceil(high[:, 1] - 0.5).astype(np.int64) - 1, size - 1)
    rows_of = np.maximum(last - first + 1, 0)
    triangle = np.repeat(np.arange(len(triangles)), rows_of)
    row = first[triangle] + np.arange(len(triangle)) - np.repeat(np.cumsum(rows_of) - rows_of, rows_of)
    centre_y = row + 0.5
    low, middle, high = low[triangle], middle[triangle], high[triangle]

    def crossing(p: np.ndarray, q: np.ndarray) -> np.ndarray:  # x where the centre line meets edge p-q
        with np.errstate(divide="ignore", invalid="ignore"):  # a flat short edge is never the one used
            return p[:, 0] + (centre_y - p[:, 1]) * (q[:, 0] - p[:, 0]) / (q[:, 1] - p[:, 1])

    long_x = crossing(low, high)
    short_x = np.where(centre_y < middle[:, 1], crossing(low, middle), crossing(middle, high))
    left, right = np.minimum(long_x, short_x), np.maximum(long_x, short_x)
    start = np.maximum(np.floor(left - 0.5).astype(np.int64) + 1, 0)  # first centre x + 0.5 > left
    stop = np.minimum(np.ceil(right - 0.5).astype(np.int64) - 1, size - 1)  # last centre x + 0.5 < right
    spans = start <= stop
    row, start, stop = row[spans], start[spans], stop[spans]
    width = size + 1  # a spare column takes the -1 of spans that reach the right border
    marks = np.bincount(np.concatenate([row * width + start, row * width + stop + 1]),
                        np.concatenate([np.ones(len(row)), -np.ones(len(row))]), minlength=size * width)
    return np.cumsum(marks.reshape(size, width), axis=1)[:, :size].round().astype(np.int32)


@dataclass(frozen=True)
class ChartStatistics:
    """How an atlas spends its texels, at a given map size."""

    charts: int  # groups of faces connected through shared corners (same position and UV)
    uv_area: float  # fraction of the map inside some triangle (the bake's covered texels are a little more)
    smallest_chart_texels: float  # area of the smallest chart, in texels
    smallest_triangle_texels: float  # the same for the smallest triangle: below a few texels its normals blur

    def as_json(self) -> dict:
        return {"charts": self.charts, "uv_area": self.uv_area, "smallest_chart_texels": self.smallest_chart_texels,
                "smallest_triangle_texels": self.smallest_triangle_texels}


def chart_statistics(model: Model, map_size: int) -> ChartStatistics:
    """Charts, UV area and the smallest chart's and triangle's size in texels, of `model`'s atlas."""
    from oim.core.mesh.graph import connected_components

    # Vertices equal in position and UV are one (a file or an unwrap may repeat them with other normals).
    corner_key = np.concatenate([model.positions, model.uvs], axis=1)
    vertex = np.unique(corner_key, axis=0, return_inverse=True)[1].reshape(-1)
    faces = vertex[model.faces.astype(np.int64)]
    corners = np.asarray(model.uvs)[model.faces].astype(np.float64)
    area = np.abs(_cross2(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])) / 2
    # Faces and vertices as one graph: a face joins its three vertices, so charts are its components.
    count = len(faces)
    rows = np.repeat(np.arange(count), 3)
    _, component = connected_components(count + int(vertex.max()) + 1, rows, count + faces.reshape(-1))
    chart_of_face = np.unique(component[:count], return_inverse=True)[1].reshape(-1)
    chart_area = np.bincount(chart_of_face, area)
    texels = float(map_size) ** 2
    return ChartStatistics(len(chart_area), float(area.sum()), float(chart_area.min() * texels), float(area.min() * texels))


def hard_edges_spanned(model: Model, gap_uv: float = HARD_EDGE_GAP_UV) -> tuple[int, int]:
    """(hard edges, of which a chart spans) for `model` with its UVs.

    A hard edge is one that two faces share in space (positions welded) while their vertex normals
    differ at an end. A chart spans it when, at an end where the normals differ, the two faces' UVs
    lie closer than `gap_uv`: the texels there would be shared, and bilinear filtering would blend
    the two normals (the bright line along every edge of a flat-shaded model's error image). At an
    end where the normals agree (the tip of a crease that dies out) the two sides may meet.
    """
    _, _, hard, spanned = _hard_edge_sides(model, gap_uv)
    return int(hard.sum()), int(spanned.sum())


def _hard_edge_sides(model: Model, gap_uv: float = HARD_EDGE_GAP_UV) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """For every edge two faces share: (face, other face, hard?, spanned by a chart?), as hard_edges_spanned says."""
    from oim.core.mesh.graph import manifold_edge_pairs

    faces = model.faces.astype(np.int64)
    weld = np.unique(model.positions, axis=0, return_inverse=True)[1].reshape(-1)[faces]
    first, second = manifold_edge_pairs(weld)
    face_first, face_second = first // 3, second // 3
    hard = np.zeros(len(first), bool)
    spanned = np.zeros(len(first), bool)
    for end in (0, 1):  # the half-edge's start and its end
        corner = (first % 3 + end) % 3
        vertex = faces[face_first, corner]
        # The same welded vertex in the other face.
        other = faces[face_second, np.argmax(weld[face_second] == weld[face_first, corner][:, None], axis=1)]
        differ = _dot(model.normals[vertex], model.normals[other]) < SAME_NORMAL_COSINE
        hard |= differ
        if model.uvs is not None:
            spanned |= differ & (np.linalg.norm(model.uvs[vertex] - model.uvs[other], axis=1) < gap_uv)
    return face_first, face_second, hard, spanned


def faces_sharing_texels_across_hard_edges(model: Model, gap_uv: float = HARD_EDGE_GAP_UV) -> np.ndarray:
    """(F,) bool: faces with a corner whose UV lies within `gap_uv` of another face's corner at the
    same position but with another normal. This catches what `hard_edges_spanned` sees and more:
    two fans of one vertex that touch only at that vertex, placed together in a chart."""
    faces = model.faces.astype(np.int64)
    weld = np.unique(model.positions, axis=0, return_inverse=True)[1].reshape(-1)[faces].reshape(-1)
    corner_vertex = faces.reshape(-1)
    order = np.argsort(weld, kind="stable")
    group_start = np.flatnonzero(np.r_[True, weld[order][1:] != weld[order][:-1]])
    group_size = np.diff(np.r_[group_start, len(order)])
    # Every ordered pair of corners within a group (the groups are small: a vertex's corners).
    member = np.repeat(np.arange(len(group_start)), group_size)  # group of order[k]
    position_in_group = np.arange(len(order)) - group_start[member]
    shared = np.zeros(len(faces), bool)
    # Only positions where the normal jumps need the pairwise look (a smooth pole of 256 faces does not).
    first_normal = model.normals[corner_vertex[order[group_start[member]]]]
    jumps = _dot(model.normals[corner_vertex[order]], first_normal) < SAME_NORMAL_COSINE
    hard_group = np.bincount(member, jumps, minlength=len(group_start)) > 0
    if not hard_group.any():
        return shared
    for offset in range(1, int(group_size[hard_group].max())):
        partner = np.flatnonzero((position_in_group + offset < group_size[member]) & hard_group[member])
        here, there = order[partner], order[partner + offset]
        a, b = corner_vertex[here], corner_vertex[there]
        differ = _dot(model.normals[a], model.normals[b]) < SAME_NORMAL_COSINE
        close = np.linalg.norm(np.asarray(model.uvs)[a] - np.asarray(model.uvs)[b], axis=1) < gap_uv
        hit = differ & close
        shared[here[hit] // 3] = shared[there[hit] // 3] = True
    return shared


def hard_edge_uv_problem(model: Model) -> str | None:
    """Why the model's own UVs cannot hold its hard edges (a chart spans one), or None."""
    hard, spanned = hard_edges_spanned(model)
    if spanned:
        return (f"a chart spans {spanned:,} of its {hard:,} hard edges (the normals jump where the texture coordinates do not, "
                f"so filtering would blend the two sides)")
    sharing = int(faces_sharing_texels_across_hard_edges(model).sum())
    if sharing:
        return f"{sharing:,} faces meet other faces with other normals at a corner inside a chart, so filtering would blend them"
    return None


def _dot(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Row-wise dot products; float32 components near 1e-23 underflow to zero there, harmlessly."""
    with np.errstate(under="ignore"):
        return (u * v).sum(axis=1)


def _cross2(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def uv_atlas_problem(uvs: np.ndarray, faces: np.ndarray, positions: np.ndarray | None = None) -> str | None:
    """Why these UVs cannot hold the maps (outside [0,1], collapsed or overlapping charts), or None.

    With `positions` (3D, one per UV), collapsed faces count by their share of the surface: a CAD
    tessellation's slivers have almost no area in 3D either, cover no texel in any atlas, and
    read the texels of the chart they lie on (xatlas leaves them along a chart's edge). A face
    with real area whose UVs collapse reads one line of texels: that is what is refused.
    """
    if not np.isfinite(uvs).all():
        return "non-finite UVs"
    if uvs.min() < -1e-6 or uvs.max() > 1 + 1e-6:
        return f"UVs outside [0, 1] (from {uvs.min():.3g} to {uvs.max():.3g}), so texels repeat"
    corners = uvs[faces].astype(np.float64)
    area = np.abs(_cross2(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])) / 2
    collapsed = area < 1e-12
    if positions is not None:
        triangle = positions[faces].astype(np.float64)
        surface = np.linalg.norm(np.cross(triangle[:, 1] - triangle[:, 0], triangle[:, 2] - triangle[:, 0]), axis=1)
        share = float(surface[collapsed].sum() / max(surface.sum(), 1e-300))
        if share > COLLAPSED_SURFACE_SHARE:
            return f"{share:.1%} of the surface ({collapsed.mean():.0%} of the faces) has zero area in UV space"
    elif collapsed.mean() > 0.01:
        return f"{collapsed.mean():.0%} of the faces have zero area in UV space"
    coverage = uv_coverage(uvs, faces, OVERLAP_CHECK_SIZE)
    covered = int(np.count_nonzero(coverage))
    overlapped = int(np.count_nonzero(coverage > 1))
    if covered == 0 or overlapped > OVERLAP_TOLERANCE * covered:
        return f"charts overlap on {overlapped / max(covered, 1):.1%} of the covered texels"
    return None
