"""The project's promises about itself: the README's commands, and a wheel that carries its files."""

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def quick_start_commands() -> list[str]:
    text = (ROOT / "README.md").read_text()
    block = text.split("## Quick start", 1)[1].split("```", 2)[1]
    return [line for line in block.splitlines()[1:] if line.strip() and not line.startswith("#")]


def test_readme_has_exactly_two_quick_start_commands_and_ci_runs_the_second_verbatim():
    commands = quick_start_commands()
    assert len(commands) == 2
    assert "oim" in commands[0] and "pytest" in commands[1]
    ci_lines = (ROOT / ".ci" / "run").read_text().splitlines()
    assert commands[1] in ci_lines
    # ... with every test required to run: set before that line, none is skipped for want of a context.
    assert "export OIM_REQUIRE_ALL=1" in ci_lines[:ci_lines.index(commands[1])]


def test_under_oim_require_all_a_missing_context_fails_the_test_instead_of_skipping_it(tmp_path):
    (tmp_path / "test_context.py").write_text(
        "from required import program, unavailable\n"
        "def test_no_context():\n    unavailable('no OpenGL context: none here')\n"
        "def test_no_program():\n    program('oim-no-such-program', why='a test needs it')\n")
    env = {**os.environ, "PYTHONPATH": str(ROOT / "tests")}
    outcomes = {}
    for require in ("0", "1"):
        ran = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-rsf", str(tmp_path)], cwd=tmp_path,
                             capture_output=True, text=True, timeout=120, env={**env, "OIM_REQUIRE_ALL": require})
        outcomes[require] = (ran.returncode, ran.stdout.splitlines()[-1])
    assert outcomes["0"][0] == 0 and "2 skipped" in outcomes["0"][1], outcomes
    assert outcomes["1"][0] == 1 and "2 failed" in outcomes["1"][1] and "skipped" not in outcomes["1"][1], outcomes


@pytest.mark.slow
@pytest.mark.skipif(os.environ.get("OIM_SKIP_WHEEL") == "1", reason="OIM_SKIP_WHEEL=1")
def test_the_wheel_is_the_package_oim_with_its_files_and_runs_outside_the_checkout(tmp_path):
    built = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", tmp_path, ROOT],
                           capture_output=True, text=True, timeout=600)
    if built.returncode != 0 and "No matching distribution" in built.stderr:
        pytest.skip("no package index to fetch the build backend from")
    assert built.returncode == 0, built.stderr
    (wheel,) = tmp_path.glob("oim_viewer-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    assert {"oim/shaders/lighting.glsl", "oim/shaders/oim_pass.glsl", "oim/assets/bunny.ply", "oim/assets/tour.toml"} <= names
    assert not any(name.startswith("app/") for name in names)
    # Every package of the source is in the wheel (found by ordinary discovery under app/).
    folders = {str(init.parent.relative_to(ROOT / "app")) for init in (ROOT / "app" / "oim").rglob("__init__.py")}
    assert folders <= {str(Path(name).parent) for name in names}
    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", target, wheel], check=True, timeout=300)
    outside = tmp_path / "elsewhere"
    outside.mkdir()
    env = {**os.environ, "PYTHONPATH": str(target)}
    probe = "from oim.resources import resource_dir, bundled_model; print(resource_dir('shaders')); print(bundled_model())"
    found = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, cwd=outside, env=env, check=True).stdout.split()
    assert all(Path(p).resolve().is_relative_to(target.resolve()) and Path(p).exists() for p in found), found
    for command in ([sys.executable, "-m", "oim", "--help"], [str(target / "bin" / "oim"), "--help"]):
        ran = subprocess.run(command, capture_output=True, text=True, cwd=outside, env=env, timeout=120)
        assert ran.returncode == 0 and "usage: oim" in ran.stdout, (command, ran.stderr)
    # The import name is oim only: a top-level `app` would collide with any other project's.
    imported = subprocess.run([sys.executable, "-c", "import app"], capture_output=True, text=True, cwd=outside, env=env)
    assert imported.returncode != 0 and "No module named 'app'" in imported.stderr


def test_the_readme_key_table_is_the_key_map():
    """The README's table, row for row, is what the viewer dispatches (keymap.KEY_MAP) plus the mouse."""
    from oim.viewer.keymap import documented_rows

    text = (ROOT / "README.md").read_text()
    start = text.index("| keys and mouse | action |")
    rows = text[start:text.index("\n\n", start)].splitlines()[2:]
    table = [tuple(cell.strip().replace("\\|", "|") for cell in row.strip("|").split(" | ")) for row in rows]
    assert table == documented_rows()


def test_the_help_names_each_key_in_one_row():
    """A key in two rows of the help reads as two meanings (the probe's P was once a key row and a mouse row)."""
    import re

    from oim.viewer.keymap import documented_rows

    rows_of: dict[str, list[str]] = {}
    for binding, action in documented_rows():
        for word in set(re.findall(r"\b(?:[A-Z]|F\d+)\b", binding)):  # single-letter keys and function keys
            rows_of.setdefault(word, []).append(f"{binding}: {action}")
    assert {key: rows for key, rows in rows_of.items() if len(rows) > 1} == {}


def test_every_key_of_the_map_is_bound_once():
    from oim.viewer.keymap import KEY_MAP

    seen = [(key, "ctrl" in row.modifiers) for row in KEY_MAP for key in row.keys]
    assert len(seen) == len(set(seen))
    assert len({row.action for row in KEY_MAP}) == len(KEY_MAP)


def test_the_tour_format_is_documented_setting_by_setting():
    from oim.tour.steps import EQUATION_VALUES, SETTINGS

    text = (ROOT / "docs" / "tour.md").read_text()
    for name in SETTINGS:
        assert f"| `{name}` |" in text, name
    for name, meaning in EQUATION_VALUES.items():
        assert f"| `{{{name}}}` | {meaning} |" in text, name
