"""Issue 13's figures: OIM against the per-pixel reference (same normals) with charts spanning hard
edges (before) and cut at them (after), on the hard-edged models and the bundled ones.

    OIM_CACHE_DIR=$(mktemp -d) .venv/bin/python docs/scripts/hard_edges.py [--pictures DIR] [--timing N]

1024 x 1024 maps, 8-bit, bilinear, 800 x 800 pixels, the default light and camera. "Before" on the
bundled models is the code before crease normals: smooth normals (crease 180), xatlas's default
normal-seam weight; "after" is the default now (crease 30, charts cut). Prints a markdown table.
--timing N: unwrap (fresh cache) and bake of the hard-edged models, spanning and cut interleaved
(A B A B ...) N times, medians and ratio (this machine is shared: single timings are noise).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from oim import defaults
from oim.compose import save_png
from oim.core.camera import OrbitCamera
from oim.core.lighting.light import Lighting, unit_light_direction
from oim.core.lighting.precision import PRECISIONS
from oim.core.mesh.hard_edged import HARD_EDGED_MODELS
from oim.core.mesh.model import load_model
from oim.core.metrics import error_heatmap, error_metrics
from oim.core.unwrap.atlas import prepare_atlas
from oim.core.unwrap.checks import chart_statistics, hard_edges_spanned
from oim.gl.bake import bake_oim_maps
from oim.gl.context import create_headless_context
from oim.gl.modes import ModeName
from oim.gl.scene import SceneRenderer, reference_and_mask
from oim.resources import bundled_model


def measure(ctx, name, model, cut, pictures):
    with tempfile.TemporaryDirectory() as scratch:
        start = time.perf_counter()
        atlased, atlas = prepare_atlas(model, cache_dir=Path(scratch), cut_hard_edges=cut)
        unwrap_s = time.perf_counter() - start
    start = time.perf_counter()
    maps = bake_oim_maps(ctx, atlased, 1024, atlas.gutter_uv, use_cache=False)
    bake_s = time.perf_counter() - start
    lighting = Lighting(tuple(unit_light_direction(defaults.LIGHT_WORLD)), material=defaults.MATERIAL_COLOUR)
    scene = SceneRenderer(ctx, atlased, maps, PRECISIONS["8bit"], "bilinear", (800, 800))
    try:
        frame = scene.frame(OrbitCamera(), lighting)
        reference, mask = reference_and_mask(scene, scene, frame)
        images = {mode: scene.image(mode, frame) for mode in (ModeName.VERTEX, ModeName.OIM)}
    finally:
        scene.release()
    errors = {mode: error_metrics(image, reference, mask) for mode, image in images.items()}
    if pictures:
        tag = f"{name.replace(' ', '-')}-{'cut' if cut else 'spanning'}"
        save_png(pictures / f"{tag}-oim-error.png", error_heatmap(images[ModeName.OIM], reference, mask, 8.0))
    charts = chart_statistics(atlased, 1024)
    hard, spanned = hard_edges_spanned(atlased)
    oim, vertex = errors[ModeName.OIM], errors[ModeName.VERTEX]
    print(f"| {name} | {'cut' if cut else 'spanning'} | {len(atlased.faces):,} | {atlas.source} | {hard:,} / {spanned:,} | {charts.charts:,} | "
          f"{float(maps.covered.mean()):.3f} | {charts.smallest_chart_texels:.0f} | {charts.smallest_triangle_texels:.1f} | {unwrap_s:.2f} | "
          f"{bake_s:.2f} | {vertex.max_lsb:.2f} / {vertex.rmse_lsb:.3f} | {oim.max_lsb:.2f} / {oim.rmse_lsb:.3f} / {oim.p99_lsb:.2f} |", flush=True)


def unwrap_and_bake_s(ctx, model, cut) -> tuple[float, float]:
    with tempfile.TemporaryDirectory() as scratch:
        start = time.perf_counter()
        atlased, atlas = prepare_atlas(model, cache_dir=Path(scratch), cut_hard_edges=cut)
        unwrap_s = time.perf_counter() - start
    start = time.perf_counter()
    bake_oim_maps(ctx, atlased, 1024, atlas.gutter_uv, use_cache=False)
    return unwrap_s, time.perf_counter() - start


def timing(ctx, repeats: int) -> None:
    print("| model | unwrap s spanning / cut (ratio) | bake s spanning / cut (ratio) |")
    print("| --- | --- | --- |")
    models = {**HARD_EDGED_MODELS, "bunny.ply (crease 30)": lambda: load_model(bundled_model("bunny.ply"))}
    for name, make in models.items():
        model = make()
        runs = {False: [], True: []}
        for _ in range(repeats):
            for cut in (False, True):  # interleaved, so the machine's noise falls on both alike
                runs[cut].append(unwrap_and_bake_s(ctx, model, cut))
        (u0, b0), (u1, b1) = (np.median(np.array(runs[cut]), axis=0) for cut in (False, True))
        print(f"| {name} | {u0:.2f} / {u1:.2f} ({u1 / u0:.2f}) | {b0:.3f} / {b1:.3f} ({b1 / b0:.2f}) |", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--pictures", type=Path)
    parser.add_argument("--timing", type=int, default=0, metavar="N")
    args = parser.parse_args()
    ctx = create_headless_context()
    if args.timing:
        timing(ctx, args.timing)
        ctx.release()
        return
    print("| model | charts at hard edges | faces | UVs | hard edges / spanned | charts | texel use | smallest chart (texels) | "
          "smallest triangle (texels) | unwrap s | bake s | per-vertex max / RMSE | OIM max / RMSE / p99 |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for name, make in HARD_EDGED_MODELS.items():
        model = make()
        for cut in (False, True):
            measure(ctx, name, model, cut, args.pictures)
    for file in ("bunny.ply", "noisy_sphere.ply", "ridged_torus.obj"):
        path = bundled_model(file)
        measure(ctx, f"{file} (crease 180)", load_model(path, crease_deg=180.0), False, args.pictures)
        measure(ctx, f"{file} (crease 30)", load_model(path), True, args.pictures)
    ctx.release()


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
