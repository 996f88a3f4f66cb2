#!/usr/bin/env python3
"""Where a cold `oim shot --mode oim --size 1024x1024` goes: the real command, its parts timed.

    python docs/scripts/cold_start_parts.py [--runs 5]

Each run is a fresh process with an empty cache that wraps a wall-clock timer around the parts of
the shot (the wait for xatlas's child, the overlap check, the bake's GPU and CPU halves and its
draw, the PNG) and then runs `oim`'s own `main`. The xatlas child is started first, before numpy
is imported, as `oim shot` starts it (the EGL thread starts a little later here, after the
imports that the timers need). Medians over the runs, in ms; the parts nest (the bake holds its
halves) and the whole process is timed from outside.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

CHILD = r'''
import functools, json, sys, time
parts = {}
def timed(owner, name, label):
    original = getattr(owner, name)
    @functools.wraps(original)
    def wrapper(*args, **kwargs):
        start = time.perf_counter()
        try:
            return original(*args, **kwargs)
        finally:
            parts[label] = parts.get(label, 0.0) + time.perf_counter() - start
    setattr(owner, name, wrapper)
start = time.perf_counter()
from oim.core.unwrap import prestarted as prestarted_unwrap  # no numpy: the xatlas child starts first, as `oim shot` starts it
from oim.core.mesh.options import ModelOptions
from oim.resources import model_path
prestarted_unwrap.start_early(model_path(None), ModelOptions())
from oim import cli
import oim.commands.shot as shot
from oim.core.unwrap import atlas
from oim.gl import bake, scene
parts["import numpy, moderngl, the renderer"] = time.perf_counter() - start
timed(prestarted_unwrap.PrestartedUnwrap, "run", "wait for xatlas's child")
timed(atlas, "uv_atlas_problem", "overlap check")
timed(shot, "prepare_model", "load and unwrap (all)")
timed(bake, "rasterise_surface", "bake: rasterise on the GPU, read back")
timed(bake, "finish_bake", "bake: dilate, renormalise, 8-bit maps")
timed(shot, "bake_oim_maps", "bake (all)")
timed(scene.SceneRenderer, "image_uint8", "draw OIM, read back")
timed(shot, "save_png", "PNG")
code = cli.main(["shot", "--mode", "oim", "--size", "1024x1024", "--out", sys.argv[1]])
print(json.dumps({key: value * 1000 for key, value in parts.items()}))
'''


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    runs = parser.parse_args().runs
    results, wall = [], []
    with tempfile.TemporaryDirectory() as scratch:
        for _ in range(runs):
            cache = Path(scratch) / "cache"
            shutil.rmtree(cache, ignore_errors=True)
            env = {**{k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}, "OIM_CACHE_DIR": str(cache),
                   "PYTHONPATH": str(ROOT / "app")}
            started = time.perf_counter()
            done = subprocess.run([sys.executable, "-c", CHILD, str(Path(scratch) / "shot.png")], env=env, cwd=ROOT,
                                  capture_output=True, text=True, check=True)
            wall.append((time.perf_counter() - started) * 1000)
            results.append(json.loads(done.stdout.strip().splitlines()[-1]))
    print(f"cold `oim shot --mode oim --size 1024x1024`, median of {runs} runs (ms), load {os.getloadavg()[0]:.2f}:")
    for key in results[0]:
        print(f"  {key:42} {statistics.median(r[key] for r in results):7.1f}")
    print(f"  {'whole process':42} {statistics.median(wall):7.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
