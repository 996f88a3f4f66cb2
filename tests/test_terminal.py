"""Terminal hygiene: results on stdout, the rest on stderr, no bar when piped, help with defaults, Ctrl+C."""

import argparse
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from oim.cli import build_parser

ROOT = Path(__file__).resolve().parents[1]
BAR_CHARACTERS = re.compile("[━─█▏▕⠋⠙⠹⠸⠼⠴⠦⠧⠇⠏\x1b]")


def _subcommands() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


def _options(parser: argparse.ArgumentParser):
    return [a for a in parser._actions if a.option_strings and not isinstance(a, argparse._HelpAction) and a.help != argparse.SUPPRESS]


@pytest.mark.parametrize("command", sorted(_subcommands()))
def test_every_option_has_a_help_line_with_its_default(command):
    for action in _options(_subcommands()[command]):
        flag = isinstance(action, argparse._StoreTrueAction)  # off unless given
        assert action.help, f"oim {command} {action.option_strings[0]} has no help line"
        assert flag or "default" in action.help or "(required)" in action.help, \
            f"oim {command} {action.option_strings[0]}: the help line does not say its default: {action.help!r}"


def _format_default(value) -> str:
    if isinstance(value, tuple):
        return ",".join(f"{v:g}" for v in value)
    return f"{value:g}" if isinstance(value, float) else str(value)


def test_the_readme_shot_table_matches_the_help():
    readme = (ROOT / "README.md").read_text()
    table = readme.split("Main `oim shot` options:")[1].split("\n\n")[1]
    rows = [[cell.strip() for cell in re.split(r"(?<!\\)\|", line.strip().strip("|"))] for line in table.splitlines()[2:]]
    documented = {}
    for option_cell, default_cell, _ in rows:
        names = re.findall(r"`(--[a-z-]+)", option_cell)
        defaults = re.findall(r"`([^`]*)`", default_cell)
        for index, name in enumerate(names):
            documented[name] = defaults[index] if len(defaults) == len(names) else None
    parser = _subcommands()["shot"]
    actual = {name: a for a in _options(parser) for name in a.option_strings if name.startswith("--")}  # --x and --no-x both
    assert set(actual) | {"--debug"} == set(documented), "README table and `oim shot --help` list different options"
    for name, action in actual.items():
        if documented[name] is not None and action.default is not None and not isinstance(action.default, bool) \
                and not isinstance(action.default, list) and name != "--size":
            assert documented[name] == _format_default(action.default), f"{name}: README says {documented[name]}"


def oim(*args, env=None, **options):
    environment = {**os.environ, "PYTHONPATH": str(ROOT / "app"), **(env or {})}
    return subprocess.run([sys.executable, "-m", "oim", *map(str, args)], capture_output=True, text=True, env=environment,
                          timeout=300, **options)


def test_piped_bake_and_shot_print_results_on_stdout_and_no_bar(gl_ctx, tmp_path):
    bake = oim("bake", "--out-dir", tmp_path / "maps", "--map-size", "64", "--precision", "8")  # "8" is still understood
    assert bake.returncode == 0, bake.stderr
    assert bake.stderr == "" and bake.stdout.startswith("wrote ") and len(bake.stdout.splitlines()) == 1
    shot = oim("shot", "--out", tmp_path / "a.png", "--size", "64x64", "--map-size", "64")
    assert shot.returncode == 0 and shot.stderr == ""
    assert [line.split(":")[0].strip() for line in shot.stdout.splitlines()[:3]] == ["vertex", "oim", "reference"]
    for output in (bake.stdout, shot.stdout):
        assert not BAR_CHARACTERS.search(output), output


@pytest.mark.slow
@pytest.mark.parametrize("command, wait_for", [
    (["bake", "--map-size", "4096", "--supersample"], "baking"),
    (["shot", "--size", "4096x4096", "--map-size", "2048", "--passes"], "rendering"),  # 2048 x 2048 now ends within 4 s
    (["shot", *[ROOT / "assets" / "bunny.ply"] * 40, "--size", "1024x1024"], "batch"),  # its measuring thread too
    (["bench"], "bench"),  # the whole bench: --quick now ends within the 4 s before the interrupt
    (["stress"], "stress"),
], ids=["bake", "shot", "batch", "bench", "stress"])
def test_ctrl_c_exits_130_with_one_line_and_leaves_no_temporary_file(gl_ctx, tmp_path, command, wait_for):
    cache = tmp_path / "cache"
    out = tmp_path / "out"
    out_option = ["--out-dir", out] if command[0] == "shot" else (["--out-dir", out] if command[0] in ("bake", "bench") else [])
    env = {**os.environ, "PYTHONPATH": str(ROOT / "app"), "OIM_CACHE_DIR": str(cache)}
    # SIGINT as a terminal leaves it: a test run started in the background (`&`) has it ignored, and
    # Python installs no KeyboardInterrupt handler for a signal ignored at its start.
    run = subprocess.Popen([sys.executable, "-m", "oim", *command, *map(str, out_option)], env=env, stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True, start_new_session=True, cwd=tmp_path,
                           preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    time.sleep(4.0)  # past the imports, into the work (xatlas, the bake, the sweep)
    os.killpg(run.pid, signal.SIGINT)  # as the terminal does: the whole process group
    stdout, stderr = run.communicate(timeout=120)
    if run.returncode == 0:
        pytest.skip(f"oim {command[0]} finished within 4 s: nothing to interrupt")
    assert run.returncode == 130, stderr
    assert stderr.strip().splitlines() == ["oim: interrupted"], stderr
    leftovers = [p for p in tmp_path.rglob("*") if p.suffix in (".tmp", ".partial") or p.name.startswith("oim-unwrap-")]
    assert leftovers == []


def _shot_options(size, **fields):
    from oim import defaults
    from oim.commands.shot import ShotOptions
    from oim.core.lighting.light import Lighting

    return ShotOptions(None, Lighting(defaults.LIGHT_WORLD, defaults.LIGHT_COLOUR, defaults.MATERIAL_COLOUR), size=size, **fields)


def test_a_shot_the_machine_cannot_hold_is_refused_before_any_work(monkeypatch):
    import oim.commands.shot as shot
    from oim.errors import OimError

    monkeypatch.setattr(shot, "available_memory_bytes", lambda: 3 * 2**30)
    monkeypatch.setattr(shot, "prepare_model", lambda *a, **k: pytest.fail("the model was loaded before the refusal"))
    with pytest.raises(OimError) as caught:
        shot.run_shot(_shot_options((8192, 8192)))
    message = str(caught.value)
    assert "8192x8192" in message and "GB is available" in message and "--size" in message and "--mode oim --out" in message
    assert shot.shot_memory_bytes(_shot_options((8192, 8192), mode="oim", out=Path("x.png"))) < 3 * 2**30  # that one fits


def test_the_shot_memory_estimate_covers_the_measured_peak(gl_ctx, tmp_path):
    from oim.commands.shot import shot_memory_bytes

    # VmHWM, not ru_maxrss: Linux carries the forking parent's (pytest's) high-water mark into ru_maxrss.
    measure = ("import sys; from oim.cli import main; main(sys.argv[1:])\n"  # main, not `oim`: that leaves at once
               "print(next(int(l.split()[1]) * 1024 for l in open('/proc/self/status') if l.startswith('VmHWM')), file=sys.stderr)")
    run = subprocess.run([sys.executable, "-c", measure, "shot", "--size", "1024x1024", "--map-size", "256", "--out", tmp_path / "a.png"],
                         capture_output=True, text=True, env={**os.environ, "PYTHONPATH": str(ROOT / "app")}, timeout=300)
    peak = int(run.stderr.strip().splitlines()[-1])
    estimate = shot_memory_bytes(_shot_options((1024, 1024), out=tmp_path / "a.png"))
    assert peak <= estimate <= 2 * peak, (peak, estimate)
