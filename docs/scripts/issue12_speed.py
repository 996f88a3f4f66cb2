#!/usr/bin/env python3
"""Every figure of issue 12's table, side by side in one call: this tree against an older one (--base).

    python docs/scripts/issue12_speed.py --base /path/to/old/checkout [--runs 7] [--only startup,cold,outdir,batch,viewer]

Runs alternate (new, base, new, base, ...; with F3D in between for the start-up race), each side
with its own cache folder, so load on a shared machine hits both alike; medians, minima, maxima
and ratios are printed. Both trees run on this Python (the one of the venv, with the packages
installed), as `python -m app` from the tree's own folder. Both are byte-compiled first and run
without PYTHONDONTWRITEBYTECODE, as an installed package is: a tree that compiles its modules
on every start pays 60 ms for it.

  startup  `oim shot --mode oim --size 1024x1024 --out F`, warm cache, against
           `f3d MODEL --output F --resolution 1024,1024` (F3D under an Xvfb started once, not counted)
  cold     the same shot with an empty cache (load, unwrap, bake)
  outdir   `oim shot --out-dir DIR` (all modes, metrics, heatmaps), warm
  batch    10 model files: 10 separate warm `oim shot M --out-dir D` against one `oim shot M1 ... M10 --out-dir D`
  viewer   `oim view --benchmark 100` in a 1280x720 window on the Xvfb (3 panes)
Needs f3d and Xvfb (apt-get install f3d xvfb) for startup and viewer.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
MODELS = ["bunny.ply", "noisy_sphere.ply", "ridged_torus.obj"]


class Tree:
    def __init__(self, name: str, folder: Path, scratch: Path, display: str | None):
        self.name, self.folder = name, folder
        self.cache = scratch / f"cache-{name}"
        self.out = scratch / f"out-{name}"
        self.out.mkdir(parents=True, exist_ok=True)  # `--out` makes no folder for its file
        self.env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
        self.env.update(PYTHONPATH=str(folder / "app"), OIM_CACHE_DIR=str(self.cache))
        if display:
            self.env["DISPLAY"] = display
        subprocess.run([sys.executable, "-m", "compileall", "-q", str(folder / "app" / "oim")], check=True, stdout=subprocess.DEVNULL)

    def run(self, *args: str) -> tuple[float, str]:
        """Wall seconds and stdout; the CPU seconds of the process and its children go to `cpu`."""
        seconds, done = timed([sys.executable, "-m", "oim", *args], cwd=self.folder, env=self.env)
        if done.returncode != 0:
            raise SystemExit(f"{self.name}: oim {' '.join(args)} failed: {done.stderr.strip()[-400:]}")
        return seconds, done.stdout

    def empty_cache(self) -> None:
        shutil.rmtree(self.cache, ignore_errors=True)




def timed(command: list[str], name: str | None = None, **kwargs) -> tuple[float, subprocess.CompletedProcess]:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, **kwargs)
    seconds = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    timed.last_cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return seconds, done


def describe(name: str, values: list[float], unit: str = "s") -> str:
    return f"{name}: median {statistics.median(values):.3f} {unit} (min {min(values):.3f}, max {max(values):.3f}, {len(values)} runs)"


def ratio(a: list[float], b: list[float]) -> float:
    return statistics.median(a) / statistics.median(b)


def startup(trees, runs, scratch, display):
    model = str(ROOT / "assets" / "bunny.ply")
    shot = ["shot", "--mode", "oim", "--size", "1024x1024", "--out"]
    f3d = ["f3d", model, "--output", str(scratch / "f3d.png"), "--resolution", "1024,1024"]
    f3d_env = {**os.environ, "DISPLAY": display}
    for tree in trees:
        tree.run(*shot, str(tree.out / "warm.png"))
    subprocess.run(f3d, env=f3d_env, capture_output=True)
    times = {tree.name: [] for tree in trees} | {"f3d": []}
    cpu = {name: [] for name in times}
    for _ in range(runs):
        for tree in trees:
            times[tree.name].append(tree.run(*shot, str(tree.out / "shot.png"))[0])
            cpu[tree.name].append(timed.last_cpu)
            seconds, _ = timed(f3d, env=f3d_env)
            times["f3d"].append(seconds)
            cpu["f3d"].append(timed.last_cpu)
    print("\n## startup, warm: oim shot --mode oim --size 1024x1024 against f3d, alternating")
    for name, values in times.items():
        print(describe(name, values) + f"; CPU {statistics.median(cpu[name]):.3f} s")
    for tree in trees:
        print(f"ratio {tree.name} / f3d: {ratio(times[tree.name], times['f3d']):.2f}")


def cold(trees, runs, scratch, display):
    _alternate(trees, runs, "cold: the same shot with an empty cache, alternating",
               lambda tree: ("shot", "--mode", "oim", "--size", "1024x1024", "--out", str(tree.out / "cold.png")),
               before_each=lambda tree: tree.empty_cache())


def outdir(trees, runs, scratch, display):
    shot = lambda tree: ("shot", "--out-dir", str(tree.out / "dir"))  # noqa: E731
    for tree in trees:
        tree.run(*shot(tree))  # warm
    _alternate(trees, runs, "outdir: oim shot --out-dir DIR (all modes, metrics, heatmaps), warm, alternating", shot)


def _alternate(trees, runs, title, arguments, before_each=lambda tree: None):
    """`runs` rounds of `oim ARGUMENTS(tree)` in each tree in turn; wall and CPU medians, ratios."""
    times = {tree.name: [] for tree in trees}
    cpu = {tree.name: [] for tree in trees}
    for _ in range(runs):
        for tree in trees:
            before_each(tree)
            times[tree.name].append(tree.run(*arguments(tree))[0])
            cpu[tree.name].append(timed.last_cpu)
    print(f"\n## {title}")
    for name, values in times.items():
        print(describe(name, values) + f"; CPU {statistics.median(cpu[name]):.3f} s")
    _ratios(trees, times)


def batch(trees, runs, scratch, display):
    files = []
    for index in range(10):  # ten files, each its own cache entry
        source = ROOT / "assets" / MODELS[index % len(MODELS)]
        target = scratch / "models" / f"m{index:02d}{source.suffix}"
        target.parent.mkdir(exist_ok=True)
        shutil.copy(source, target)
        files.append(str(target))
    new = trees[0]
    for tree in trees:
        for file in files:  # warm every cache entry
            tree.run("shot", file, "--out-dir", str(tree.out / "warm" / Path(file).stem))
    separate = {tree.name: [] for tree in trees}
    together = []
    for _ in range(runs):
        for tree in trees:
            separate[tree.name].append(sum(tree.run("shot", file, "--out-dir", str(tree.out / "one" / Path(file).stem))[0] for file in files))
            if tree is new:
                together.append(new.run("shot", *files, "--out-dir", str(new.out / "batch"))[0])
    print("\n## batch: 10 models, warm: 10 processes against one `oim shot M1 ... M10 --out-dir D`, alternating")
    for name, values in separate.items():
        print(describe(f"{name}, 10 separate runs", values))
    print(describe(f"{new.name}, one batch", together))
    print(f"ratio batch / separate ({new.name}): {ratio(together, separate[new.name]):.2f}")
    if len(trees) > 1:
        print(f"ratio batch ({new.name}) / separate ({trees[1].name}): {ratio(together, separate[trees[1].name]):.2f}")


def viewer(trees, runs, scratch, display):
    results = {tree.name: [] for tree in trees}
    for _ in range(runs):
        for tree in trees:
            _, stdout = tree.run("view", "--benchmark", "100")
            results[tree.name].append(json.loads(stdout.strip().splitlines()[-1]))
    print("\n## viewer: oim view --benchmark 100, 1280x720, 3 panes, alternating (ms)")
    for name, rows in results.items():
        print(describe(f"{name} frame", [r["median_ms"] for r in rows], "ms"))
        for mode in rows[0]["pane_ms"]:
            print("  " + describe(f"{mode} pane alone", [r["pane_ms"][mode] for r in rows], "ms"))
        if "cpu_ms" in rows[0]:
            print("  " + describe("CPU time a frame, all threads", [r["cpu_ms"] for r in rows], "ms"))
        if "parts_ms" in rows[0]:
            print("  " + describe("pass strip alone", [r["pass_strip_ms"] for r in rows], "ms"))
            print("  " + describe("frame / (panes + strip alone)", [r["overhead_ratio"] for r in rows], "x"))
            panes = [r["median_ms"] / sum(r["pane_ms"].values()) for r in rows]
            print("  " + describe("frame / panes alone", panes, "x"))
            for part in rows[0]["parts_ms"]:
                print("    " + describe(f"part: {part}", [r["parts_ms"][part] for r in rows], "ms"))
        else:
            panes = [r["median_ms"] / sum(r["pane_ms"].values()) for r in rows]
            print("  " + describe("frame / panes alone", panes, "x"))
    if len(trees) > 1:
        a, b = ([r["median_ms"] for r in results[tree.name]] for tree in trees[:2])
        print(f"ratio frame {trees[0].name} / {trees[1].name}: {ratio(a, b):.2f}")


def _ratios(trees, times):
    if len(trees) > 1:
        print(f"ratio {trees[0].name} / {trees[1].name}: {ratio(times[trees[0].name], times[trees[1].name]):.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--base", type=Path, help="an older checkout to run beside this one")
    parser.add_argument("--runs", type=int, default=7)
    parser.add_argument("--batch-runs", type=int, default=3, help="runs of the batch comparison (each is 21 processes)")
    parser.add_argument("--only", default="startup,cold,outdir,batch,viewer")
    args = parser.parse_args()
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(1))  # so the Xvfb and the scratch folder go too
    scratch = Path(tempfile.mkdtemp(prefix="oim-speed-"))
    xvfb = subprocess.Popen(["Xvfb", ":93", "-screen", "0", "1600x1000x24", "-nolisten", "tcp"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(1)
    try:
        trees = [Tree("new", ROOT, scratch, ":93")] + ([Tree("base", args.base.resolve(), scratch, ":93")] if args.base else [])
        print(f"load average before: {os.getloadavg()}; {os.cpu_count()} cores; {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")
        for name in args.only.split(","):
            globals()[name](trees, args.batch_runs if name == "batch" else args.runs, scratch, ":93")
        print(f"\nload average after: {os.getloadavg()}")
    finally:
        xvfb.terminate()
        xvfb.wait()
        shutil.rmtree(scratch, ignore_errors=True)


if __name__ == "__main__":
    main()
