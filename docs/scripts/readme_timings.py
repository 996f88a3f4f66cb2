"""The README's timings on this machine, as a user runs the commands: whole processes, medians.

    .venv/bin/python docs/scripts/readme_timings.py [RUNS]

Prints one Markdown table (with the machine, the GL renderer, the load average and the date) for
docs/BENCHMARKS.md. The viewer row needs a display (run under xvfb-run) and is left out without one.
"""

from __future__ import annotations

import datetime
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BUNNY = ROOT / "assets" / "bunny.ply"


def seconds(*args, env=None) -> float:
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "oim", *map(str, args)], check=True, cwd=ROOT, capture_output=True,
                   env={**os.environ, **(env or {})})
    return time.perf_counter() - start


def median(runs: int, *args, env_each=None) -> float:
    return statistics.median(seconds(*args, env=env_each() if env_each else None) for _ in range(runs))


def cpu_name() -> str:
    try:
        return next(line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name"))
    except (OSError, StopIteration):
        return platform.machine()


def main(runs: int) -> None:
    out = Path(tempfile.mkdtemp(prefix="oim-timings-"))
    rows = []
    seconds("shot", "--mode", "oim", "--size", "1024x1024", "--out", out / "w.png")  # fills the cache
    rows.append(("warm `oim shot --mode oim --size 1024x1024 --out F`", median(runs, "shot", "--mode", "oim", "--size", "1024x1024",
                                                                              "--out", out / "w.png")))
    rows.append(("the same, empty cache", median(runs, "shot", "--mode", "oim", "--size", "1024x1024", "--out", out / "c.png",
                                                  env_each=lambda: {"OIM_CACHE_DIR": tempfile.mkdtemp(prefix="oim-cold-")})))
    rows.append(("warm `oim shot --out-dir DIR` (all modes, metrics, heatmaps)", median(runs, "shot", "--out-dir", out / "d")))
    batch = median(max(1, runs // 2), "shot", *[BUNNY] * 10, "--out-dir", out / "b")
    rows.append(("10 models in one `oim shot M1 ... M10 --out-dir DIR`", batch))
    single = median(runs, "shot", BUNNY, "--out-dir", out / "s")
    rows.append((f"one of them alone (10 x = {10 * single:.2f} s; the batch is {batch / (10 * single):.2f} of it)", single))
    if os.environ.get("DISPLAY"):
        run = subprocess.run([sys.executable, "-m", "oim", "view", "--benchmark", "100"], cwd=ROOT, capture_output=True, text=True,
                             check=True)
        frame = json.loads(run.stdout.strip().splitlines()[-1])
        rows.append(("viewer frame, 3 panes, 1280x720 (`oim view --benchmark 100`), ms", round(frame["median_ms"], 1)))
    renderer = subprocess.run([sys.executable, "-c", "from oim.gl.context import create_headless_context as c; "
                               "i = c().info; print(i['GL_RENDERER'], i['GL_VERSION'])"], cwd=ROOT, capture_output=True, text=True,
                              env={**os.environ, "PYTHONPATH": str(ROOT / "app")}).stdout.strip()
    print(f"{cpu_name()}, {os.cpu_count()} cores, {renderer}; "
          f"load average {os.getloadavg()[0]:.1f} at the end; {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC; "
          f"medians of {runs} runs\n")
    print("| what | seconds |\n| --- | --- |")
    for what, value in rows:
        print(f"| {what} | {value:.3f} |" if isinstance(value, float) else f"| {what} | {value} |")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 5)
