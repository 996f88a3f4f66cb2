"""Unwrap time and atlas quality on dense spheres, xatlas whole (before) against xatlas in pieces (after).

    python docs/scripts/dense_unwrap.py [RUNS] [--after-only]

Spheres: a 20,480-face and a 327,680-face icosphere, a 98,592-face latitude-longitude sphere
(trimesh.creation), and the 100,000-face bumpy sphere of high_to_low_speed.py. Per sphere, RUNS
unwraps from a cold start, before and after interleaved (B A B A ...), each in its child process
as `oim` runs it: wall time and the child's CPU time (this machine is shared, so CPU time is the
steadier figure). Then, once each, the atlas's quality: charts, the fraction of a 1024 x 1024 map
its triangles cover, and the OIM error (8-bit, bilinear, the default light, 800 x 800) at the map
size `oim shot` would use (a crash or timeout falls back to the grid, as `oim` does).
"""

from __future__ import annotations

import resource
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import trimesh

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

TIMEOUT_S = 120.0


def spheres():
    from high_to_low_speed import make_source

    from oim.core.mesh.model import build_model, load_model

    yield "icosphere 20k", build_model("ico20k", *_arrays(trimesh.creation.icosphere(subdivisions=5)))
    yield "uv sphere 100k", build_model("uv100k", *_arrays(trimesh.creation.uv_sphere(count=[158, 158])))
    bumpy = Path("/tmp/oim-bumpy-100k.ply")
    if not bumpy.exists():
        make_source(bumpy)
    yield "bumpy sphere 100k", load_model(bumpy)
    yield "icosphere 327k", build_model("ico327k", *_arrays(trimesh.creation.icosphere(subdivisions=7)))


def _arrays(mesh):
    return np.asarray(mesh.vertices), np.asarray(mesh.faces)


def unwrap(model, how: str):
    """(atlas arrays and gutter, or the failure), wall seconds, child CPU seconds."""
    from oim.core.unwrap.atlas import XATLAS_DEFAULT_NORMAL_SEAM_WEIGHT, UnwrapFailed, _run_xatlas_worker, unwrap_with_xatlas

    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    try:
        if how == "before":  # the whole mesh, default chart options: what oim did before issue 10
            whole = np.zeros(len(model.faces), np.int32)
            result = _run_xatlas_worker(model, whole, 0.0, time.monotonic() + TIMEOUT_S, TIMEOUT_S,
                                        XATLAS_DEFAULT_NORMAL_SEAM_WEIGHT)
        else:
            result = unwrap_with_xatlas(model, TIMEOUT_S)
    except UnwrapFailed as failure:
        result = failure
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return result, wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def oim_error(ctx, model, result) -> str:
    from oim import defaults
    from oim.core.camera import OrbitCamera
    from oim.core.lighting.light import Lighting, unit_light_direction
    from oim.core.lighting.passes import PassOrder
    from oim.core.lighting.precision import PRECISIONS
    from oim.core.metrics import error_metrics
    from oim.core.unwrap.atlas import AtlasInfo, grid_atlas, grid_gutter_uv, map_size_for_atlas
    from oim.core.unwrap.checks import uv_atlas_problem, uv_coverage
    from oim.errors import OimError
    from oim.gl.bake import bake_oim_maps
    from oim.gl.modes import ModeName
    from oim.gl.scene import SceneRenderer, reference_and_mask

    if isinstance(result, Exception):
        vertex_map, faces, uvs = grid_atlas(model.faces)
        atlas = AtlasInfo("grid", str(result), 0, False, grid_gutter_uv(len(faces)))
        charts = "grid"
    else:
        vertex_map, faces, uvs, gutter, charts = result
        atlas = AtlasInfo("xatlas", "", 0, False, gutter, charts=charts)
    overlap = uv_atlas_problem(uvs, faces)
    texel_use = float((uv_coverage(uvs, faces, 1024) > 0).mean())
    described = f"charts {charts}, texel use {texel_use:.3f}{'' if overlap is None else ', ' + overlap}"
    unwrapped = model.with_vertices(vertex_map, faces, uvs)
    try:
        size, _ = map_size_for_atlas(atlas, defaults.MAP_SIZE, model.path)
    except OimError:
        return described + "; refused (oim exits 2 naming --simplify)"
    maps = bake_oim_maps(ctx, unwrapped, size, atlas.gutter_uv)
    scene = SceneRenderer(ctx, unwrapped, maps, PRECISIONS["8bit"], "bilinear", (800, 800))
    try:
        lighting = Lighting(tuple(unit_light_direction(defaults.LIGHT_WORLD)), defaults.LIGHT_COLOUR, defaults.MATERIAL_COLOUR,
                            PassOrder.ADDITIVE_FIRST)
        frame = scene.frame(OrbitCamera(), lighting)
        reference, mask = reference_and_mask(scene, scene, frame)
        errors = {name: error_metrics(scene.image(name, frame), reference, mask) for name in (ModeName.VERTEX, ModeName.OIM)}
    finally:
        scene.release()
    oim, vertex = errors[ModeName.OIM], errors[ModeName.VERTEX]
    return (described + f"; map {size}: OIM max {oim.max_lsb:.2f} RMSE {oim.rmse_lsb:.2f} LSB"
            f" (per-vertex RMSE {vertex.rmse_lsb:.2f})")


def main(runs: int, hows: tuple[str, ...]) -> None:
    from oim.gl.context import create_headless_context

    ctx = create_headless_context()
    for name, model in spheres():
        times = {"before": [], "after": []}
        last = {}
        for _ in range(runs):
            for how in hows:
                result, wall, cpu = unwrap(model, how)
                times[how].append((wall, cpu))
                last[how] = result
        print(f"{name} ({len(model.faces):,} faces)", flush=True)
        for how in hows:
            walls, cpus = zip(*times[how])
            failed = f"  [{last[how]}]" if isinstance(last[how], Exception) else ""
            print(f"  {how:>6}: wall median {statistics.median(walls):6.2f} s ({', '.join(f'{w:.2f}' for w in walls)}), "
                  f"CPU median {statistics.median(cpus):6.2f} s{failed}", flush=True)
            print(f"          {oim_error(ctx, model, last[how])}", flush=True)
        if len(hows) == 2:
            ratio = statistics.median(w for w, _ in times["before"]) / statistics.median(w for w, _ in times["after"])
            print(f"  wall ratio before/after {ratio:.1f}", flush=True)
    ctx.release()


if __name__ == "__main__":
    numbers = [arg for arg in sys.argv[1:] if arg.isdigit()]
    main(int(numbers[0]) if numbers else 3, ("after",) if "--after-only" in sys.argv else ("before", "after"))
