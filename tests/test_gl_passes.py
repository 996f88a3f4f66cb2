"""Pass skipping, saturation and ambient on the GPU, against the emulator and the reference."""

import numpy as np
import pytest
from scenes import heightfield, render_oim, uv_sphere

from oim.core.camera import OrbitCamera
from oim.core.lighting.emulate import emulate_oim
from oim.core.lighting.light import Lighting
from oim.core.lighting.passes import Blend, PassOrder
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


@pytest.fixture(scope="module")
def sphere(gl_ctx):
    model, _ = prepare_atlas(uv_sphere(128, 64))
    return model, bake_oim_maps(gl_ctx, model, 1024)


def test_a_heightfield_never_draws_nz_minus_and_skipping_changes_no_pixel(gl_ctx, terrain):
    light = (0.3, -0.5, 0.8)
    frame, oim, _, mask, _ = render_oim(gl_ctx, *terrain, Lighting(light), TOP)
    skipped = [step for step in frame.plan if not step.drawn]
    assert [step.map_name for step in skipped] == ["Nz-"] and "empty" in skipped[0].skipped
    _, everything, _, _, _ = render_oim(gl_ctx, *terrain, Lighting(light, skip_passes=False), TOP)
    assert mask.mean() > 0.1 and np.array_equal(oim, everything)


def test_a_pass_below_half_an_lsb_is_skipped_and_changes_no_pixel(gl_ctx, sphere):
    light = (1e-4, 0.6, 0.8)  # unit to 1e-8: Lx contributes at most 0.0255 LSB
    frame, oim, _, _, _ = render_oim(gl_ctx, *sphere, Lighting(light))
    assert sorted(step.map_name for step in frame.plan if not step.drawn) == ["Nx+", "Nx-"]
    _, everything, _, _, _ = render_oim(gl_ctx, *sphere, Lighting(light, skip_passes=False))
    assert np.array_equal(oim, everything)


# (max, RMSE) in LSB against the reference, measured on llvmpipe. Scaling by 1/peak multiplies the
# 8-bit rounding error by the peak (docs/precision.md) at the worst pixel, not on average.
MEASURED_SCALED = {1.5: (3.62, 0.546), 2.0: (4.45, 0.508), 3.7: (8.32, 0.482)}


@pytest.mark.parametrize("intensity", [1.5, 2.0, 3.7])
def test_a_light_brighter_than_one_is_scaled_and_still_right(gl_ctx, sphere, intensity):
    lighting = Lighting((0.3, 0.5, 0.8), colour=(intensity,) * 3)
    frame, oim, reference, mask, texels = render_oim(gl_ctx, *sphere, lighting)
    assert any(step.blend is Blend.SCALE_UP for step in frame.plan)
    assert np.abs(oim - emulate_oim(frame.plan, texels, PRECISIONS["8bit"]))[mask].max() * 255 <= 1e-3  # measured 0
    error = error_metrics(oim, reference, mask)
    # Margins: 1 LSB on the max (one more rounding the other way at the worst pixel), 0.05 on the
    # RMSE (a tenth: another driver's rasterisation moves which pixels round up). The old bounds,
    # 3.3 and 0.7 LSB times the peak, allowed an RMSE of 2.59 at 3.7.
    measured_max, measured_rmse = MEASURED_SCALED[intensity]
    assert error.max_lsb <= measured_max + 1.0 and error.rmse_lsb <= measured_rmse + 0.05, error
    # Without the scaling the additive sum clips at 1 before the subtractions: visibly wrong.
    unscaled = [step for step in frame.plan if step.blend is not Blend.SCALE_UP]
    naive = emulate_oim([_unscale(step, intensity) for step in unscaled], texels, PRECISIONS["8bit"])
    assert error_metrics(naive, reference, mask).max_lsb > 4 * error.max_lsb


def _unscale(step, peak):
    from dataclasses import replace

    return replace(step, colour=tuple(c * peak for c in step.colour))


def test_ambient_is_added_after_the_subtractive_passes(gl_ctx, sphere):
    ambient = (0.2, 0.2, 0.2)
    lighting = Lighting((0.0, 0.0, -1.0), ambient=ambient)  # from behind: much of the view is unlit
    frame, oim, reference, mask, _ = render_oim(gl_ctx, *sphere, lighting)
    assert frame.plan[-1].map_name == "ambient"
    unlit = mask & (reference.max(-1) < 0.2 + 1e-3)
    assert unlit.sum() > 0.3 * mask.sum()
    assert np.abs(oim[unlit] - 0.2).max() <= 1.5 / 255  # the ambient survives where L.N < 0
    assert error_metrics(oim, reference, mask).max_lsb <= 3.5


@pytest.mark.parametrize("precision", ["8bit", "16f", "32f"])
@pytest.mark.parametrize("lighting", [
    dict(),
    dict(ambient=(0.1, 0.1, 0.1), colour_texture=True),  # the clamp, ambient and eighth passes too
    dict(order=PassOrder.NAIVE, ambient_first=True, ambient=(0.2, 0.1, 0.1)),  # a first pass that is not additive
    dict(colour=(2.0, 1.6, 1.2)),  # scaled against saturation: scale-up passes
], ids=["plain", "ambient+texture", "naive+ambient-first", "bright"])
def test_the_pass_strip_in_one_sweep_equals_each_prefix_drawn_alone(gl_ctx, sphere, precision, lighting):
    """The viewer's "after pass k" thumbnails from one sweep of the passes against render() of each
    prefix of the plan, bit for bit; with a pass turned off (the user's switch) in the middle."""
    from dataclasses import replace

    from oim.core.lighting.passes import apply_user_choices
    from oim.core.lighting.precision import TargetFormat
    from oim.gl.resources import RenderTarget

    scene = SceneRenderer(gl_ctx, *sphere, PRECISIONS[precision], "bilinear", (96, 96))
    targets = []
    try:
        frame = scene.frame(OrbitCamera(yaw_deg=40), Lighting((0.5, -0.4, 0.7), material=(0.9, 0.8, 0.7), **lighting))
        plan = tuple(apply_user_choices(frame.plan, {1}, None))
        frame = replace(frame, plan=plan)
        targets = [RenderTarget(gl_ctx, (96, 96), TargetFormat.RGBA8) for _ in plan]
        oim = scene.modes[ModeName.OIM]
        assert oim.render_after_each_pass(frame, targets)
        swept = [target.read() for target in targets]
        for index in range(len(plan)):
            alone = scene.image(ModeName.OIM, replace(frame, plan=plan[: index + 1]))
            assert np.array_equal(swept[index][..., :3], alone), (index, plan[index])
        assert len({s.tobytes() for s in swept}) > 3  # the passes do change the picture
    finally:
        for target in targets:
            target.release()
        scene.release()


def test_several_lights_are_not_swept(gl_ctx, sphere):
    from oim.core.lighting.precision import TargetFormat
    from oim.gl.resources import RenderTarget

    scene = SceneRenderer(gl_ctx, *sphere, PRECISIONS["8bit"], "bilinear", (32, 32))
    try:
        frame = scene.frame(OrbitCamera(), Lighting((0.3, 0.5, 0.8), extra_lights=(((-0.5, 0.2, 0.3), (0.5, 0.2, 0.2)),)))
        targets = [RenderTarget(gl_ctx, (32, 32), TargetFormat.RGBA8) for _ in frame.plan]
        assert not scene.modes[ModeName.OIM].render_after_each_pass(frame, targets)
        for target in targets:
            target.release()
    finally:
        scene.release()
