"""GPU against independent CPU computations, on EGL (llvmpipe here); skipped when no context."""

import numpy as np
import pytest
from scenes import uv_sphere

from oim.core.camera import OrbitCamera
from oim.core.lighting.emulate import emulate_oim
from oim.core.lighting.light import Lighting
from oim.core.lighting.passes import PassOrder
from oim.core.lighting.precision import PRECISIONS
from oim.core.metrics import error_metrics
from oim.core.unwrap.atlas import prepare_atlas
from oim.gl.bake import bake_oim_maps
from oim.gl.modes import ModeName
from oim.gl.scene import SceneRenderer
from oim.pipeline import prepare_model

LIGHTS = [(0.3, 0.5, 0.8), (-0.7, 0.2, -0.4), (0.0, -1.0, 0.0), (0.5, -0.5, 0.7)]


@pytest.fixture(scope="module")
def bunny(gl_ctx):
    prepared = prepare_model(None)
    return prepared.model, bake_oim_maps(gl_ctx, prepared.model, 512, prepared.atlas.gutter_uv)


@pytest.fixture(scope="module")
def fine_sphere(gl_ctx):
    model, _ = prepare_atlas(uv_sphere(256, 128))
    return model, bake_oim_maps(gl_ctx, model, 1024)


def render_all(ctx, model, maps, precision="8bit", filtering="bilinear", light=LIGHTS[0], size=(256, 256), **lighting):
    scene = SceneRenderer(ctx, model, maps, PRECISIONS[precision], filtering, size)
    try:
        frame = scene.frame(OrbitCamera(), Lighting(light, **lighting))
        reference, mask = scene.reference_float(frame)
        images = {name: scene.image(name, frame) for name in ModeName}
        texels = scene.cpu_sampled_texels(frame)
        raw = scene.modes[ModeName.OIM].float_target
        raw = raw.read()[..., :3] if raw is not None and precision != "8bit" else None
    finally:
        scene.release()
    return frame, reference, mask, images, texels, raw


@pytest.mark.parametrize("precision", ["8bit", "16f", "32f"])
@pytest.mark.parametrize("filtering", ["nearest", "bilinear", "mipmap"])
def test_gpu_oim_equals_the_cpu_emulator(gl_ctx, bunny, precision, filtering):
    """Same plan; the emulator's texels sampled on the CPU from the stored maps (so a sampler fault
    shows): equal at 8bit and 16f on every pixel, within 1 LSB at 32f.

    The bunny occludes itself (ears over head), so this also checks that only the nearest surface
    is accumulated, whichever triangle the first pass happened to draw first.
    """
    from oim.core.lighting.emulate import HALF_ROUNDINGS

    for light in LIGHTS:
        frame, _, mask, images, texels, _ = render_all(gl_ctx, *bunny, precision, filtering, light,
                                                       material=(0.9, 0.7, 0.5))
        # GL leaves the rounding to half float to the driver: llvmpipe truncates, and blends in
        # float32 from the unrounded fragment, rounding once as it stores. Measured on llvmpipe:
        # 8bit and 16f 0 LSB everywhere (1e-3 allows for the float read-back only; at 16f the model
        # that rounded each fragment to half first matched on 96.6 % of the pixels); the model of a
        # driver that rounds to nearest stays within 1 LSB; 32f 1 LSB at 0.006 % of the pixels (a
        # float32 sum on a rounding boundary; allowed 0.1 %).
        for rounding in HALF_ROUNDINGS if precision == "16f" else HALF_ROUNDINGS[:1]:
            emulated = emulate_oim(frame.plan, texels, PRECISIONS[precision], half_rounding=rounding)
            difference = np.abs(images[ModeName.OIM] - emulated)[mask] * 255
            exact = (difference < 0.5).all(axis=-1).mean()  # all three channels: per pixel, not per channel
            if precision == "32f":
                assert difference.max() <= 1.0 + 1e-3 and exact > 0.999, (light, difference.max(), exact)
            elif rounding == "toward-zero":
                assert difference.max() <= 1e-3, (light, rounding, difference.max(), exact)
            else:
                assert difference.max() <= 1.0 + 1e-3, (light, rounding, difference.max())


def test_naive_order_on_gpu_matches_emulator_and_is_worse(gl_ctx, bunny):
    light = (-0.7, 0.2, -0.4)
    frame, reference, mask, images, texels, _ = render_all(gl_ctx, *bunny, light=light, order=PassOrder.NAIVE)
    emulated = emulate_oim(frame.plan, texels, PRECISIONS["8bit"])
    assert (np.abs(images[ModeName.OIM] - emulated)[mask] * 255).max() <= 1e-3  # measured 0: equal, but for the float read-back
    good = render_all(gl_ctx, *bunny, light=light)
    assert error_metrics(images[ModeName.OIM], reference, mask).rmse_lsb > 5 * error_metrics(good[3][ModeName.OIM], good[1], good[2]).rmse_lsb


def test_oim_on_a_fine_sphere_is_within_the_8bit_bound(gl_ctx, fine_sphere):
    """Max 3 LSB; RMSE 0.65 LSB: three rounded passes against a float reference are estimated at
    about sqrt(5/12) = 0.645 LSB (docs/precision.md), so 0.6 would be below that estimate."""
    _, reference, mask, images, _, _ = render_all(gl_ctx, *fine_sphere, size=(400, 400))
    oim = error_metrics(images[ModeName.OIM], reference, mask)
    assert oim.max_lsb <= 3.0 and oim.rmse_lsb <= 0.65, oim
    thirty_two = render_all(gl_ctx, *fine_sphere, precision="32f", size=(400, 400))
    float_error = error_metrics(thirty_two[3][ModeName.OIM], thirty_two[1], thirty_two[2])
    assert float_error.max_lsb <= 1.0 and float_error.rmse_lsb < 0.35, float_error  # map resolution + final rounding


def test_per_vertex_error_is_several_times_oims_and_falls_with_tessellation(gl_ctx):
    vertex_rmse, oim_rmse = [], []
    for segments in (12, 24, 48, 96):
        model, _ = prepare_atlas(uv_sphere(segments, segments // 2))
        maps = bake_oim_maps(gl_ctx, model, 512)
        _, reference, mask, images, _, _ = render_all(gl_ctx, model, maps, size=(256, 256))
        vertex_rmse.append(error_metrics(images[ModeName.VERTEX], reference, mask).rmse_lsb)
        oim_rmse.append(error_metrics(images[ModeName.OIM], reference, mask).rmse_lsb)
    assert all(a > b for a, b in zip(vertex_rmse, vertex_rmse[1:])), vertex_rmse
    assert vertex_rmse[0] > 4 * oim_rmse[0], (vertex_rmse, oim_rmse)
    assert max(oim_rmse) < 0.8  # OIM does not depend on the tessellation


@pytest.mark.parametrize("precision", ["16f", "32f"])
def test_float_target_keeps_negatives_and_the_resolve_clamps_them(gl_ctx, fine_sphere, precision):
    # Lit from behind: most of the visible half faces away, L.N down to about -0.85.
    _, reference, mask, images, _, raw = render_all(gl_ctx, *fine_sphere, precision=precision, light=(0.0, 0.0, -1.0))
    assert raw[mask].min() < -0.5  # the side facing away went negative: a float target does not clamp
    shown = images[ModeName.OIM][mask]
    assert shown.min() >= 0.0
    assert np.abs(shown - np.round(np.clip(raw[mask], 0, 1) * 255) / 255).max() <= 1 / 255 + 1e-6


def test_baked_normals_match_the_analytic_sphere(gl_ctx):
    model, _ = prepare_atlas(uv_sphere(128, 64))
    maps = bake_oim_maps(gl_ctx, model, 256)
    rows, columns = np.nonzero(maps.covered)
    u, v = (columns + 0.5) / 256, (rows + 0.5) / 256
    theta, phi = 2 * np.pi * u, np.pi * v
    analytic = np.stack([np.sin(phi) * np.cos(theta), -np.cos(phi), np.sin(phi) * np.sin(theta)], -1)
    baked = maps.normals[rows, columns]
    angle = np.degrees(np.arccos(np.clip((baked * analytic).sum(-1), -1, 1)))
    assert np.percentile(angle, 99) < 1.0 and maps.covered.mean() > 0.95
    # Equation 3: the six maps are the clamped halves, so for every texel they rebuild a unit normal.
    halves = maps.values
    rebuilt = np.stack([halves[0] - halves[1], halves[2] - halves[3], halves[4] - halves[5]], -1)
    assert np.allclose(rebuilt, maps.normals, atol=1e-6)
    assert ((halves[0::2] > 0) & (halves[1::2] > 0)).sum() == 0


def test_dilation_fills_every_texel_so_no_seam_is_black(gl_ctx, bunny):
    model, maps = bunny
    assert maps.covered.mean() < 0.9  # xatlas leaves gutters...
    assert np.allclose(np.linalg.norm(maps.normals, axis=-1), 1.0, atol=1e-5)  # ...and every one is filled
    for filtering in ("bilinear", "mipmap"):
        _, reference, mask, images, _, _ = render_all(gl_ctx, model, maps, filtering=filtering, size=(384, 384))
        lit = mask & (reference.max(-1) > 0.3)
        # A seam that read an empty texel would be black: about 0.5 (127 LSB) below the reference
        # there. Measured 12.9 LSB at most with either filtering (was allowed 38): 15 allows 2 LSB
        # for a driver's other rounding of the filtered texels across a chart's border.
        assert (reference - images[ModeName.OIM])[lit].max() * 255 <= 15.0, filtering
