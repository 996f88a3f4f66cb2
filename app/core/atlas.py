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

ATLAS_FORMAT = 1  # bump when the cached arrays or their meaning change
XATLAS_RESOLUTION = 1024  # xatlas packs charts for this many texels...
XATLAS_PADDING = 8  # ...with this many texels between charts (mip level 2 stays inside its chart)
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


def prepare_atlas(
    model: Model, *, cache_dir: Path | None = None, timeout_s: float = DEFAULT_UNWRAP_TIMEOUT_S, worker=None
) -> tuple[Model, AtlasInfo]:
    """Return the model with per-vertex UVs for baking, and where they came from.

    `worker`: a PrestartedUnwrap (app/core/prestarted_unwrap.py) to unwrap with, if xatlas is needed.
    """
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
        vertex_map, faces, uvs, source, note = cached
        seconds = time.perf_counter() - start
        return model.with_vertices(vertex_map, faces, uvs), AtlasInfo(source, note, seconds, True, _gutter(source, len(faces)))

    try:
        vertex_map, faces, uvs = unwrap_with_xatlas(model, timeout_s, worker)
        source, note, cacheable = "xatlas", why_not_own + "unwrapped with xatlas", True
    except UnwrapFailed as failure:
        vertex_map, faces, uvs = grid_atlas(model.faces)
        source, note = "grid", why_not_own + f"xatlas {failure}; fell back to one grid cell per pair of triangles"
        cacheable = not failure.timed_out  # a longer --unwrap-timeout next time may succeed
    if cacheable:
        _write_cache(cache_file, vertex_map, faces, uvs, source, note)
    seconds = time.perf_counter() - start
    info = AtlasInfo(source, note, seconds, False, _gutter(source, len(faces)), final=cacheable)
    return model.with_vertices(vertex_map, faces, uvs), info


def _gutter(source: str, face_count: int) -> float:
    if source == "xatlas":
        return XATLAS_PADDING / XATLAS_RESOLUTION
    # Grid: the two triangles of a cell face each other across sqrt(2) * gap.
    return np.sqrt(2) * GRID_GAP / _grid_side(face_count)


def _grid_side(face_count: int) -> int:
    return int(np.ceil(np.sqrt((face_count + 1) // 2)))


class UnwrapFailed(Exception):
    """xatlas crashed, timed out or returned nonsense; the message says which."""

    def __init__(self, message: str, timed_out: bool = False):
        super().__init__(message)
        self.timed_out = timed_out


def unwrap_with_xatlas(model: Model, timeout_s: float, worker=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Run xatlas in a child process so that its segfaults and hangs cannot take this one down
    (`worker`'s, started beforehand, or a new one)."""
    with tempfile.TemporaryDirectory(prefix="oim-unwrap-") as scratch:
        request, answer = Path(scratch) / "mesh.npz", Path(scratch) / "atlas.npz"
        np.savez(request, positions=model.positions, normals=model.normals, faces=model.faces,
                 resolution=XATLAS_RESOLUTION, padding=XATLAS_PADDING)
        try:
            if worker is not None:
                returncode, stderr = worker.run(request, answer, timeout_s)
            else:
                run = subprocess.run(
                    [sys.executable, "-m", "app.core.unwrap_worker", str(request), str(answer)],
                    capture_output=True, timeout=timeout_s, cwd=Path(__file__).resolve().parents[2],
                )
                returncode, stderr = run.returncode, run.stderr
        except subprocess.TimeoutExpired:
            raise UnwrapFailed(f"took longer than {timeout_s:g} s", timed_out=True) from None
        if returncode != 0:
            last_line = (stderr.decode(errors="replace").strip().splitlines() or [""])[-1]
            how = f"crashed (signal {-returncode})" if returncode < 0 else f"failed (exit {returncode}: {last_line})"
            raise UnwrapFailed(how)
        try:
            with np.load(answer, allow_pickle=False) as result:
                vertex_map, faces, uvs = result["vertex_map"], result["faces"], result["uvs"]
        except (OSError, KeyError, ValueError) as error:
            raise UnwrapFailed(f"gave an unreadable result ({error})") from None
    problem = _atlas_arrays_problem(vertex_map, faces, uvs, len(model.positions))
    if problem is not None or len(faces) != len(model.faces):
        raise UnwrapFailed(f"gave an invalid atlas ({problem or 'face count changed'})")
    return vertex_map, faces, uvs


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
    settings = (ATLAS_FORMAT, XATLAS_RESOLUTION, XATLAS_PADDING)
    return entry_path("atlas", [model.positions, model.normals, model.faces, settings], cache_dir)


def _read_cache(path: Path, model: Model) -> tuple[np.ndarray, np.ndarray, np.ndarray, str, str] | None:
    """The cached atlas, or None when absent or corrupt (a corrupt entry is deleted and rebuilt)."""

    def valid(entry) -> bool:
        problem = _atlas_arrays_problem(entry["vertex_map"], entry["faces"], entry["uvs"], len(model.positions))
        return problem is None and len(entry["faces"]) == len(model.faces)

    entry = read_entry(path, valid)
    if entry is None:
        return None
    return entry["vertex_map"], entry["faces"], entry["uvs"], str(entry["source"]), str(entry["note"])


def _write_cache(path: Path, vertex_map, faces, uvs, source: str, note: str) -> None:
    write_entry(path, vertex_map=vertex_map, faces=faces, uvs=uvs, source=np.str_(source), note=np.str_(note))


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
