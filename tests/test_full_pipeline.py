"""The original's eight passes: ambient, six diffuse, the base-colour texture; and its order's cost."""

import numpy as np
import pytest

from oim.core.lighting.passes import Blend, plan_lights


def test_the_plan_has_eight_passes_in_the_corrected_and_the_original_order():
    lights = [((0.3, 0.5, 0.8), (1.0, 1.0, 1.0))]
    corrected = plan_lights(lights, ambient=(0.2, 0.2, 0.2), colour_texture=True)
    original = plan_lights(lights, ambient=(0.2, 0.2, 0.2), colour_texture=True, ambient_first=True)
    assert len(corrected) == len(original) == 8
    assert [s.map_name for s in corrected][-2:] == ["ambient", "base colour"]
    assert original[0].map_name == "ambient" and original[-1].blend is Blend.MODULATE


@pytest.fixture(scope="module")
def textured_sphere(gl_ctx):
    from scenes import uv_sphere

    from oim.core.unwrap.atlas import prepare_atlas
    from oim.gl.bake import bake_oim_maps

    model, _ = prepare_atlas(uv_sphere(96, 48))
    return model, bake_oim_maps(gl_ctx, model, 512)


@pytest.mark.parametrize("precision", ["8bit", "32f"])
@pytest.mark.parametrize("ambient_first", [False, True])
def test_every_pass_kind_on_gpu_equals_the_emulator(gl_ctx, textured_sphere, precision, ambient_first):
    from scenes import render_oim

    from oim.core.lighting.emulate import emulate_oim
    from oim.core.lighting.light import Lighting
    from oim.core.lighting.precision import PRECISIONS

    lighting = Lighting((-0.6, 0.3, 0.7), ambient=(0.2, 0.2, 0.2), colour_texture=True, ambient_first=ambient_first)
    frame, oim, _, mask, texels = render_oim(gl_ctx, *textured_sphere, lighting, precision=precision, size=(192, 192))
    assert texels.shape[0] == 9  # six maps and the base colour's R, G, B
    # Measured 1 LSB at both precisions: the base-colour multiply (DST_COLOR, ZERO) rounds on the
    # GPU unlike the emulator's round(s d) at 20 of 23,627 pixels (8bit); without it the image is exact.
    assert np.abs(oim - emulate_oim(frame.plan, texels, PRECISIONS[precision]))[mask].max() * 255 <= 1.0 + 1e-3


def test_ambient_first_lets_the_subtractive_passes_eat_the_ambient(gl_ctx, textured_sphere):
    from oim.core.camera import OrbitCamera
    from oim.core.lighting.light import Lighting
    from oim.core.lighting.precision import PRECISIONS
    from oim.core.metrics import error_metrics
    from oim.gl.modes import ModeName
    from oim.gl.scene import SceneRenderer

    scene = SceneRenderer(gl_ctx, *textured_sphere, PRECISIONS["8bit"], "bilinear", (192, 192))
    try:
        errors = {}
        for first in (False, True):
            lighting = Lighting((0.0, 0.0, -1.0), ambient=(0.25, 0.25, 0.25), colour_texture=True, ambient_first=first)
            frame = scene.frame(OrbitCamera(), lighting)
            reference, mask = scene.reference_float(frame)
            errors[first] = error_metrics(scene.image(ModeName.OIM, frame), reference, mask)
    finally:
        scene.release()
    assert errors[False].max_lsb <= 4.5
    assert errors[True].rmse_lsb > 10 * errors[False].rmse_lsb  # the unlit side lost its ambient
