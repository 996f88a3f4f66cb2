#!/usr/bin/env python3
"""Where a batch's time goes, thread by thread: wall and CPU time of each stage of
`oim shot M1 ... M10 --out-dir D`, run in this process on ten copies of the bundled models.

    python docs/scripts/batch_threads.py [--models 10]

The main thread draws (draw_shot), the measuring thread measures (finish_shot, measure_images)
and the PNG thread makes the heatmaps and sheets and deflates (paint_heatmap, _side_by_side,
save_png). A stage whose wall time is well above its CPU time waited: for the GIL, for llvmpipe
(glFinish) or for a core. The slowest thread's wall time is about the batch's, less start-up.
The model files stay in the temporary folder's oim-batch-threads/, so that a second run finds
their unwraps and maps cached: run it twice, and read the second.
"""

from __future__ import annotations

import argparse
import collections
import shutil
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import oim.commands.shot as shot  # noqa: E402
import oim.gl.scene as scene  # noqa: E402

spans = collections.defaultdict(lambda: [0.0, 0.0, 0])  # (thread, stage) -> wall s, CPU s, calls


def timed(owner, name: str, label: str | None = None) -> None:
    function = getattr(owner, name)

    def wrapper(*args, **kwargs):
        wall, cpu = time.perf_counter(), time.thread_time()
        try:
            return function(*args, **kwargs)
        finally:
            span = spans[(threading.current_thread().name.split("_")[0], label or name)]
            span[0] += time.perf_counter() - wall
            span[1] += time.thread_time() - cpu
            span[2] += 1

    setattr(owner, name, wrapper)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--models", type=int, default=10)
    args = parser.parse_args()
    for name in ("draw_shot", "finish_shot", "measure_images", "paint_heatmap", "_side_by_side", "save_png",
                 "reference_and_mask", "bake_oim_maps", "prepare_model"):
        timed(shot, name)
    timed(scene.SceneRenderer, "image_uint8", "SceneRenderer.image_uint8")
    from oim.cli import main as oim

    scratch = Path(tempfile.gettempdir()) / "oim-batch-threads"
    scratch.mkdir(exist_ok=True)
    names = ["bunny.ply", "noisy_sphere.ply", "ridged_torus.obj"]
    files = []
    for index in range(args.models):
        source = ROOT / "assets" / names[index % len(names)]
        files.append(scratch / f"m{index:02d}{source.suffix}")
        if not files[-1].exists():
            shutil.copy(source, files[-1])
    start = time.perf_counter()
    oim(["shot", *map(str, files), "--out-dir", str(scratch / "out")])
    whole = time.perf_counter() - start
    print(f"\n{args.models} models in {whole:.2f} s (in this process: no interpreter start-up or imports)")
    print(f"{'thread':12s} {'stage':28s} {'calls':>5s} {'wall s':>7s} {'CPU s':>7s}")
    for (thread, stage), (wall, cpu, calls) in sorted(spans.items()):
        print(f"{thread:12s} {stage:28s} {calls:5d} {wall:7.3f} {cpu:7.3f}")


if __name__ == "__main__":
    main()
