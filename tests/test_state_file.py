"""Saved states (GL-free): what F12 writes reads back as the same view, the live page's dump reads
as shot's options, and a bad file is one line naming the file and the problem."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest

from oim.cli import build_parser
from oim.core.camera import OrbitCamera
from oim.core.lighting.passes import PassOrder
from oim.errors import OimError
from oim.session import ViewerState
from oim.state_file import load_state, state_as_json, write_state


def _changed_state() -> ViewerState:
    """Every field the file holds away from its default, so a field dropped on the way shows."""
    state = ViewerState()
    state.camera = OrbitCamera(yaw_deg=-47.5, pitch_deg=12.25, distance_scale=0.8, fov_deg=30.0, target=(0.1, -0.05, 0.2))
    state.lights = [[(0.6, 0.0, 0.8), (1.0, 0.9, 0.8)], [(0.0, 1.0, 0.0), (0.2, 0.3, 0.4)]]
    state.intensity, state.material_colour, state.ambient = 1.5, (0.7, 0.6, 0.5), (0.05, 0.1, 0.15)
    state.strategy, state.precision, state.filtering, state.order = "dot3", "16f", "mipmap", PassOrder.NAIVE
    state.colour_texture, state.ambient_first, state.two_sided, state.skip_passes, state.wireframe = True, True, True, False, True
    state.model_path, state.crease_deg, state.simplify = "/models/part.obj", 45.0, 500
    state.pane_count, state.pane_modes = 2, ["oim", "heatmap", "vertex", "reference", "heatmap-vertex"]
    state.passes_shown, state.passes_off, state.heat_full_scale_lsb = 3, {1, 4}, 16.0
    state.specular_colour, state.shininess = (0.5, 0.4, 0.3), 64
    return state


def test_a_saved_state_reads_back_as_the_same_view(tmp_path):
    state = _changed_state()
    path = write_state(tmp_path / "view.json", state, (300, 498), 2048, supersample=True, screenshot="view.png")
    saved = load_state(path)
    back = saved.state
    assert saved.pane_size == (300, 498) and saved.supersample and saved.screenshot == "view.png"
    assert back.camera == state.camera
    assert back.lights == [[tuple(d), tuple(c)] for d, c in state.lights]
    assert back.lighting() == state.lighting()  # what every pane draws with
    assert back.map_size == 2048 and not back.map_size_by_need  # the size baked, kept as it is
    for name in ("intensity", "material_colour", "ambient", "strategy", "precision", "filtering", "order", "colour_texture",
                 "ambient_first", "two_sided", "skip_passes", "wireframe", "model_path", "crease_deg", "simplify", "pane_count",
                 "passes_shown", "passes_off", "heat_full_scale_lsb", "specular_colour", "shininess"):
        assert getattr(back, name) == getattr(state, name), name
    assert back.visible_modes() == state.visible_modes() == ["oim", "heatmap"]
    assert state_as_json(back, saved.pane_size, 2048, True, "view.png") == json.loads(path.read_text())


def test_a_relative_model_path_is_read_beside_the_state_file(tmp_path):
    data = state_as_json(replace(ViewerState(), model_path="models/duck.glb"), (200, 200), 1024)
    (tmp_path / "s.json").write_text(json.dumps(data))
    assert load_state(tmp_path / "s.json").state.model_path == str(tmp_path / "models" / "duck.glb")


def test_the_live_pages_dump_reads_as_shots_options(tmp_path):
    dump = {"step": 4, "drawn": 6, "passes": 6, "size": [360, 360],
            "shot_args": ["--light=-0.6,0.45,0.66@1,0.95,0.9", "--intensity", "1.2", "--material-colour", "0.8,0.7,0.6",
                          "--precision", "8bit", "--filtering", "bilinear", "--order", "subtractive-first", "--map-size", "512",
                          "--yaw", "-20", "--pitch", "15", "--crease", "30", "--colour-texture",
                          "--specular-colour", "0.5,0.5,0.5", "--shininess", "64"]}
    (tmp_path / "dump.json").write_text(json.dumps(dump))
    saved = load_state(tmp_path / "dump.json", build_parser())
    state = saved.state
    assert saved.pane_size == (360, 360) and state.map_size == 512 and not state.map_size_by_need
    norm = (0.36 + 0.2025 + 0.4356) ** 0.5
    assert state.lights[0][0] == pytest.approx((-0.6 / norm, 0.45 / norm, 0.66 / norm))
    assert state.lights[0][1] == (1.0, 0.95, 0.9) and state.intensity == 1.2  # the intensity multiplies once, in lighting()
    assert state.lighting().colour == pytest.approx((1.2, 1.14, 1.08))
    assert (state.camera.yaw_deg, state.camera.pitch_deg) == (-20.0, 15.0)
    assert state.order is PassOrder.NAIVE and state.colour_texture and state.material_colour == (0.8, 0.7, 0.6)
    assert state.lighting().specular.colour == (0.5, 0.5, 0.5) and state.lighting().specular.shininess == 64


@pytest.mark.parametrize("content, says", [
    ("{not json", "not JSON"),
    ("[1, 2]", "not a state file"),
    ('{"format": "something"}', 'no "format": "oim-state"'),
    ('{"format": "oim-state", "version": 99, "lights": []}', "newer than this oim reads"),
    ('{"format": "oim-state", "version": 1}', "lights is missing"),
    ('{"format": "oim-state", "version": 1, "lights": [{"direction": [0, 0, 0], "colour": [1, 1, 1]}], "panes": {"size": [9, 9]}}',
     "lights[0].direction must be a non-zero direction"),
    ('{"format": "oim-state", "version": 1, "lights": [{"direction": [0, 0, 1], "colour": [1, 1, 1]}], "panes": {"size": [100, 100]},'
     ' "camera": {"pitch_deg": "up"}}', 'camera.pitch_deg must be a number from -89 to 89, got "up"'),
    ('{"format": "oim-state", "version": 1, "lights": [{"direction": [0, 0, 1], "colour": [1, 1, 1]}], "panes": {"size": [100, 100]},'
     ' "options": {"precision": "12bit"}}', 'options.precision must be one of 8bit, 16f, 32f, got "12bit"'),
    ('{"format": "oim-state", "version": 1, "lights": [{"direction": [0, 0, 1], "colour": [1, 1, 1]}],'
     ' "panes": {"size": [100, 100], "modes": ["oim", "x-ray"]}}', "panes.modes must be a list of 1 to 5 of"),
    ('{"format": "oim-state", "version": 1, "lights": [{"direction": [0, 0, 1], "colour": [1, 1, 1]}], "panes": {"size": [100, 100]},'
     ' "shininess": 48}', "shininess must be a power of two from 1 to 128 (one squaring pass per doubling), got 48"),
    ('{"shot_args": ["--ligth=1,0,0"], "size": [100, 100]}', "shot_args: unrecognized argument --ligth=1,0,0 (did you mean --light?)"),
    ('{"shot_args": ["--precision", "12bit"], "size": [100, 100]}', "shot_args: --precision: invalid choice"),
])
def test_a_bad_state_file_is_one_line_naming_the_file_and_the_problem(tmp_path, content, says):
    path = tmp_path / "bad.json"
    path.write_text(content)
    with pytest.raises(OimError) as raised:
        load_state(path, build_parser())
    message = str(raised.value)
    assert message.startswith(f"{path}: ") and "\n" not in message and says in message, message


def test_a_missing_or_binary_state_file_is_one_line(tmp_path):
    with pytest.raises(OimError, match="no such file"):
        load_state(tmp_path / "none.json")
    (tmp_path / "picture.json").write_bytes(b"\x89PNG\r\n\x1a\n\xff\xfe")
    with pytest.raises(OimError, match="not a state file"):
        load_state(tmp_path / "picture.json")


def test_view_and_shot_refuse_a_bad_state_file_in_one_line_before_any_window(tmp_path, capsys):
    from oim.cli import main

    (tmp_path / "bad.json").write_text('{"format": "oim-state", "version": 1, "lights": "sideways"}')
    for command in ("view", "shot"):
        assert main([command, "--state", str(tmp_path / "bad.json")]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and err.startswith(f"oim: error: {tmp_path / 'bad.json'}: lights must be"), err
    assert main(["shot", str(tmp_path / "model.obj"), "--state", str(tmp_path / "bad.json")]) == 2
    assert "names the model: give no MODEL with it" in capsys.readouterr().err
