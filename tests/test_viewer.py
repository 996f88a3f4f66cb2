"""The viewer in a real window under Xvfb, driven by synthetic input (tests/viewer_driver.py).

Skipped, with the reason, when Xvfb is not installed or does not start (a failure under
OIM_REQUIRE_ALL=1, which .ci/run sets; it installs Xvfb). Each scenario runs in
its own process with a time limit, so a hung window cannot hang the test run.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from oim.tour.steps import load_tour

ROOT = Path(__file__).resolve().parents[1]
DRIVER = ROOT / "tests" / "viewer_driver.py"


def drive(display, scenario, *args, timeout=180, driver=DRIVER):
    """Run a scenario of a window driver (tests/viewer_driver.py by default) on the display; its last line, as JSON."""
    env = {**os.environ, "DISPLAY": display, "PYTHONPATH": str(ROOT / "app")}
    env.pop("WAYLAND_DISPLAY", None)
    run = subprocess.run([sys.executable, str(driver), scenario, *map(str, args)], capture_output=True, text=True,
                         timeout=timeout, env=env)
    assert run.returncode == 0, run.stderr[-3000:]
    return json.loads(run.stdout.strip().splitlines()[-1])


def test_viewer_starts_with_the_model_in_every_pane(display, tmp_path):
    result = drive(display, "start", tmp_path / "x.png")
    assert result["pane_modes"] == ["vertex", "oim", "reference"]
    assert all(std > 20 for std in result["pane_std"])  # the model, not a blank pane
    assert result["vertex_vs_oim"] > 0.05  # different modes draw differently
    # The live labels' figures. The bunny's creases (30 degrees) are in the reference too, so
    # per-vertex is nearer it than with smooth normals (RMSE 1.7 against 3.7 LSB); OIM about 0.8.
    assert result["errors"]["vertex"][1] > 3 * result["errors"]["oim"][1]  # the live labels (the bunny ships smooth normals)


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


def test_the_strategy_drives_the_oim_pane_its_pass_strip_and_its_probe(display, tmp_path):
    result = drive(display, "strategy", tmp_path / "x.png")["strategies"]
    accum, shader = result["accum"], result["shader"]
    assert accum["frame_strategy"] == "accum" and shader["frame_strategy"] == "shader"
    assert [label.split()[0] for label, _ in accum["labels"]] == ["accum"] * 6 + ["return"]
    assert [sign for _, sign in accum["labels"]].count(-1) == 3 and len(shader["labels"]) == 1
    assert accum["pane_vs_headless"] == 0 and shader["pane_vs_headless"] == 0
    assert accum["probe_kinds"] == ["accumulate"] * 6 + ["return"] and shader["probe_kinds"] == ["shader"]
    assert 0 < accum["oim_error"][1] < 1.0 and 0 < shader["oim_error"][1] < 1.0  # RMSE, LSB: it lights the bunny


def test_a_bad_file_shows_an_error_and_keeps_the_model(display, tmp_path):
    result = drive(display, "bad_file", tmp_path / "bad.png")
    assert "not a valid .ply" in result["error_message"]
    assert result["model_after"] == result["model_before"]
    assert all(std > 20 for std in result["pane_std_after"])
    assert result["red_error_pixels"] > 500  # the red error bar is on screen


def test_without_a_dialog_tool_file_open_shows_the_in_app_browser(display, tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))  # recent files and the folder stay in tmp
    result = drive(display, "browser", tmp_path / "x.png")
    assert result["is_open"] and result["window_change"] > 0.5  # the browser's window is on screen
    assert result["listed"] == ["sub", "tetra.obj"]  # folders first, then models; notes.txt left out
    assert result["model_after"] == "tetra.obj" and result["recent"][0].endswith("tetra.obj")
    assert result["remembered"] == str((tmp_path / "models").resolve())


def test_a_dense_model_whose_unwrap_crashes_is_announced_and_still_right(display, tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))
    monkeypatch.setenv("OIM_CACHE_DIR", str(tmp_path / "cache"))  # the crash's grid atlas is cached: keep it here
    result = drive(display, "fallback", tmp_path / "dense.png")
    assert result["model_after"] == "dense.ply"
    assert "crashed (signal 11)" in result["notice_message"] and "map size 2048" in result["notice_message"]
    assert result["amber_notice_pixels"] > 500
    assert result["errors"]["oim"][1] <= 1.5  # RMSE in LSB: the grid at 2048 keeps its triangles apart


def test_the_viewer_shows_what_the_loader_repaired_and_the_facing_away_warning(display, tmp_path):
    """The notes `oim shot` prints, in the amber notice: the winding repair of an inward sphere; on an
    open sheet seen from its back, the facing-away warning, which B (two-sided) answers."""
    result = drive(display, "repairs", tmp_path / "repairs.png")
    assert "all 1,280 faces were wound inward: turned" in result["sphere_notice"] and result["sphere_amber_pixels"] > 500
    assert "faces away from both the light and the camera" in result["sheet_facing_note"]
    assert "try B (two-sided lighting)" in result["sheet_notice"] and result["sheet_amber_pixels"] > 500
    assert result["dismissed_notice_after_orbit"] == "" and "faces away" in result["facing_note_after_orbit"]
    assert result["two_sided"] and result["two_sided_facing_note"] == "" and "faces away" not in result["two_sided_notice"]
    assert result["two_sided_amber_pixels"] == 0  # the sheet has nothing else to say: the bar is gone
    assert result["lit_one_sided"] < 0.001 < 0.03 < result["lit_two_sided"]  # black, then lit (the sheet covers 6 % of its pane)


def test_panes_heatmap_and_live_errors_equal_the_cpu_computation(display, tmp_path):
    """The window shows each render unchanged, the GPU heatmap is error_heatmap's, and the figures
    reduced on the GPU are error_metrics' (app/oim/core/metrics.py), on the same frame."""
    result = drive(display, "pixels", tmp_path / "x.png")
    assert result["pane_differs"] == [0, 0, 0]
    # The pass strip is drawn again when the light moves, not when the layout or heatmap scale does.
    assert result["strip_renders_for_layout"] == 0 and result["strip_renders_for_light"] >= 1
    assert result["heatmap_pixels"] > 1000 and result["heatmap_worst_difference"] <= 1  # float32 ramp against float64
    for mode, (worst, rmse) in result["cpu_errors"].items():
        assert result["errors"][mode][0] == pytest.approx(worst, abs=1e-3)
        assert result["errors"][mode][1] == pytest.approx(rmse, rel=1e-4)


def test_the_high_to_low_figures_are_those_oim_shot_measures(display, tmp_path):
    """A 500-face bunny read RMSE 13.3 in the viewer and 9.8 in oim shot (another mask)."""
    result = drive(display, "simplified", tmp_path / "x.png")
    assert result["faces"] <= 520
    assert result["errors"]["oim"] == pytest.approx(result["shot_oim"], abs=1e-6)


def test_an_idle_viewer_draws_nothing_and_sleeps(display, tmp_path):
    result = drive(display, "idle", 3)
    assert result["frames_drawn"] <= 2 and result["cpu_fraction"] < 0.1


@pytest.mark.parametrize("command", [["view"], []], ids=["oim view", "plain oim"])
def test_without_a_display_the_viewer_says_so_in_one_line(command):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env["PYTHONPATH"] = str(ROOT / "app")
    run = subprocess.run([sys.executable, "-m", "oim", *command], capture_output=True, text=True, env=env, timeout=60)
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and "no display" in lines[0] and "oim shot" in lines[0] and "xvfb-run" in lines[0]


def test_the_tour_steps_forward_and_back_and_restores_the_state(display, tmp_path):
    result = drive(display, "tour", tmp_path / "tour.png")
    steps = len(load_tour().steps)
    assert result["counter"] == [f"step 1 of {steps}", f"step 4 of {steps}", f"step 5 of {steps}", f"step 1 of {steps}"]
    first, fifth, back = result["states"]
    assert fifth["order"] == "subtractive-first" and first["order"] == "additive-first"
    assert back == first and result["changed_back"] == 0  # Back restores the state and so the very image
    assert result["changed_forward"] > 2
    midway = result["midway"]["lights"][0]  # the light was turning, between the two steps' directions
    assert midway not in (first["lights"][0], fifth["lights"][0])
    assert result["panes_right"] <= result["panel_left"]  # the text panel never covers a pane
    assert result["tour_off"] and result["after_leaving"] == result["before_tour"] != first  # leaving gives the user's view back
    assert "bad-tour.toml: step 1" in result["bad_tour_message"] and "set.precision" in result["bad_tour_message"]
    assert result["counter_after_bad_tour"] == f"step 1 of {steps}"  # the viewer kept running, with the tour it had


def test_the_probe_follows_a_clicked_pixel_and_matches_the_gpu(display, tmp_path):
    result = drive(display, "probe", tmp_path / "x.png")
    assert result["probing"] and result["covered"] and result["passes"] == result["drawn"] == 6
    assert max(abs(a - b) for a, b in zip(result["oim"], result["gpu"])) <= 1.0
    assert max(abs(a - b) for a, b in zip(result["oim"], result["reference"])) <= 4.0
    assert result["camera_yaw_change"] == 0
    assert all(count >= 20 for count in result["marker_pixels_per_pane"])  # a marker in every pane
    assert result["oim_after_light"] != result["oim"]
    assert max(abs(a - b) for a, b in zip(result["oim_after_light"], result["gpu_after_light"])) <= 1.0


def test_text_size_for_a_projector_scales_the_whole_ui(display, tmp_path):
    result = drive(display, "text_scale", tmp_path / "x.png")
    assert result["scale"] == 1.5 and result["scale_reset"] == 1.0
    assert result["pane_width"][1] < result["pane_width"][0]  # the panel grew with the text, beside the panes
    assert result["font_size"] >= 19  # 13 px at 1, times 1.5
    assert result["yaw_after_reset"] == 30.0
    assert result["fullscreen_size"] == [1600, 1000]  # the whole Xvfb screen


def test_the_crease_slider_reloads_the_model_with_its_normals(display, tmp_path):
    result = drive(display, "crease", tmp_path / "x.png")
    # A coarse icosphere without normals in its file: at 30 degrees every vertex is split, at 180 none.
    assert result["vertices_after"] < result["vertices_before"]
    assert result["normals_after"] == "computed (angle-weighted)"


def test_view_prints_a_load_error_on_stderr_and_honours_the_model_options(display, tmp_path):
    """`oim view missing.obj` printed nothing on stderr; --max-faces was accepted and ignored."""
    env = {**os.environ, "DISPLAY": display, "PYTHONPATH": str(ROOT / "app")}
    missing = subprocess.run([sys.executable, "-m", "oim", "view", tmp_path / "missing.obj", "--benchmark", "1"],
                             capture_output=True, text=True, env=env, timeout=120)
    assert missing.returncode == 2 and "oim: error:" in missing.stderr and "missing.obj" in missing.stderr, missing.stderr
    too_big = subprocess.run([sys.executable, "-m", "oim", "view", "--max-faces", "100", "--benchmark", "1"],
                             capture_output=True, text=True, env=env, timeout=120)
    assert too_big.returncode == 2 and "100" in too_big.stderr and "Traceback" not in too_big.stderr, too_big.stderr


def test_view_passes_every_model_option_on(monkeypatch):
    import oim.viewer.app as viewer_app
    from oim.cli import main

    seen = {}
    monkeypatch.setattr(viewer_app, "check_display", lambda: None)
    monkeypatch.setattr(viewer_app, "run_viewer", lambda model, **options: seen.update(options))
    assert main(["view", "--supersample", "--max-faces", "7", "--unwrap-timeout", "3", "--simplify", "50"]) == 0
    assert seen["supersample"] is True and seen["max_faces"] == 7 and seen["unwrap_timeout_s"] == 3.0 and seen["simplify"] == 50
    assert seen["map_size"] is None  # none asked for: the viewer chooses it by texel need, as shot does
    assert main(["view", "--map-size", "512"]) == 0 and seen["map_size"] == 512


def test_every_key_of_the_key_map_does_what_its_row_says(display, tmp_path):
    """Each row's keys through the real key handler: the state its description names changes."""
    from PIL import Image

    result = drive(display, "keys", tmp_path / "keys.png")
    assert result["unchecked_actions"] == []  # a new row needs its check in tests/viewer_driver.py
    unchanged = [name for name, seen in result["pressed"].items() if not seen["changed"]]
    assert unchanged == [], unchanged
    assert result["title"] == "bunny.ply - OIM viewer"
    # F12: the panes with their captions under them, not the window (which is wider: the panel).
    width, height = result["screenshot_size"]
    shot = np.asarray(Image.open(next(tmp_path.glob("oim-screenshot-*.png"))).convert("RGB"))
    assert width < result["window_size"][0] and shot[-20:].std() > 0  # a caption band with text in it


def test_a_menu_item_closes_its_menu_and_is_drawn_on_the_click_that_chose_it(display):
    """No stale menu left open with the old check mark until the mouse moves: the loop stops drawing
    only once the frame on screen shows the state the click made and no menu."""
    result = drive(display, "menu_click")
    assert result["menu_open"]
    assert result["pane_count"] == 1 and not result["menu_open_after_click"]
    assert result["lists_on_screen"] == result["lists_drawn_now"]


def test_every_label_value_and_column_fits_at_each_text_size(display, tmp_path):
    """At 1280x720 and each text size the viewer offers (1 to 2, by Ctrl + =): no glyph of the frame is cut
    by the rectangle it is drawn in (tables, captions, the menu bar, the panel; a window's own scrolling
    aside) and no slider's number is under its handle; the screenshots are in tmp_path."""
    result = drive(display, "fit", tmp_path / "fit", timeout=400)
    assert result["scales"] == [1.0, 1.25, 1.5, 1.75, 2.0] and result["after_one_more_step"] == 2.0
    assert {view: misfits for view, misfits in result["misfits"].items() if misfits} == {}
    assert len(list((tmp_path / "fit").glob("fit-*.png"))) == 2 * len(result["scales"])


def test_esc_closes_the_open_menu_or_dialog_and_never_quits(display, tmp_path):
    result = drive(display, "escape", tmp_path / "menu.png")
    assert result["menu_open"] and not result["menu_open_after_esc"]
    assert result["browser_open"] and not result["browser_open_after_esc"]
    assert not result["closing_after_menu_esc"] and not result["closing_after_idle_esc"]
    assert result["closing_after_ctrl_q"]


def test_view_takes_shots_light_camera_and_rendering_options_with_the_same_checks(monkeypatch, capsys):
    import oim.viewer.app as viewer_app
    from oim.cli import main

    seen = {}
    monkeypatch.setattr(viewer_app, "check_display", lambda: None)
    monkeypatch.setattr(viewer_app, "run_viewer", lambda model, **options: seen.update(options))
    assert main(["view", "--light=0,0,2@1,0.5,0", "--light=-1,0,0", "--intensity", "2", "--ambient", "0.1,0.1,0.1", "--yaw", "10",
                 "--pitch", "-20", "--precision", "16f", "--filtering", "nearest", "--wireframe", "--two-sided"]) == 0
    look = seen["look"]
    assert look["lights"] == [((0.0, 0.0, 1.0), (1.0, 0.5, 0.0)), ((-1.0, 0.0, 0.0), (1.0, 1.0, 1.0))]  # normalised; the state scales
    assert look["intensity"] == 2.0 and look["ambient"] == (0.1, 0.1, 0.1) and (look["yaw_deg"], look["pitch_deg"]) == (10.0, -20.0)
    assert (look["precision"], look["filtering"], look["wireframe"], look["two_sided"]) == ("16f", "nearest", True, True)
    from oim.session import ViewerState

    state = ViewerState()
    state.start_as(**look)
    assert state.lighting().lights[0][1] == (2.0, 1.0, 0.0) and state.camera.yaw_deg == 10.0 and state.wireframe
    assert state.lighting().two_sided  # what the panes draw with
    capsys.readouterr()
    for bad in (["--intensity", "99"], ["--pitch", "95"], ["--light", "0,0"], ["--precision", "12bit"]):
        with pytest.raises(SystemExit) as shot_exit:
            main(["shot", *bad])
        shot_error = next(line for line in capsys.readouterr().err.splitlines() if ": error: " in line)
        with pytest.raises(SystemExit) as view_exit:
            main(["view", *bad])
        view_error = next(line for line in capsys.readouterr().err.splitlines() if ": error: " in line)
        assert shot_exit.value.code == view_exit.value.code == 2
        assert view_error.split(": error: ")[-1] == shot_error.split(": error: ")[-1], (shot_error, view_error)
