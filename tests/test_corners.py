"""Corners found by review: each test here failed on the code before its fix.

Where the GPU executor and the CPU emulator share code (the plan, pass_colour), these tests check
against the float reference, hand-computed values, or the GPU image with the feature turned off.
"""

import math

import numpy as np
import pytest
from scenes import heightfield

from oim.core.camera import OrbitCamera
from oim.core.lighting.light import Lighting
from oim.core.lighting.passes import Blend, drawn_passes, plan_lights, plan_passes
from oim.core.lighting.precision import PRECISIONS
from oim.core.metrics import error_metrics
from oim.core.unwrap.atlas import prepare_atlas
from oim.gl.bake import bake_oim_maps
from oim.gl.modes import ModeName
from oim.gl.scene import SceneRenderer

TOP = OrbitCamera(yaw_deg=0, pitch_deg=60)


@pytest.fixture(scope="module")
def terrain(gl_ctx):
    model, _ = prepare_atlas(heightfield())
    return model, bake_oim_maps(gl_ctx, model, 512)


def _scene(gl_ctx, terrain, precision, size=(160, 160)):
    model, maps = terrain
    return SceneRenderer(gl_ctx, model, maps, PRECISIONS[precision], "bilinear", size)


# --- 1. a pass colour must be representable at the precision it is drawn at -----------------------

@pytest.mark.parametrize("light, colour", [((1, 0, 0.02), (1.5, 1.5, 1.5)), ((0.6, 0.0, 0.8), (3.0, 0.2, 1.0)),
                                           ((-0.9, 0.1, 0.3), (1.2, 1.2, 1.2))])
def test_no_pass_colour_exceeds_one_on_a_fixed_point_target_and_the_scale_restores_it(light, colour):
    norm = math.sqrt(sum(c * c for c in light))
    light = tuple(c / norm for c in light)
    maxima = (0.55, 0.5, 0.4, 0.45, 1.0, 0.0)  # a heightfield's: every map below 1 but Nz+
    plan = plan_passes(light, colour, map_max=maxima)
    diffuse = [step for step in drawn_passes(plan) if step.map_index is not None]
    assert diffuse and all(max(step.colour) <= 1.0 + 1e-12 for step in diffuse)
    gain = math.prod(1.0 + step.colour[0] for step in plan if step.blend is Blend.SCALE_UP)
    for step in diffuse:  # by hand: |Li| Cl, scaled down, times the scale-up passes' product
        axis = step.map_index // 2
        assert [c * gain for c in step.colour] == pytest.approx([abs(light[axis]) * c for c in colour])


def test_a_bright_light_on_maps_below_one_matches_the_reference(gl_ctx, terrain):
    """Max 77.6 / RMSE 34.7 LSB, against 2.8 / 0.83 with --no-skip (a colour of 1.35 drawn as 1)."""
    scene = _scene(gl_ctx, terrain, "8bit")
    try:
        frame = scene.frame(TOP, Lighting(tuple(np.array((1, 0, 0.02)) / np.linalg.norm((1, 0, 0.02))), colour=(1.5,) * 3))
        reference, mask = scene.reference_float(frame)
        error = error_metrics(scene.image(ModeName.OIM, frame), reference, mask)
    finally:
        scene.release()
    peak = 1.5
    assert error.max_lsb <= (1.5 + math.sqrt(3)) * peak + 1.0 and error.rmse_lsb <= 0.7 * peak, error


# --- 2. a skipped pass changes no pixel, at every precision -----------------------------------------

@pytest.mark.parametrize("precision", ["8bit", "16f", "32f"])
def test_skipping_changes_no_pixel_for_lights_near_the_threshold(gl_ctx, terrain, precision):
    """Random lights whose x component lands each pass from 0.1 to 1.2 LSB at most: the image
    with skipping equals the image without, pixel for pixel."""
    rng = np.random.default_rng(9)
    scene = _scene(gl_ctx, terrain, precision, size=(128, 128))
    nx_max = max(scene.textures.map_max[0], scene.textures.map_max[1])
    skipped_any = False
    try:
        for _ in range(16):
            lsb = rng.uniform(0.1, 1.2)  # Lx's largest contribution, in LSB before rounding
            lx = lsb / 255 / nx_max * rng.choice((-1, 1))
            yz = rng.normal(size=2)
            light = (lx, *(yz / np.linalg.norm(yz) * math.sqrt(1 - lx * lx)))
            frames = [scene.frame(TOP, Lighting(light, skip_passes=skip)) for skip in (True, False)]
            skipped_any |= any(not step.drawn and step.map_index in (0, 1) for step in frames[0].plan)
            images = [scene.image(ModeName.OIM, frame) for frame in frames]
            assert np.array_equal(*images), (precision, light, int((images[0] != images[1]).any(-1).sum()))
    finally:
        scene.release()
    # 8 bits skips what rounds to 0; a float target keeps every pass whose map is not empty.
    assert skipped_any == (precision == "8bit")


# --- 4. --ambient-first gives max(0, A + L1.N) + max(0, L2.N) + ... ---------------------------------

def _one_texel(normal):
    from oim.core.lighting.emulate import texels_from_normals

    return texels_from_normals(np.asarray(normal, float)[None])


@pytest.mark.parametrize("intensity", [1.0, 2.0, 3.0])
def test_ambient_first_with_a_bright_light_is_max_of_ambient_plus_diffuse(intensity):
    """I = 2, A = 0.2 gave 126 where max(0, A + L.N) is 76.5 (the scale-up multiplied A)."""
    from oim.core.lighting.emulate import emulate_oim

    light = np.array((0.3, 0.5, 0.8)) / np.linalg.norm((0.3, 0.5, 0.8))
    normal = np.array((0.9, -0.4, -0.1)) / np.linalg.norm((0.9, -0.4, -0.1))
    ambient = 0.2
    lights = [(tuple(light), (intensity,) * 3)]
    plan = plan_lights(lights, ambient=(ambient,) * 3, ambient_first=True)
    assert plan[0].map_name == "ambient"
    result = emulate_oim(plan, _one_texel(normal), PRECISIONS["8bit"])[0, 0] * 255
    by_hand = 255 * min(1.0, max(0.0, ambient + intensity * float(light @ normal)))
    assert abs(result - by_hand) <= (1.5 + math.sqrt(3) + 0.5) * intensity + 1


def test_ambient_first_with_two_lights_stays_first_in_the_first_light():
    """With two lights the ambient moved to the end, so the option did nothing."""
    from oim.core.lighting.emulate import emulate_oim

    first, second = (0.0, 0.0, 1.0), (1.0, 0.0, 0.0)
    normal = np.array((0.6, 0.0, -0.8))  # L1.N = -0.8 eats the ambient; L2.N = 0.6
    plan = plan_lights([(first, (1, 1, 1)), (second, (1, 1, 1))], ambient=(0.3,) * 3, ambient_first=True)
    original = emulate_oim(plan, _one_texel(normal), PRECISIONS["8bit"])[0, 0] * 255
    corrected = emulate_oim(plan_lights([(first, (1, 1, 1)), (second, (1, 1, 1))], ambient=(0.3,) * 3),
                            _one_texel(normal), PRECISIONS["8bit"])[0, 0] * 255
    assert np.abs(original - 255 * (max(0.0, 0.3 - 0.8) + 0.6)).max() <= 3
    assert np.abs(corrected - 255 * (0.3 + 0.6)).max() <= 3


# --- 3. --simplify with --colour-texture: the reference reads the texture at the true surface point --

def test_the_high_to_low_reference_multiplies_by_the_same_texture(gl_ctx):
    """The source got all-zero placeholder UVs, so its reference read one texel: OIM RMSE
    28.6 with the texture against 5.0 without (here 35 against 1.05). What the texture may add is
    the error of its grid lines and chart edges moving with the surface (measured 5.5), not a
    different texture."""
    from scenes import low_against_high
    from test_high_to_low import sphere

    from oim.core.mesh.transfer import simplify

    high = sphere(5)
    low, atlas = prepare_atlas(simplify(high, 2000))
    maps = bake_oim_maps(gl_ctx, low, 512, atlas.gutter_uv, source=high, use_cache=False)
    errors = {}
    for textured in (False, True):
        lighting = Lighting((0.3, 0.5, 0.8), colour_texture=textured)
        _, errors[textured], _, _ = low_against_high(gl_ctx, low, high, maps, OrbitCamera(), lighting, (256, 256))
    assert errors[True].rmse_lsb < 4 * errors[False].rmse_lsb + 3.0, errors


def test_base_colour_uvs_on_the_source_are_the_low_poly_uvs_at_the_same_point():
    """By hand on a flat square: a finer grid over the same square gets UV = (x, y) mapped linearly."""
    from oim.core.mesh.model import build_model
    from oim.core.mesh.transfer import base_colour_on_source

    def grid(cells):
        x, y = np.meshgrid(np.linspace(0, 1, cells + 1), np.linspace(0, 1, cells + 1), indexing="ij")
        index = np.arange((cells + 1) ** 2).reshape(cells + 1, cells + 1)
        a, b, c, d = index[:-1, :-1], index[1:, :-1], index[1:, 1:], index[:-1, 1:]
        faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
        positions = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], -1)
        return build_model("grid", positions, faces, np.tile([0.0, 0.0, 1.0], (x.size, 1)), None, normalise=False), positions

    low, low_positions = grid(2)
    low = type(low)(low.path, low.positions, low.normals, low.faces, (0.25 + 0.5 * low_positions[:, :2]).astype(np.float32), "file")
    high, _ = grid(7)
    textured = base_colour_on_source(low, high)
    assert len(textured.positions) == 3 * len(high.faces)
    assert np.allclose(textured.texture_uvs, 0.25 + 0.5 * textured.positions[:, :2], atol=1e-5)


# --- 6. the eighth pass after an ambient: the 8-bit framebuffer clamps before the multiply -------

@pytest.mark.parametrize("precision", ["8bit", "32f"])
def test_texture_and_ambient_against_the_reference_that_clamps_as_the_framebuffer_does(gl_ctx, terrain, precision):
    """Max 18.9 LSB with both, 4.3 with either alone. At 8 bits the framebuffer holds
    min(1, A + L.N) when the texture multiplies it; float targets clamp only at the end."""
    from dataclasses import replace

    scene = _scene(gl_ctx, terrain, precision, size=(192, 192))
    try:
        frame = scene.frame(TOP, Lighting((0.2, 0.3, 0.93), ambient=(0.35,) * 3, colour_texture=True))
        exact, mask = scene.reference_float(frame)
        clamped, _ = scene.reference_float(replace(frame, clamp_before_base_colour=True))
        oim = scene.image(ModeName.OIM, frame)
    finally:
        scene.release()
    assert np.abs(exact - clamped)[mask].max() * 255 > 20  # the case really saturates before the texture
    bound = 1.5 + math.sqrt(3) + 0.5 + 0.5  # 8-bit diffuse, the ambient's and the multiply's rounding
    if precision == "8bit":
        assert error_metrics(oim, clamped, mask).max_lsb <= bound
        assert error_metrics(oim, exact, mask).max_lsb > 20
    else:
        assert error_metrics(oim, exact, mask).max_lsb <= 0.5 + 0.5 + 0.01
