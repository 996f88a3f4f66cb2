"""Several coloured lights: each light's diffuse term clamped on its own, on the GPU as in the emulator."""

import numpy as np
import pytest

from oim.core.lighting.emulate import emulate_oim, texels_from_normals
from oim.core.lighting.passes import PassStep, plan_lights


def exact(normals, lights, material):
    return np.clip(sum(np.maximum(normals @ np.asarray(d), 0)[:, None] * np.asarray(c) * material for d, c in lights), 0, 1)


LIGHTS = [((0.0, 0.0, 1.0), (0.9, 0.3, 0.2)), ((1.0, 0.0, 0.0), (0.2, 0.4, 0.9)), ((-0.6, 0.8, 0.0), (0.3, 0.6, 0.2))]


def test_each_light_is_clamped_on_its_own_in_the_emulator():
    rng = np.random.default_rng(4)
    normals = rng.normal(size=(3000, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    material = np.array([1.0, 0.9, 0.8])
    from oim.core.lighting.precision import PRECISIONS

    plan = plan_lights(LIGHTS, material)
    assert {step.light for step in plan} == {0, 1, 2}
    result = emulate_oim(plan, texels_from_normals(normals), PRECISIONS["8bit"])
    assert np.abs(result - exact(normals, LIGHTS, material)).max() * 255 <= 3 * 3.24
    # One shared framebuffer would compute max(0, sum of the lights), visibly wrong where one faces away.
    shared = [PassStep(s.map_index, s.colour, s.blend, s.reason) for s in plan]  # every step as light 0
    wrong = emulate_oim(sorted(shared, key=lambda s: s.blend.value), texels_from_normals(normals), PRECISIONS["8bit"])
    assert np.abs(wrong - exact(normals, LIGHTS, material)).max() * 255 > 20


def test_at_most_four_lights():
    with pytest.raises(ValueError):
        plan_lights([((0, 0, 1), (1, 1, 1))] * 5)


# (max, RMSE) in LSB of OIM's arithmetic against the same maps lit exactly (maps-dot, whose own
# output rounds once more), for LIGHTS on material (1, 0.9, 0.8) with ambient 0.1, worked out by
# hand from docs/precision.md. The additive colours (largest channel): light 1 Nz+ 0.9; light 2
# Nx+ 0.72; light 3 Nx- 0.324 and Ny+ 0.432 (k_sum 0.9, 0.72, 0.756).
# 8bit: each light 1.5 + 0.5 sqrt 3 + 0.5 k_sum + 0.01 (2.826, 2.736, 2.754): 8.316, the lights
#   added exactly, + 0.5 for the ambient pass + 0.5 for maps-dot's rounding = 9.316. RMSE:
#   independent uniform roundings, 5/12 LSB^2 a light and 1/12 each final rounding: sqrt(17/12) = 1.190.
# 16f: each light 0.5 + 0.5 k_sum + 12 x 0.125 (2.45, 2.36, 2.378): 7.188, + 0.125 per half-float sum
#   of a light, + 0.5 = 8.063. RMSE: the maps' k_i^2 / 12 (1.62 / 12) and the two final roundings
#   (2 / 12): sqrt(0.3017) = 0.549, + 0.1 = 0.649.
# 32f: the final rounding (0.501) and maps-dot's (0.5): 1.001; RMSE sqrt(2 / 12) = 0.408.
SEVERAL_LIGHTS_BOUND_LSB = {"8bit": (9.316, 1.190), "16f": (8.063, 0.649), "32f": (1.001, 0.408)}
ADDITIVE_COLOURS = [0.9, 0.72, 0.324, 0.432]  # what the bounds above were worked out from


@pytest.mark.parametrize("precision", ["8bit", "16f", "32f"])
def test_gpu_several_lights_equal_the_emulator_and_the_reference(gl_ctx, precision):
    """Each precision within its own derived bound (it was one loose 10.7 / 1.2 LSB for all three:
    measured 3.0 / 0.66 at 8bit and 0.60 / 0.28 at 32f)."""
    from scenes import render_oim, uv_sphere

    from oim.core.camera import OrbitCamera
    from oim.core.lighting.light import Lighting
    from oim.core.lighting.precision import PRECISIONS
    from oim.core.metrics import error_metrics
    from oim.core.unwrap.atlas import prepare_atlas
    from oim.gl.bake import bake_oim_maps
    from oim.gl.modes import MAPS_DOT
    from oim.gl.scene import SceneRenderer

    model, _ = prepare_atlas(uv_sphere(128, 64))
    maps = bake_oim_maps(gl_ctx, model, 1024)
    lighting = Lighting(LIGHTS[0][0], LIGHTS[0][1], (1.0, 0.9, 0.8), ambient=(0.1, 0.1, 0.1), extra_lights=tuple(LIGHTS[1:]))
    frame, oim, reference, mask, texels = render_oim(gl_ctx, model, maps, lighting, precision=precision)
    # Measured: 8bit and 16f 0 LSB (1e-3: the float read-back), 32f 1 LSB (see test_gl_render). At 16f
    # the lights' sum is a blend into the half-float target, computed in float32 and rounded toward
    # zero as llvmpipe stores it; rounding each fragment to half first, the model missed the GPU
    # by 1 LSB at 0.42 % of the channels.
    allowed = 1e-3 if precision in ("8bit", "16f") else 1.0 + 1e-3
    assert np.abs(oim - emulate_oim(frame.plan, texels, PRECISIONS[precision]))[mask].max() * 255 <= allowed
    scene = SceneRenderer(gl_ctx, model, maps, PRECISIONS[precision], "bilinear", (256, 256))
    try:
        maps_dot = scene.image(MAPS_DOT, scene.frame(OrbitCamera(), lighting))
    finally:
        scene.release()
    from oim.core.lighting.passes import Blend

    assert [max(s.colour) for s in frame.plan if s.blend is Blend.ADD and s.map_index is not None] == pytest.approx(ADDITIVE_COLOURS)
    max_bound, rmse_bound = SEVERAL_LIGHTS_BOUND_LSB[precision]
    arithmetic = error_metrics(oim, maps_dot, mask)
    assert arithmetic.max_lsb <= max_bound and arithmetic.rmse_lsb <= rmse_bound, (arithmetic, max_bound, rmse_bound)
    # Against the reference, the maps' own error (bilinear texels, not renormalised normals) adds on.
    maps_error = error_metrics(maps_dot, reference, mask)
    error = error_metrics(oim, reference, mask)
    assert error.max_lsb <= max_bound + maps_error.max_lsb and error.rmse_lsb <= rmse_bound + maps_error.rmse_lsb, error


def test_two_renderers_drawing_several_lights_in_turn_stay_right(gl_ctx):
    """The viewer draws its panes and then the pass strip with a second renderer; an earlier depth
    pass that used a colour mask went wrong on llvmpipe after such an interleaving."""
    from scenes import uv_sphere

    from oim.core.camera import OrbitCamera
    from oim.core.lighting.light import Lighting
    from oim.core.lighting.precision import PRECISIONS
    from oim.core.unwrap.atlas import prepare_atlas
    from oim.gl.bake import bake_oim_maps
    from oim.gl.modes import ModeName
    from oim.gl.scene import SceneRenderer

    model, _ = prepare_atlas(uv_sphere(64, 32))
    maps = bake_oim_maps(gl_ctx, model, 256)
    lighting = Lighting(LIGHTS[0][0], LIGHTS[0][1], extra_lights=tuple(LIGHTS[1:]), ambient=(0.1, 0.1, 0.1))
    panes = SceneRenderer(gl_ctx, model, maps, PRECISIONS["8bit"], "bilinear", (160, 120))
    strip = SceneRenderer(gl_ctx, model, maps, PRECISIONS["8bit"], "bilinear", (48, 48))
    try:
        frame = panes.frame(OrbitCamera(), lighting)
        texels = panes.cpu_sampled_texels(frame)
        _, mask = panes.reference_float(frame)
        expected = emulate_oim(frame.plan, texels, PRECISIONS["8bit"])
        for _ in range(3):
            strip.image(ModeName.OIM, strip.frame(OrbitCamera(), lighting))
            assert np.abs(panes.image(ModeName.OIM, frame) - expected)[mask].max() * 255 <= 1e-3  # measured 0
    finally:
        panes.release()
        strip.release()
