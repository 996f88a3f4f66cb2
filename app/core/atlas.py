"""The UV atlas the maps are baked into: the model's own UVs when usable, else xatlas, else a grid.

GL-free. xatlas runs in a child process (`app.core.unwrap_worker`) because its Python bindings can
segfault and never release the GIL; a crash or a timeout there falls back to `grid_atlas`, a
parametrization that always succeeds. Results are cached on disk as `.npz` without pickle.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from app import defaults
from app.core.cache import entry_path, read_entry, write_entry
from app.core.model import Model
from app.errors import OimError

ATLAS_FORMAT = 2  # bump when the cached arrays or their meaning change
XATLAS_RESOLUTION = 1024  # xatlas packs charts for this many texels...
XATLAS_PADDING = 8  # ...with this many texels between charts (mip level 2 stays inside its chart)
# xatlas grows each chart face by face and re-checks the whole chart's parametrization as it grows,
# so its time goes up with the square of the chart size (a 100k-face sphere: 8 charts, 23 s of CPU).
# Above SPLIT_ABOVE_FACES the mesh is cut into pieces of about FACES_PER_PIECE faces, each its own
# xatlas mesh (segmented in parallel by xatlas's scheduler), and charts are capped at about
# FACES_PER_CHART faces' worth of area; on a rough surface (face normals ROUGH_DEVIATION or more from
# their vertex normals, on average, 1 - cos) charts meander and cost more, so they are capped
# smaller (docs/BENCHMARKS.md, issue 10).
SPLIT_ABOVE_FACES = 30_000
FACES_PER_PIECE = 6_000
FACES_PER_CHART = 2_000
FACES_PER_CHART_ROUGH = 500
ROUGH_DEVIATION = 1e-3  # smooth spheres and tori: 2e-5 to 2e-4; a bumpy sphere 2e-2, the bunny 3e-2
MIN_GUTTER_TEXELS = 3.0  # the bake grows each triangle by 1.5 texels: two neighbours' rings must not meet
MAX_AUTO_MAP_SIZE = 4096
GRID_GAP = 0.08  # grid_atlas: gap around each triangle, as a fraction of its cell
OWN_UV_GUTTER = 4 / 1024  # assumed for a model's own atlas: what bakers' presets leave at 1024
DEFAULT_UNWRAP_TIMEOUT_S = defaults.UNWRAP_TIMEOUT_S
OVERLAP_CHECK_SIZE = 512
OVERLAP_TOLERANCE = 0.001  # fraction of covered texels that may be covered twice (rounding at shared edges)


@dataclass(frozen=True)
class AtlasInfo:
    source: str  # "model", "xatlas" or "grid"
    note: str  # why this source, in words (shown to the user)
    seconds: float
    cached: bool
    gutter_uv: float  # the narrowest gap between charts, in UV units: bounds the usable mip levels
    final: bool = True  # False for a fallback after a timeout: a longer timeout may do better
    charts: int = 0  # xatlas's chart count (0 when not known)

    @property
    def is_fallback(self) -> bool:
        """The grid atlas: announced on the terminal and in the viewer, with `note` saying why."""
        return self.source == "grid"


def prepare_atlas(
    model: Model, *, cache_dir: Path | None = None, timeout_s: float = DEFAULT_UNWRAP_TIMEOUT_S
) -> tuple[Model, AtlasInfo]:
    """Return the model with per-vertex UVs for baking, and where they came from."""
    start = time.perf_counter()
    if model.uvs is not None:
        reason = uv_atlas_problem(model.uvs, model.faces)
        if reason is None:
            return model, AtlasInfo("model", "the model's own UVs", time.perf_counter() - start, False, OWN_UV_GUTTER)
        why_not_own = f"the model's UVs are unusable ({reason}); "
    else:
        why_not_own = ""

    cache_file = _cache_path(model, cache_dir)
    cached = _read_cache(cache_file, model)
    if cached is not None:
        vertex_map, faces, uvs, source, note, gutter, charts = cached
        seconds = time.perf_counter() - start
        return model.with_vertices(vertex_map, faces, uvs), AtlasInfo(source, note, seconds, True, gutter, charts=charts)

    charts = 0
    try:
        vertex_map, faces, uvs, gutter, charts = unwrap_with_xatlas(model, timeout_s)
        source, note, cacheable = "xatlas", why_not_own + "unwrapped with xatlas", True
    except UnwrapFailed as failure:
        vertex_map, faces, uvs = grid_atlas(model.faces)
        gutter = grid_gutter_uv(len(faces))
        source, note = "grid", why_not_own + f"xatlas {failure}; fell back to a grid atlas (one cell per pair of triangles)"
        cacheable = not failure.timed_out  # a longer --unwrap-timeout next time may succeed
    if cacheable:
        _write_cache(cache_file, vertex_map, faces, uvs, source, note, gutter, charts)
    seconds = time.perf_counter() - start
    info = AtlasInfo(source, note, seconds, False, gutter, final=cacheable, charts=charts)
    return model.with_vertices(vertex_map, faces, uvs), info


def grid_gutter_uv(face_count: int) -> float:
    """The grid's narrowest gap: the two triangles of a cell face each other across sqrt(2) * gap."""
    return float(np.sqrt(2) * GRID_GAP / _grid_side(face_count))


def fallback_notice(atlas: AtlasInfo) -> str | None:
    """The one line that announces a fallback atlas and its reason (crash, timeout), or None."""
    return f"UV atlas: {atlas.note}" if atlas.is_fallback else None


def map_size_for_atlas(atlas: AtlasInfo, requested: int, path: str) -> tuple[int, str | None]:
    """The map size to bake at, and a one-line note when it is not the requested one.

    The grid atlas gives every triangle the same share of the map whatever its size, so on a dense
    mesh its gaps shrink below what the bake's 1.5-texel growth and bilinear filtering need, and
    neighbouring triangles bleed into each other (speckles, black streaks). Then the smallest larger
    map whose gaps are MIN_GUTTER_TEXELS wide is used, up to MAX_AUTO_MAP_SIZE; beyond that the
    model is refused (OimError) with the ways out. xatlas and a model's own UVs are taken as they
    are: their gutters are chart borders, and a small map on them is a choice the sweeps measure.
    """
    if not atlas.is_fallback or atlas.gutter_uv * requested >= MIN_GUTTER_TEXELS:
        return requested, None
    size = requested
    while size < MAX_AUTO_MAP_SIZE and atlas.gutter_uv * size < MIN_GUTTER_TEXELS:
        size *= 2
    if atlas.gutter_uv * size >= MIN_GUTTER_TEXELS:
        return size, (f"map size {size} instead of {requested}: the grid atlas's gaps are "
                      f"{atlas.gutter_uv * requested:.1f} texels at {requested}, the bake needs {MIN_GUTTER_TEXELS:g}")
    needed = MIN_GUTTER_TEXELS / atlas.gutter_uv
    faces_that_fit = 2 * int(np.sqrt(2) * GRID_GAP * MAX_AUTO_MAP_SIZE / MIN_GUTTER_TEXELS) ** 2
    raise OimError(f"{path}: the grid atlas ({atlas.note.split('; ')[0]}) would need maps of {needed:,.0f} texels a side "
                   f"to keep its triangles apart, more than --map-size allows ({MAX_AUTO_MAP_SIZE}); use --simplify {faces_that_fit} "
                   f"(or fewer faces), or give xatlas longer with --unwrap-timeout")


def _grid_side(face_count: int) -> int:
    return int(np.ceil(np.sqrt((face_count + 1) // 2)))


class UnwrapFailed(Exception):
    """xatlas crashed, timed out or returned nonsense; the message says which."""

    def __init__(self, message: str, timed_out: bool = False):
        super().__init__(message)
        self.timed_out = timed_out


def xatlas_work_split(model: Model, extra_levels: int = 0) -> tuple[np.ndarray, float]:
    """How to cut the unwrap into work xatlas does fast: a piece index per face (F,) int32, and
    the largest chart area xatlas may grow (0: no limit).

    Pieces are halves of halves along the longest side of their face centres (a k-d split), so
    they are compact and of equal face counts; small meshes stay whole, as xatlas makes its
    best atlases when it sees the whole surface.
    """
    face_count = len(model.faces)
    piece = np.zeros(face_count, np.int32)
    if face_count <= SPLIT_ABOVE_FACES:
        return piece, 0.0
    corners = model.positions[model.faces].astype(np.float64)
    centres = corners.mean(axis=1)
    areas = np.linalg.norm(np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]), axis=1) / 2
    face_normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    face_normals /= np.maximum(np.linalg.norm(face_normals, axis=1, keepdims=True), 1e-300)
    deviation = float(np.mean(1 - np.einsum("fk,fck->fc", face_normals, model.normals[model.faces].astype(np.float64))))
    faces_per_chart = FACES_PER_CHART_ROUGH if deviation >= ROUGH_DEVIATION else FACES_PER_CHART
    levels = int(np.ceil(np.log2(max(face_count / FACES_PER_PIECE, 1.0)))) + extra_levels
    groups = [np.arange(face_count)]
    for _ in range(levels):
        halves = []
        for group in groups:
            extent = np.ptp(centres[group], axis=0)
            order = group[np.argsort(centres[group, int(np.argmax(extent))], kind="stable")]
            halves += [order[: len(order) // 2], order[len(order) // 2:]]
        groups = halves
    for index, group in enumerate(groups):
        piece[group] = index
    return piece, float(areas.sum() * faces_per_chart / face_count)


def _worker_command(request: Path, answer: Path) -> list[str]:
    return [sys.executable, "-m", "app.core.unwrap_worker", str(request), str(answer)]


def unwrap_with_xatlas(model: Model, timeout_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, int]:
    """Run xatlas in a child process so that its segfaults and hangs cannot take this one down.

    Returns vertex_map, faces, uvs, the gutter between charts in UV units, and the chart count.
    xatlas can return overlapping charts (it flattens each piece of a perfectly regular icosphere
    whole, and a quarter sphere folds over itself), so every result is checked like a model's own
    UVs; a split mesh is then retried once in pieces half as large.
    """
    deadline = time.monotonic() + timeout_s
    for extra_levels in (0, 1):
        piece, max_chart_area = xatlas_work_split(model, extra_levels)
        vertex_map, faces, uvs, gutter, charts = _run_xatlas_worker(model, piece, max_chart_area, deadline, timeout_s)
        overlap = uv_atlas_problem(uvs, faces)
        if overlap is None:
            return vertex_map, faces, uvs, gutter, charts
        if piece.max() == 0:
            break
    raise UnwrapFailed(f"gave an invalid atlas ({overlap})")


def _run_xatlas_worker(model: Model, piece: np.ndarray, max_chart_area: float, deadline: float, timeout_s: float):
    with tempfile.TemporaryDirectory(prefix="oim-unwrap-") as scratch:
        request, answer = Path(scratch) / "mesh.npz", Path(scratch) / "atlas.npz"
        np.savez(request, positions=model.positions, normals=model.normals, faces=model.faces, piece=piece,
                 max_chart_area=max_chart_area, resolution=XATLAS_RESOLUTION, padding=XATLAS_PADDING)
        try:
            run = subprocess.run(
                _worker_command(request, answer),
                capture_output=True, timeout=max(deadline - time.monotonic(), 0.01), cwd=Path(__file__).resolve().parents[2],
            )
        except subprocess.TimeoutExpired:
            raise UnwrapFailed(f"took longer than {timeout_s:g} s", timed_out=True) from None
        if run.returncode != 0:
            last_line = (run.stderr.decode(errors="replace").strip().splitlines() or [""])[-1]
            how = f"crashed (signal {-run.returncode})" if run.returncode < 0 else f"failed (exit {run.returncode}: {last_line})"
            raise UnwrapFailed(how)
        try:
            with np.load(answer, allow_pickle=False) as result:
                vertex_map, faces, uvs = result["vertex_map"], result["faces"], result["uvs"]
                atlas_size, charts, atlases = result["atlas_size"], int(result["chart_count"]), int(result["atlas_count"])
        except (OSError, KeyError, ValueError) as error:
            raise UnwrapFailed(f"gave an unreadable result ({error})") from None
    problem = _atlas_arrays_problem(vertex_map, faces, uvs, len(model.positions))
    if problem is None and len(faces) != len(model.faces):
        problem = "face count changed"
    if problem is None and atlases != 1:
        problem = f"{atlases} atlases instead of one"
    if problem is not None:
        raise UnwrapFailed(f"gave an invalid atlas ({problem})")
    # The padding is in texels of the atlas xatlas made, which may be larger than XATLAS_RESOLUTION.
    return vertex_map, faces, uvs, XATLAS_PADDING / float(max(atlas_size)), charts


def grid_atlas(faces: np.ndarray, gap: float = GRID_GAP) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pair triangles into square cells on a grid: always succeeds, never overlaps.

    Each triangle gets its own three vertices (vertex_map repeats the originals, so normals stay
    smooth); the lower-left and upper-right halves of a cell hold two triangles with `gap` (a
    fraction of the cell) between them and around them, so each can be dilated on its own.
    """
    count = len(faces)
    side = _grid_side(count)
    cell = np.arange(count) // 2
    origin = np.stack([cell % side, cell // side], axis=1).astype(np.float64)
    t = gap
    lower = np.array([[t, t], [1 - 2 * t, t], [t, 1 - 2 * t]])
    upper = np.array([[1 - t, 2 * t], [1 - t, 1 - t], [2 * t, 1 - t]])
    corners = np.where((np.arange(count) % 2 == 0)[:, None, None], lower, upper)  # (F, 3, 2)
    uvs = ((origin[:, None, :] + corners) / side).reshape(-1, 2)
    vertex_map = np.asarray(faces, dtype=np.uint32).reshape(-1)
    new_faces = np.arange(3 * count, dtype=np.uint32).reshape(-1, 3)
    return vertex_map, new_faces, uvs.astype(np.float32)


def uv_atlas_problem(uvs: np.ndarray, faces: np.ndarray) -> str | None:
    """Why these UVs cannot hold the maps (outside [0,1], collapsed or overlapping charts), or None."""
    if not np.isfinite(uvs).all():
        return "non-finite UVs"
    if uvs.min() < -1e-6 or uvs.max() > 1 + 1e-6:
        return f"UVs outside [0, 1] (from {uvs.min():.3g} to {uvs.max():.3g}), so texels repeat"
    corners = uvs[faces].astype(np.float64)
    area = np.abs(_cross2(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])) / 2
    collapsed = float((area < 1e-12).mean())
    if collapsed > 0.01:
        return f"{collapsed:.0%} of the faces have zero area in UV space"
    coverage = uv_coverage(uvs, faces, OVERLAP_CHECK_SIZE)
    covered = np.count_nonzero(coverage)
    overlapped = np.count_nonzero(coverage > 1)
    if covered == 0 or overlapped > OVERLAP_TOLERANCE * covered:
        return f"charts overlap on {overlapped / max(covered, 1):.1%} of the covered texels"
    return None


def uv_coverage(uvs: np.ndarray, faces: np.ndarray, size: int) -> np.ndarray:
    """How many triangles strictly contain each texel centre of a size x size grid: (size, size) int32.

    Vectorised by bucketing triangles on the size of their bounding box, so a mesh of 100k small
    triangles costs a few numpy operations rather than 100k Python iterations.
    """
    triangles = uvs[faces].astype(np.float64) * size  # (F, 3, 2) in texels
    low = np.floor(triangles.min(axis=1) - 0.5).astype(np.int64)
    high = np.ceil(triangles.max(axis=1) - 0.5).astype(np.int64)
    # Bucket by the bounding box rounded up to powers of two in x and in y separately, so long thin
    # triangles do not pay for a square window.
    extent_bits = np.ceil(np.log2(np.maximum(high - low + 1, 1))).astype(np.int64)  # (F, 2)
    counts = np.zeros(size * size, dtype=np.int64)
    buckets, bucket_of = np.unique(extent_bits, axis=0, return_inverse=True)
    for bucket_index, (bits_x, bits_y) in enumerate(buckets):
        chosen = np.flatnonzero(bucket_of.reshape(-1) == bucket_index)
        offsets = np.stack(np.meshgrid(np.arange(1 << bits_x), np.arange(1 << bits_y), indexing="ij"), -1).reshape(-1, 2)
        chunk = max(1, (1 << 21) // len(offsets))
        for begin in range(0, len(chosen), chunk):
            part = chosen[begin:begin + chunk]
            texel = low[part, None, :] + offsets[None]  # (n, k, 2)
            centre = texel + 0.5
            a, b, c = (triangles[part, i, None, :] for i in range(3))
            w0, w1, w2 = _cross2(b - a, centre - a), _cross2(c - b, centre - b), _cross2(a - c, centre - c)
            inside = ((w0 > 0) & (w1 > 0) & (w2 > 0)) | ((w0 < 0) & (w1 < 0) & (w2 < 0))
            inside &= (texel >= 0).all(-1) & (texel < size).all(-1)
            flat = texel[..., 1] * size + texel[..., 0]
            counts += np.bincount(flat[inside], minlength=size * size)
    return counts.reshape(size, size).astype(np.int32)


def _cross2(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def _cache_path(model: Model, cache_dir: Path | None) -> Path:
    settings = (ATLAS_FORMAT, XATLAS_RESOLUTION, XATLAS_PADDING, SPLIT_ABOVE_FACES, FACES_PER_PIECE, FACES_PER_CHART,
                FACES_PER_CHART_ROUGH, ROUGH_DEVIATION)
    return entry_path("atlas", [model.positions, model.normals, model.faces, settings], cache_dir)


def _read_cache(path: Path, model: Model) -> tuple[np.ndarray, np.ndarray, np.ndarray, str, str, float, int] | None:
    """The cached atlas, or None when absent or corrupt (a corrupt entry is deleted and rebuilt)."""

    def valid(entry) -> bool:
        problem = _atlas_arrays_problem(entry["vertex_map"], entry["faces"], entry["uvs"], len(model.positions))
        return problem is None and len(entry["faces"]) == len(model.faces)

    entry = read_entry(path, valid)
    if entry is None:
        return None
    return (entry["vertex_map"], entry["faces"], entry["uvs"], str(entry["source"]), str(entry["note"]),
            float(entry["gutter_uv"]), int(entry["charts"]))


def _write_cache(path: Path, vertex_map, faces, uvs, source: str, note: str, gutter_uv: float, charts: int) -> None:
    write_entry(path, vertex_map=vertex_map, faces=faces, uvs=uvs, source=np.str_(source), note=np.str_(note),
                gutter_uv=np.float64(gutter_uv), charts=np.int64(charts))


def _atlas_arrays_problem(vertex_map, faces, uvs, vertex_count: int) -> str | None:
    if vertex_map.ndim != 1 or faces.ndim != 2 or faces.shape[1:] != (3,) or uvs.shape != (len(vertex_map), 2):
        return "wrong array shapes"
    if len(vertex_map) and (vertex_map.min() < 0 or vertex_map.max() >= vertex_count):
        return "vertex map out of range"
    if len(faces) and (faces.min() < 0 or faces.max() >= len(vertex_map)):
        return "face indices out of range"
    if not np.isfinite(uvs).all() or uvs.min() < -1e-6 or uvs.max() > 1 + 1e-6:
        return "UVs outside [0, 1]"
    return None
