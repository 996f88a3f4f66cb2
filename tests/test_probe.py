"""The pixel probe: hand-worked passes, and `oim shot --probe` against the GPU's oim.png at every precision."""

from __future__ import annotations

import json

import numpy as np
import pytest

from oim.core.lighting.emulate import emulate_oim, texels_from_normals
from oim.core.lighting.passes import PassOrder, plan_lights, plan_passes
from oim.core.lighting.precision import PRECISIONS
from oim.core.lighting.probe import PixelProbe, probe_lines, probe_pixel, probe_pixel_in, probe_position

# A normal with Nx = 100/255 and Ny = 50/255 (8-bit texels, so nothing rounds), lit by L = (0.6, -0.8, 0):
# 8-bit colours 153/255 and 204/255, fragments 100 x 153 / 255 = 60 and 50 x 204 / 255 = 40 LSB exactly.
TEXELS = np.array([100, 0, 50, 0, 0, 0]) / 255.0  # Nx+, Nx-, Ny+, Ny-, Nz+, Nz-
LIGHT = (0.6, -0.8, 0.0)


def after(probe):
    return [step.after[0] for step in probe.passes]


def test_additive_first_by_hand():
    probe = probe_pixel(plan_passes(LIGHT), TEXELS, PRECISIONS["8bit"], 3, 4, True)
    assert [step.map for step in probe.passes] == ["Nx+", "Ny-", "Nx-", "Ny+"]
    assert after(probe) == [60.0, 60.0, 60.0, 20.0]  # 60 + 0 - 0 - 40
    assert probe.oim == (20.0, 20.0, 20.0) and not any(step.clamped for step in probe.passes)
    assert probe.passes[3].texel == pytest.approx(50 / 255) and probe.passes[3].colour[0] == pytest.approx(204 / 255)


def test_the_naive_order_shows_where_the_clamp_ate_the_subtraction():
    probe = probe_pixel(plan_passes(LIGHT, order=PassOrder.NAIVE), TEXELS, PRECISIONS["8bit"], 0, 0, True)
    assert [step.map for step in probe.passes] == ["Nx-", "Ny+", "Nx+", "Ny-"]
    assert after(probe) == [0.0, 0.0, 60.0, 60.0]  # 0 - 40 clamps to 0: the 40 is lost
    assert [step.clamped for step in probe.passes] == ["", "at 0", "", ""]
    assert probe.oim[0] == 60.0


def test_a_float_target_keeps_the_negative_sum():
    probe = probe_pixel(plan_passes(LIGHT, order=PassOrder.NAIVE, target_clamps=False), TEXELS, PRECISIONS["32f"], 0, 0, True)
    assert after(probe) == pytest.approx([0.0, -40.0, 20.0, 20.0], abs=1e-4)
    assert probe.oim[0] == 20.0


def test_two_lights_each_clamped_then_added():
    lights = [(LIGHT, (1.0, 1.0, 1.0)), ((-1.0, 0.0, 0.0), (1.0, 1.0, 1.0))]
    probe = probe_pixel(plan_lights(lights), TEXELS, PRECISIONS["8bit"], 0, 0, True)
    sums = [step for step in probe.passes if step.blend == "add-clamped-at-0"]
    assert [step.map for step in sums] == ["light 1 (clamped at 0)", "light 2 (clamped at 0)"]
    assert sums[0].after[0] == 20.0 and sums[1].texel == (0.0, 0.0, 0.0)  # light 2: 0 - 100 clamps to 0
    assert probe.passes[-1].after == probe.oim == (20.0, 20.0, 20.0)


def test_an_uncovered_pixel_has_no_passes():
    probe = probe_pixel(plan_passes(LIGHT), TEXELS, PRECISIONS["8bit"], 1, 1, False)
    assert not probe.covered and probe.passes == ()
    probe = probe_pixel(plan_passes(LIGHT), TEXELS, PRECISIONS["8bit"], 5, 7, False, vertex=(1, 2, 3), reference=np.array([4, 5, 6]))
    assert probe == PixelProbe(5, 7, False, (), (0.0, 0.0, 0.0), (1.0, 2.0, 3.0), (4.0, 5.0, 6.0))


def test_the_probe_rounds_to_half_float_as_it_is_told():
    """At 16f the GPU's rounding to half float is the driver's: the probe replays the one it is given."""
    rng = np.random.default_rng(11)
    normals = rng.normal(size=(200, 3))
    texels = texels_from_normals(normals / np.linalg.norm(normals, axis=1, keepdims=True), PRECISIONS["16f"].map_dtype)
    plan = plan_lights([(LIGHT, (0.9, 0.7, 0.3)), ((-0.48, 0.36, 0.8), (0.3, 0.5, 0.7))], ambient=(0.1, 0.1, 0.1),
                       target_clamps=False, quantised_colour=False)
    differ = 0
    for rounding in ("nearest", "toward-zero"):
        image = emulate_oim(plan, texels, PRECISIONS["16f"], half_rounding=rounding) * 255
        for pixel in range(0, 200, 10):
            probe = probe_pixel(plan, texels[:, pixel], PRECISIONS["16f"], 0, 0, True, half_rounding=rounding)
            assert probe.oim == tuple(image[pixel])
    for pixel in range(200):
        steps = [probe_pixel(plan, texels[:, pixel], PRECISIONS["16f"], 0, 0, True, half_rounding=rounding).passes
                 for rounding in ("nearest", "toward-zero")]
        differ += any(a.after != b.after for a, b in zip(*steps))
    assert differ > 20  # the two roundings give different sums at some step


@pytest.mark.parametrize("precision, filtering", [("8bit", "bilinear"), ("16f", "bilinear"), ("32f", "bilinear"),
                                                  ("8bit", "nearest"), ("8bit", "mipmap")])
def test_shot_probe_matches_oim_png_and_the_reference(gl_ctx, tmp_path, precision, filtering):
    from PIL import Image

    from oim.cli import main

    size, x, y = 200, 104, 110
    out = tmp_path / precision
    assert main(["shot", "--size", f"{size}x{size}", "--map-size", "256", "--precision", precision, "--probe", f"{x},{y}",
                 "--filtering", filtering, "--light=-0.5,0.4,0.77", "--out-dir", str(out)]) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    probe = metrics["probe"]
    oim_png = np.asarray(Image.open(out / "oim.png"))[y, x].astype(float)
    assert probe["covered"] and probe["x"] == x and probe["y"] == y
    # The replay is the GPU's pixel, its texels sampled on the CPU: equal at 8bit and 16f (measured),
    # within the 1 LSB of a float32 sum on a rounding boundary at 32f (docs/precision.md).
    assert np.abs(np.array(probe["oim"]) - oim_png).max() <= (1.0 if precision == "32f" else 0.0)
    assert [p["map"] for p in probe["passes"]] == [p["map"] for p in metrics["oim"]["passes"]]
    last = np.array(probe["passes"][-1]["after"])
    assert np.abs(np.round(np.clip(last, 0, 255)) - probe["oim"]).max() == 0  # the last `after` is the result
    assert all(p["before"] == q["after"] for p, q in zip(probe["passes"][1:], probe["passes"]))
    reference = np.array(probe["reference"])
    assert np.abs(np.array(probe["oim"]) - reference).max() <= 4.0  # independent: the float per-pixel lighting
    assert np.abs(np.array(probe["vertex"]) - np.asarray(Image.open(out / "vertex.png"))[y, x]).max() == 0
    background = main(["shot", "--size", f"{size}x{size}", "--map-size", "256", "--probe", "2,2", "--out-dir", str(out / "bg")])
    assert background == 0 and json.loads((out / "bg" / "metrics.json").read_text())["probe"]["covered"] is False


def test_probe_outside_the_image_is_refused(capsys):
    from oim.cli import main

    assert main(["shot", "--size", "100x80", "--probe", "100,5", "--out-dir", "/nonexistent/x"]) == 2
    assert "outside the 100x80 image" in capsys.readouterr().err


def test_each_pass_starts_where_the_one_before_ended_in_the_target_it_names():
    probe = probe_pixel(plan_passes(LIGHT, ambient=(0.1, 0.1, 0.1)), TEXELS, PRECISIONS["8bit"], 0, 0, True)
    assert probe.passes[0].before == (0.0, 0.0, 0.0)
    assert all(step.before == previous.after for step, previous in zip(probe.passes[1:], probe.passes))
    assert {step.target for step in probe.passes} == {"framebuffer"}
    lights = [(LIGHT, (1.0, 1.0, 1.0)), ((-1.0, 0.0, 0.0), (1.0, 1.0, 1.0))]
    probe = probe_pixel(plan_lights(lights, ambient=(0.1, 0.1, 0.1)), TEXELS, PRECISIONS["8bit"], 0, 0, True)
    # Light 1 draws 4 passes into its own target and is added to the sum, light 2 likewise (2 passes), then the ambient.
    assert [step.target for step in probe.passes] == ["light 1"] * 4 + ["sum of the lights"] + ["light 2"] * 2 + ["sum of the lights"] * 2
    assert [step.before[0] for step in probe.passes] == [0.0, 60.0, 60.0, 60.0, 0.0, 0.0, 0.0, 20.0, 20.0]  # each light from zero
    assert probe.passes[6].clamped == "at 0" and probe.passes[7].texel == (0.0, 0.0, 0.0)  # light 2: 0 - 100 clamped at 0
    assert probe.passes[-1].after == probe.oim == (46.0, 46.0, 46.0)  # 20 + round(0.1 x 255)
    assert probe.passes[4].colour == probe.passes[7].colour == (1.0, 1.0, 1.0)  # a sum adds the light as it is


def test_the_probe_error_is_the_largest_channel_difference_from_the_reference_and_it_writes_as_json():
    probe = probe_pixel(plan_passes(LIGHT), TEXELS, PRECISIONS["8bit"], 3, 4, True, vertex=(19.0, 20.0, 21.0, 255.0),
                        reference=np.array([20.5, 18.0, 23.0]))  # an RGBA value keeps its RGB
    assert probe.error_lsb == 3.0 and probe.reference == (20.5, 18.0, 23.0) and probe.vertex == (19.0, 20.0, 21.0)
    written = json.loads(json.dumps(probe.as_json()))
    assert written["x"] == 3 and written["y"] == 4 and written["covered"] is True and written["error_lsb"] == 3.0
    assert written["oim"] == [20.0, 20.0, 20.0] and written["vertex"] == [19.0, 20.0, 21.0] and written["reference"] == [20.5, 18.0, 23.0]
    assert [step["after"] for step in written["passes"]] == [[60.0] * 3, [60.0] * 3, [60.0] * 3, [20.0] * 3]
    assert written["passes"][0]["colour"] == [153 / 255] * 3 and written["passes"][0]["map"] == "Nx+"
    bare = probe_pixel(plan_passes(LIGHT), TEXELS, PRECISIONS["8bit"], 0, 0, True).as_json()
    assert bare["error_lsb"] is None and bare["reference"] is None and bare["vertex"] is None


def test_probe_lines_one_line_a_pass_in_lsb():
    probe = probe_pixel(plan_passes(LIGHT, order=PassOrder.NAIVE), TEXELS, PRECISIONS["8bit"], 3, 4, True, vertex=(19.0, 20.0, 21.0),
                        reference=(20.5, 18.0, 23.0)).as_json()
    lines = probe_lines(probe, "8bit")
    assert lines[0] == "probe (3, 4), 8bit, values in LSB (0-255):"
    assert len(lines) == 1 + 4 + 1
    assert lines[1] == "   1 Nx-                    reverse-subtract  colour 0.600 texel 0.000  (   0.0,    0.0,    0.0) -> (   0.0,    0.0,    0.0)"
    assert lines[2].startswith("   2 Ny+ ") and lines[2].endswith("-> (   0.0,    0.0,    0.0)  clamped at 0")
    assert " texel 0.196 " in lines[2]  # 50/255
    assert lines[3].startswith("   3 Nx+ ") and lines[3].endswith("-> (  60.0,   60.0,   60.0)")
    assert lines[-1] == ("  OIM (  60.0,   60.0,   60.0)  per-vertex (  19.0,   20.0,   21.0)  reference (  20.5,   18.0,   23.0)  "
                         "OIM error 42.00 LSB")
    uncovered = probe_pixel(plan_passes(LIGHT), TEXELS, PRECISIONS["8bit"], 1, 2, False).as_json()
    assert probe_lines(uncovered, "16f") == ["probe (1, 2), 16f: the model does not cover this pixel"]


def test_probe_lines_shows_the_largest_channel_of_a_base_colour_texel():
    probe = {"x": 0, "y": 0, "covered": True, "oim": [1, 2, 3], "vertex": [0, 0, 0], "reference": [0, 0, 0], "error_lsb": 3.0,
             "passes": [{"map": "base colour", "blend": "modulate", "colour": [0.2, 0.9, 0.4], "texel": [0.1, 0.5, 0.3],
                         "before": [1, 2, 3], "after": [1, 2, 3], "clamped": ""}]}
    assert " colour 0.900 texel 0.500 " in probe_lines(probe, "8bit")[1]


@pytest.mark.parametrize("width, height", [(200, 100), (90, 160), (64, 64)])
def test_a_probe_position_names_the_same_point_of_the_square_in_any_pane(width, height):
    rect = (30, 40, width, height)  # where the pane lies does not matter, only its size
    side = min(width, height)
    assert probe_pixel_in(rect, (0.5, 0.5)) == (width // 2, height // 2)
    # The square's corners: its top left pixel, and past its bottom right edge the last pixel inside it.
    assert probe_pixel_in(rect, (0.0, 0.0)) == ((width - side) // 2, (height - side) // 2)
    assert probe_pixel_in(rect, (0.999, 0.999)) == ((width + side) // 2 - 1, (height + side) // 2 - 1)
    # Far outside: held to the pane.
    assert probe_pixel_in(rect, (-5.0, 7.0)) == (0, height - 1) and probe_pixel_in(rect, (9.0, -3.0)) == (width - 1, 0)
    assert probe_position(rect, width / 2, height / 2) == (0.5, 0.5)
    assert probe_position(rect, width / 2 + side, height / 2 - side / 4) == (1.5, 0.25)
    for x in range(0, width, 7):
        for y in range(0, height, 5):
            assert probe_pixel_in(rect, probe_position(rect, x + 0.5, y + 0.5)) == (x, y)


def test_the_base_colour_pass_records_the_texture_colour_the_pixel_read():
    plan = plan_lights([(LIGHT, (1.0, 1.0, 1.0))], colour_texture=True)
    # Base colour (0.2, 0.6, 1.0) is 51, 153, 255 in 8 bits: round(20 x 51 / 255) = 4, 12, then 20.
    probe = probe_pixel(plan, np.concatenate([TEXELS, [0.2, 0.6, 1.0]]), PRECISIONS["8bit"], 0, 0, True)
    assert probe.passes[-1].map == "base colour" and probe.passes[-1].texel == (0.2, 0.6, 1.0)
    assert probe.passes[-1].before == (20.0, 20.0, 20.0) and probe.passes[-1].after == probe.oim == (4.0, 12.0, 20.0)
    untextured = probe_pixel(plan, TEXELS, PRECISIONS["8bit"], 0, 0, True)  # no base-colour texture: it reads 1
    assert untextured.passes[-1].texel == 1.0 and untextured.oim == (20.0, 20.0, 20.0)
