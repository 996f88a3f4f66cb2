"""The tour in the viewer as on the exported page: every figure the live frame can give is filled,
the page's own are marked, a loading model's panel says it is measuring, a given pitch is kept.

The window tests run tests/tour_driver.py under Xvfb (the `display` fixture of test_viewer.py);
the panel's wording is tested GL-free on a stand-in viewer.
"""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import pytest
from test_viewer import drive as drive_window

from oim import defaults
from oim.core.lighting.passes import plan_passes
from oim.tour.steps import EQUATION_VALUES, PAGE_VALUES, TourStep, equation_fields, equation_values, fill_equation, load_tour
from oim.viewer.tour_panel import measuring, panel_equation
from oim.viewer.tour_values import FRAME_VALUES, PAGE_MARK, STATE_VALUES, needed_values

ROOT = Path(__file__).resolve().parents[1]
DRIVER = ROOT / "tests" / "tour_driver.py"


def drive(display, scenario, *args, timeout=300):  # noqa: F811
    return drive_window(display, scenario, *args, timeout=timeout, driver=DRIVER)


# --- GL-free: what the panel says ------------------------------------------------------------

def test_the_state_values_are_what_equation_values_gives_and_the_rest_is_measured_or_the_pages():
    from oim.core.lighting.passes import plan_lights
    from oim.core.lighting.specular import Specular

    # with a highlight, so its values (half, squarings, ...) come from the plan too
    plan = plan_lights([((0.3, 0.5, 0.8), (1.0, 1.0, 1.0))], specular=Specular((0.5,) * 3, 8), half_vectors=[(0.0, 0.6, 0.8)])
    given = equation_values(light_world=(0.3, 0.5, 0.8), light_object=(0.3, 0.5, 0.8), plan=plan,
                            errors={"vertex": (5.0, 1.0), "oim": (2.0, 0.5)}, precision="8bit", map_size=1024, faces=10,
                            intensity=1.0, ambient=(0, 0, 0), lights=1)
    assert set(given) == set(STATE_VALUES)
    assert set(STATE_VALUES) | FRAME_VALUES | set(PAGE_VALUES) == set(EQUATION_VALUES)
    assert not FRAME_VALUES & set(PAGE_VALUES) and not FRAME_VALUES & set(STATE_VALUES)


def stand_in(step, **fields):
    """A viewer as the panel reads it: a measured bunny, its tour on `step`."""
    maps, model = object(), SimpleNamespace(name="bunny.ply", faces=[0] * 3674)
    jobs = SimpleNamespace(loading=None, baking=None, loading_path="the bundled bunny", baking_model=None)
    panes = SimpleNamespace(maps=maps, errors_of=maps, prepared=SimpleNamespace(model=model, source=None),
                            pane_errors={"vertex": (55.0, 3.72), "oim": (2.72, 0.68)}, probe=SimpleNamespace(covered=True))
    viewer = SimpleNamespace(jobs=jobs, panes=panes, messages=SimpleNamespace(status=""),
                             state=SimpleNamespace(lights=[[(0.3, 0.5, 0.8), (1, 1, 1)]], precision="8bit", map_size=1024,
                                                   intensity=1.0, ambient=(0, 0, 0), probe=(0.5, 0.5), strategy="blend"),
                             tour=SimpleNamespace(player=SimpleNamespace(step=step), measured={"heat_scale": "8"}, measured_for=(maps, 1)))
    for name, value in fields.items():
        setattr(jobs if hasattr(jobs, name) else panes, name, value)
    return viewer


FRAME = SimpleNamespace(light_object=(0.3, 0.5, 0.8), plan=tuple(plan_passes((0.3, 0.5, 0.8))))
STEP = TourStep("numbers", "text", "max {oim_max}, RMSE {oim_rmse};  white at {heat_scale};  axis {axis_rmse}")


def test_measured_figures_fill_the_equation_and_the_pages_are_marked_and_named():
    text, notes = panel_equation(stand_in(STEP), FRAME)
    assert text == f"max 2.72, RMSE 0.68;  white at 8;  axis {PAGE_MARK}"
    assert len(notes) == 1 and notes[0].startswith(PAGE_MARK) and "under other lights" in notes[0] and "filterings" not in notes[0]
    assert panel_equation(stand_in(TourStep("n", "t", "max {oim_max}")), FRAME) == ("max 2.72", [])


@pytest.mark.parametrize("fields, said", [
    ({"loading": object(), "loading_path": "the terrain scene"}, "once the terrain scene is loaded"),
    ({"baking": object(), "baking_model": SimpleNamespace(model=SimpleNamespace(name="terrain"))}, "maps of terrain are baked"),
    ({"errors_of": object()}, "bunny.ply's first frame"),  # the new model's maps are on, not measured yet
])
def test_while_a_model_loads_the_panel_says_measuring_and_shows_no_previous_figure(fields, said):
    viewer = stand_in(STEP, **fields)
    assert said in measuring(viewer)
    text, notes = panel_equation(viewer, FRAME)
    assert text == fill_equation(STEP.equation, {}) and "2.72" not in text and "8" not in text  # not the bunny's numbers
    assert notes == [measuring(viewer)]


def test_the_worked_pixel_off_the_model_says_to_probe_the_model():
    step = TourStep("worked", "text", "additive first {worked_result}, naive {naive_result}")
    assert panel_equation(stand_in(step), FRAME) == ("additive first ..., naive ...", [])  # measured a moment later
    for probe, live in (((0.5, 0.5), SimpleNamespace(covered=False)), (None, None)):
        viewer = stand_in(step, probe=live)
        viewer.state.probe = probe
        text, notes = panel_equation(viewer, FRAME)
        assert text == "additive first ..., naive ..." and len(notes) == 1 and "press P and click" in notes[0]


def test_figures_measured_for_other_maps_are_not_shown():
    viewer = stand_in(TourStep("n", "t", "white at {heat_scale}"))
    viewer.tour.measured_for = (object(), 1)  # measured on the model shown before
    assert "first frame" in measuring(viewer)
    assert needed_values(viewer.tour.player.step) == {"heat_scale"}


# --- in the window -----------------------------------------------------------------------------

def test_every_steps_equation_in_the_viewer_has_every_figure_the_viewer_can_measure(display):  # noqa: F811
    tour = load_tour()
    steps = drive(display, "every step")["steps"]
    assert len(steps) == len(tour.steps)
    for step, shown in zip(tour.steps, steps):
        assert shown["measuring"] is None, shown
        assert set(shown["missing"]) <= set(PAGE_VALUES), (step.title, shown["missing"])
        assert ("..." in shown["text"]) == ("..." in step.equation), shown["text"]
        page = [name for name in equation_fields(step.equation) if name in PAGE_VALUES]
        assert (PAGE_MARK in shown["text"]) == bool(page) and bool(shown["notes"]) == bool(page)
        values = shown["values"]
        for mode in ("vertex", "oim"):
            if f"{mode}_p99" in values and f"{mode}_max" in values:  # a percentile of the per-pixel worst channel is at most the largest
                assert float(values[f"{mode}_p99"]) <= float(values[f"{mode}_max"]) + 0.01
        if "interior_pixels" in values:
            assert 0 < int(values["interior_pixels"].replace(",", "")) < int(values["covered"].replace(",", ""))
        if "worked_result" in values:  # the CPU's replay of the probed pixel equals the GPU's pixel
            assert int(values["worked_result"]) == round(shown["probe_gpu"][0])
    by_title = {step.title: shown for step, shown in zip(tour.steps, steps)}
    terrain = next(shown for title, shown in by_title.items() if title.startswith("The terrain never needs"))
    assert terrain["values"]["source_faces"] == "524,288" and terrain["values"]["faces"] == "2,048"


def test_a_loading_model_shows_measuring_until_its_first_frame_is_measured(display, tmp_path):  # noqa: F811
    result = drive(display, "terrain loading", tmp_path)
    before, loading, loaded = result["before"], result["loading"], result["loaded"]
    assert "terrain" in loading["measuring"] and loading["notes"] == [loading["measuring"]]
    assert loading["title"] == loaded["title"] and loading["missing"] and loading["text"].count("...") == len(loading["missing"])
    assert result["loading_pane_errors"]  # the panes still show the bunny and its figures, but not beside the terrain's text
    assert not any(value in loading["text"] for value in before["values"].values() if any(c.isdigit() for c in value))
    assert loaded["measuring"] is None and not set(loaded["missing"]) - set(PAGE_VALUES)
    assert before["values"]["faces"] == "3,674" and loaded["values"]["faces"] == "2,048"
    assert loaded["values"]["source_faces"] == "524,288"
    assert sorted(p.name for p in tmp_path.glob("*.png")) == ["followup-object-space.png", "followup-precision.png", "followup-terrain-loaded.png",
                                                              "followup-terrain-loading.png", "followup-worked-pixel.png"]


def test_view_scene_terrain_keeps_the_pitch_given(display):  # noqa: F811
    result = drive(display, "pitch")
    assert result["given"] == 55.0
    assert result["default"] == defaults.TERRAIN_PITCH_DEG != 55.0


def test_view_scene_terrain_passes_the_pitch_given_or_the_terrains_own(monkeypatch):
    import oim.viewer.app as viewer_app
    from oim.cli import main

    seen = {}
    monkeypatch.setattr(viewer_app, "check_display", lambda: None)
    monkeypatch.setattr(viewer_app, "run_viewer", lambda model, **options: seen.update(options))
    assert main(["view", "--scene", "terrain", "--pitch", "55"]) == 0
    assert seen["scene"] == "terrain" and seen["look"]["pitch_deg"] == 55.0  # and the viewer keeps it (above)
    assert main(["view", "--scene", "terrain"]) == 0
    assert seen["look"]["pitch_deg"] == defaults.TERRAIN_PITCH_DEG
