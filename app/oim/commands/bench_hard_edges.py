"""`oim bench`'s hard-edge series: what cutting the atlas at hard edges costs (charts, texels, bake
time) against the error it removes, on the hard-edged models of `oim.core.mesh.hard_edged`.

For each model and map size, OIM is measured twice against the same per-pixel reference: with the
atlas as it was before (own UVs kept although a chart spans hard edges, xatlas's default
normal-seam weight) and with charts cut at hard edges; per-vertex once, for scale.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from oim.core.lighting.passes import drawn_passes
from oim.core.lighting.precision import PRECISIONS
from oim.core.mesh.hard_edged import HARD_EDGED_MODELS
from oim.core.metrics import error_metrics
from oim.core.unwrap.atlas import prepare_atlas
from oim.core.unwrap.checks import chart_statistics
from oim.gl.bake import Filtering, bake_oim_maps
from oim.gl.modes import ModeName
from oim.gl.scene import SceneRenderer, reference_and_mask

ATLASES = {False: "OIM, charts span hard edges", True: "OIM, charts cut at hard edges"}


def hard_edge_series(ctx, plan, camera, lighting, progress, point_type) -> list:
    """BenchPoints (`point_type`) for every hard-edged model x atlas x map size, and per-vertex."""
    points = []
    with tempfile.TemporaryDirectory(prefix="oim-bench-atlas-") as scratch:  # both atlases fresh: unwrap time is real
        for name, make in HARD_EDGED_MODELS.items():
            model = make()
            for cut, method in ATLASES.items():
                start = time.perf_counter()
                atlased, atlas = prepare_atlas(model, cache_dir=Path(scratch), cut_hard_edges=cut)
                unwrap_s = time.perf_counter() - start
                for map_size in plan.hard_edge_map_sizes:
                    start = time.perf_counter()
                    maps = bake_oim_maps(ctx, atlased, map_size, atlas.gutter_uv, use_cache=False)
                    bake_s = time.perf_counter() - start
                    charts = chart_statistics(atlased, map_size)
                    scene = SceneRenderer(ctx, atlased, maps, PRECISIONS["8bit"], Filtering.BILINEAR, plan.size)
                    try:
                        frame = scene.frame(camera, lighting)
                        reference, mask = reference_and_mask(scene, scene, frame)
                        modes = [ModeName.OIM] + ([ModeName.VERTEX] if cut and map_size == plan.hard_edge_map_sizes[0] else [])
                        for mode in modes:
                            timing = scene.frame_ms(mode, frame, frames=plan.frames, warmup=2)
                            error = error_metrics(scene.image(mode, frame), reference, mask)
                            oim = mode is ModeName.OIM
                            drawn = len(drawn_passes(frame.plan))
                            setting = f"{atlas.source} UVs, {map_size}²" if oim else f"{len(atlased.faces):,} faces"
                            points.append(point_type(
                                name, method if oim else "per-vertex (hard edges)", setting, len(atlased.faces),
                                map_size if oim else None, "8bit" if oim else None, Filtering.BILINEAR if oim else None,
                                timing.median_ms, timing.spread_ms, timing.gl_timer_ms, bake_s if oim else None,
                                drawn if oim else None, len(frame.plan) - drawn if oim else None,
                                error.max_lsb, error.rmse_lsb, error.p99_lsb, error.as_json()["psnr_db"],
                                charts=charts.charts if oim else None, texel_use=float(maps.covered.mean()) if oim else None,
                                smallest_chart_texels=charts.smallest_chart_texels if oim else None,
                                unwrap_s=unwrap_s if oim else None))
                            progress(f"{name}: {points[-1].method} {setting}")
                    finally:
                        scene.release()
    return points
