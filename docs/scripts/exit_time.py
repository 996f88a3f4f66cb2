#!/usr/bin/env python3
"""How long `oim shot` takes to leave after its work is done: the normal exit against os._exit.

    python docs/scripts/exit_time.py [--runs 5]

Alternating runs of a warm `oim shot --mode oim --size 1024x1024` in a child that calls `main`,
notes the time when it returns, and then leaves either through sys.exit (Python's finalisation,
the libraries' exit handlers) or through os._exit as `oim` does; the time from that note to the
child being gone is printed, with the whole run.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CHILD = ("import os, sys, time\nfrom oim.cli import main\n"
         "code = main(['shot', '--mode', 'oim', '--size', '1024x1024', '--out', sys.argv[2]])\n"
         "sys.stderr.write(f'RETURNED {time.time():.6f}\\n'); sys.stderr.flush()\n"
         "os._exit(code) if sys.argv[1] == 'fast' else sys.exit(code)\n")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    runs = parser.parse_args().runs
    after = {"normal": [], "fast": []}
    whole = {"normal": [], "fast": []}
    with tempfile.TemporaryDirectory() as scratch:
        env = {**os.environ, "OIM_CACHE_DIR": str(Path(scratch) / "cache"), "PYTHONPATH": str(ROOT / "app")}
        out = str(Path(scratch) / "shot.png")
        subprocess.run([sys.executable, "-c", CHILD, "normal", out], env=env, capture_output=True, check=True)  # warm
        for _ in range(runs):
            for way in after:
                start = time.time()
                done = subprocess.run([sys.executable, "-c", CHILD, way, out], env=env, capture_output=True, text=True, check=True)
                end = time.time()
                returned = float(next(line for line in done.stderr.splitlines() if line.startswith("RETURNED")).split()[1])
                after[way].append((end - returned) * 1000)
                whole[way].append(end - start)
    for way in after:
        print(f"{way:>6} exit: {statistics.median(after[way]):5.1f} ms after main returned; whole run {statistics.median(whole[way]):.3f} s "
              f"(medians of {runs})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
