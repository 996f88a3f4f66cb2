"""The viewer in a real window under Xvfb, driven by synthetic input (tests/viewer_driver.py).

Skipped, with the reason, when Xvfb is not installed (.ci/run installs it). Each scenario runs in
its own process with a time limit, so a hung window cannot hang the test run.
"""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DRIVER = ROOT / "tests" / "viewer_driver.py"


@pytest.fixture(scope="module")
def display():
    if shutil.which("Xvfb") is None:
        pytest.skip("Xvfb is not installed (apt-get install xvfb): window tests need a display")
    read_end, write_end = os.pipe()
    server = subprocess.Popen(["Xvfb", "-displayfd", str(write_end), "-screen", "0", "1600x1000x24", "-nolisten", "tcp"],
                              pass_fds=[write_end], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(write_end)
    with os.fdopen(read_end) as stream:
        number = stream.readline().strip()
    if not number:
        server.kill()
        pytest.skip("Xvfb did not start")
    yield f":{number}"
    server.terminate()
    server.wait(timeout=10)


def drive(display, scenario, *args, timeout=180):
    env = {**os.environ, "DISPLAY": display, "PYTHONPATH": str(ROOT)}
    env.pop("WAYLAND_DISPLAY", None)
    run = subprocess.run([sys.executable, str(DRIVER), scenario, *map(str, args)], capture_output=True, text=True,
                         timeout=timeout, env=env)
    assert run.returncode == 0, run.stderr[-3000:]
    return json.loads(run.stdout.strip().splitlines()[-1])


def test_viewer_starts_with_the_model_in_every_pane(display, tmp_path):
    result = drive(display, "start", tmp_path / "x.png")
    assert result["pane_modes"] == ["vertex", "oim", "reference"]
    assert all(std > 20 for std in result["pane_std"])  # the model, not a blank pane
    assert result["vertex_vs_oim"] > 0.05  # different modes draw differently
    assert result["errors"]["vertex"][1] > 3 * result["errors"]["oim"][1]  # the live labels' figures


def test_a_light_drag_moves_the_lit_side_the_way_of_the_drag(display, tmp_path):
    result = drive(display, "light", tmp_path / "x.png")
    _, left_before, right_before = result["before"]
    _, left_after, right_after = result["after"]
    assert (right_after - left_after) > (right_before - left_before) + 10


def test_a_camera_drag_changes_the_view_in_every_pane(display, tmp_path):
    result = drive(display, "camera", tmp_path / "x.png")
    assert result["yaw_change"] < -10  # dragging right orbits the camera to the left, as F3D and MeshLab do
    assert all(change > 2 for change in result["changed"])


def test_the_pass_keys_change_the_oim_pane_only(display, tmp_path):
    result = drive(display, "passes", tmp_path / "x.png")
    assert result["passes_shown"] == 1
    assert result["oim_change"] > 5 and result["vertex_change"] == 0


def test_a_bad_file_shows_an_error_and_keeps_the_model(display, tmp_path):
    result = drive(display, "bad_file", tmp_path / "bad.png")
    assert "not a valid .ply" in result["error_message"]
    assert result["model_after"] == result["model_before"]
    assert all(std > 20 for std in result["pane_std_after"])
    assert result["red_error_pixels"] > 500  # the red error bar is on screen


def test_the_high_to_low_figures_are_those_oim_shot_measures(display, tmp_path):
    """Review: a 500-face bunny read RMSE 13.3 in the viewer and 9.8 in oim shot (another mask)."""
    result = drive(display, "simplified", tmp_path / "x.png")
    assert result["faces"] <= 520
    assert result["errors"]["oim"] == pytest.approx(result["shot_oim"], abs=1e-6)


def test_an_idle_viewer_draws_nothing_and_sleeps(display, tmp_path):
    result = drive(display, "idle", 3)
    assert result["frames_drawn"] <= 2 and result["cpu_fraction"] < 0.1


@pytest.mark.parametrize("command", [["view"], []], ids=["oim view", "plain oim"])
def test_without_a_display_the_viewer_says_so_in_one_line(command):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env["PYTHONPATH"] = str(ROOT)
    run = subprocess.run([sys.executable, "-m", "app", *command], capture_output=True, text=True, env=env, timeout=60)
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and "no display" in lines[0] and "oim shot" in lines[0] and "xvfb-run" in lines[0]


def test_view_prints_a_load_error_on_stderr_and_honours_the_model_options(display, tmp_path):
    """Review: `oim view missing.obj` printed nothing on stderr; --max-faces was accepted and ignored."""
    env = {**os.environ, "DISPLAY": display, "PYTHONPATH": str(ROOT)}
    missing = subprocess.run([sys.executable, "-m", "app", "view", tmp_path / "missing.obj", "--benchmark", "1"],
                             capture_output=True, text=True, env=env, timeout=120)
    assert missing.returncode == 2 and "oim: error:" in missing.stderr and "missing.obj" in missing.stderr, missing.stderr
    too_big = subprocess.run([sys.executable, "-m", "app", "view", "--max-faces", "100", "--benchmark", "1"],
                             capture_output=True, text=True, env=env, timeout=120)
    assert too_big.returncode == 2 and "100" in too_big.stderr and "Traceback" not in too_big.stderr, too_big.stderr


def test_view_passes_every_model_option_on(monkeypatch):
    import app.viewer.app as viewer_app
    from app.cli import main

    seen = {}
    monkeypatch.setattr(viewer_app, "check_display", lambda: None)
    monkeypatch.setattr(viewer_app, "run_viewer", lambda model, **options: seen.update(options))
    assert main(["view", "--supersample", "--max-faces", "7", "--unwrap-timeout", "3", "--simplify", "50"]) == 0
    assert seen["supersample"] is True and seen["max_faces"] == 7 and seen["unwrap_timeout_s"] == 3.0 and seen["simplify"] == 50
