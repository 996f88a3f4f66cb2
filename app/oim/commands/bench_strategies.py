"""`oim bench`'s strategy series: the six ways of getting the terms to the framebuffer
(core/lighting/strategies.py) side by side on one model's maps, at each precision of the plan."""

from __future__ import annotations

from dataclasses import replace

from oim import defaults
from oim.core.lighting.precision import PRECISIONS
from oim.core.lighting.strategies import STRATEGIES
from oim.gl.bake import Filtering
from oim.gl.modes import ModeName

STRATEGY_METHOD = "strategy"  # BenchPoint.method of the series; the plot names each point by its strategy


def strategy_count(plan) -> int:
    return len(defaults.STRATEGY_NAMES) * len(plan.precisions)


def strategy_series(scene, maps, camera, lighting, plan, measure) -> None:
    """One point a strategy and precision, bilinear, these maps; `measure` as run_bench's
    (it times, measures against the reference and records the point)."""
    for precision in plan.precisions:
        scene.set_maps(maps, PRECISIONS[precision], Filtering.BILINEAR)
        for name in defaults.STRATEGY_NAMES:
            frame = scene.frame(camera, replace(lighting, strategy=name))
            draws = STRATEGIES[name].draw_count(frame.plan)
            skipped = sum(not step.drawn for step in frame.plan)
            measure(ModeName.OIM, frame, STRATEGY_METHOD, f"{name}, {precision}, {maps.size}² bilinear", None,
                    map_size=maps.size, precision=precision, filtering=Filtering.BILINEAR, passes_drawn=draws,
                    passes_skipped=skipped, strategy=name)
