#!/usr/bin/env python3
"""Where a `oim shot --mode oim --size 1024x1024` start goes, phase by phase, warm and cold.

    python docs/scripts/issue12_startup_phases.py [--runs 5]

Each run is a fresh process (`-c` of the code below) that does what `oim shot` does, in the same
order, and prints the wall time of each phase: Python start to the first import, the imports, the
EGL context, loading (cached or not), unwrapping, baking, drawing (with the read-back that waits
for it) and encoding the PNG. Cold runs start with an empty cache. The context is made here in the
main thread, after the imports, so its own cost shows (`oim shot` makes it on a thread while the
imports run). Medians over the runs.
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

PHASES = r'''
import json, sys, time
marks = [("python start", float(sys.argv[1]))]
def mark(name): marks.append((name, time.time()))
mark("python start")
import numpy, moderngl
from pyglm import glm
mark("import numpy, moderngl, pyglm")
from oim.commands.shot import run_shot
from oim.core.lighting.light import Lighting
from oim.gl.scene import SceneRenderer
from oim.gl.bake import bake_oim_maps
from oim.gl.modes import ModeName
from oim.compose import encode_png
from oim.core.camera import OrbitCamera
from oim.core.lighting.precision import PRECISIONS
from oim.gl.context import create_headless_context
mark("import oim")
ctx = create_headless_context()
mark("EGL context")
from oim.pipeline import prepare_model
prepared = prepare_model(None)
marks.append(("load (and import the loader)", marks[-1][1] + prepared.load_s))
mark("unwrap")
maps = bake_oim_maps(ctx, prepared.model, 1024, prepared.atlas.gutter_uv)
mark("bake (or read it from the cache)")
scene = SceneRenderer(ctx, prepared.model, maps, PRECISIONS["8bit"], "bilinear", (1024, 1024))
frame = scene.frame(OrbitCamera(), Lighting((0.3, 0.5, 0.8), material=(0.9, 0.85, 0.75)))
pixels = scene.image_uint8(ModeName.OIM, frame)
mark("draw OIM and read it back")
png = encode_png(pixels)
open(sys.argv[2], "wb").write(png)
mark("PNG")
print(json.dumps([(name, end - start) for (_, start), (name, end) in zip(marks, marks[1:])]))
'''


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()
    scratch = Path(tempfile.mkdtemp(prefix="oim-phases-"))
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env.update(PYTHONPATH=str(ROOT / "app"), OIM_CACHE_DIR=str(scratch / "cache"))
    subprocess.run([sys.executable, "-m", "compileall", "-q", str(ROOT / "app" / "oim")], check=True, stdout=subprocess.DEVNULL)
    try:
        print(f"load average: {os.getloadavg()}; {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")
        for label, cold in (("cold (empty cache)", True), ("warm", False)):
            rows = []
            for _ in range(args.runs):
                if cold:
                    shutil.rmtree(scratch / "cache", ignore_errors=True)
                else:
                    subprocess.run([sys.executable, "-c", PHASES, str(time.time()), str(scratch / "x.png")], cwd=ROOT, env=env,
                                   capture_output=True)  # fills the cache
                done = subprocess.run([sys.executable, "-c", PHASES, str(time.time()), str(scratch / "x.png")], cwd=ROOT, env=env,
                                      capture_output=True, text=True, check=True)
                rows.append(json.loads(done.stdout.strip().splitlines()[-1]))
            print(f"\n{label}, median of {args.runs} runs (ms):")
            totals = [sum(seconds for _, seconds in row) for row in rows]
            for index, (name, _) in enumerate(rows[0]):
                print(f"  {name:>34}: {statistics.median(row[index][1] for row in rows) * 1e3:7.1f}")
            print(f"  {'total':>34}: {statistics.median(totals) * 1e3:7.1f}")
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


if __name__ == "__main__":
    main()
