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


@pytest.mark.skipif(os.environ.get("OIM_SKIP_WHEEL") == "1", reason="OIM_SKIP_WHEEL=1")
def test_wheel_carries_shaders_and_assets_and_finds_them_installed(tmp_path):
    built = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", tmp_path, ROOT],
                           capture_output=True, text=True, timeout=600)
    if built.returncode != 0 and "No matching distribution" in built.stderr:
        pytest.skip("no package index to fetch the build backend from")
    assert built.returncode == 0, built.stderr
    (wheel,) = tmp_path.glob("oim_viewer-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    assert {"app/shaders/lighting.glsl", "app/shaders/oim_pass.glsl", "app/assets/bunny.ply"} <= names
    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", target, wheel], check=True, timeout=300)
    probe = "from app.resources import resource_dir, bundled_model; print(resource_dir('shaders')); print(bundled_model())"
    found = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, cwd=tmp_path,
                           env={**os.environ, "PYTHONPATH": str(target)}, check=True).stdout.split()
    assert all(Path(p).resolve().is_relative_to(target.resolve()) and Path(p).exists() for p in found), found


def test_readme_documents_every_key_and_mouse_binding():
    from app.viewer.bindings import KEY_BINDINGS

    text = (ROOT / "README.md").read_text()
    for binding, action in KEY_BINDINGS:
        assert f"| {binding} | {action} |" in text, binding


def test_the_tour_format_is_documented_setting_by_setting():
    from app.core.tour import EQUATION_VALUES, SETTINGS

    text = (ROOT / "docs" / "tour.md").read_text()
    for name in SETTINGS:
        assert f"| `{name}` |" in text, name
    for name, meaning in EQUATION_VALUES.items():
        assert f"| `{{{name}}}` | {meaning} |" in text, name
