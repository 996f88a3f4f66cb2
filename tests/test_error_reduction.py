"""The viewer's GPU error reduction against the CPU metrics (app/oim/core/metrics.py), on EGL."""

import numpy as np
import pytest

from oim.core.camera import OrbitCamera
from oim.core.lighting.light import Lighting
from oim.core.lighting.precision import PRECISIONS
from oim.core.metrics import error_metrics
from oim.gl.bake import bake_oim_maps
from oim.gl.error_reduction import BLOCK, ErrorReduction
from oim.gl.modes import ModeName
from oim.gl.scene import SceneRenderer
from oim.pipeline import prepare_model


@pytest.fixture(scope="module")
def bunny(gl_ctx):
    prepared = prepare_model(None)
    return prepared.model, bake_oim_maps(gl_ctx, prepared.model, 256, prepared.atlas.gutter_uv)


# Sizes that are not multiples of the block (partial blocks at the edges) and one that needs a single level.
@pytest.mark.parametrize("size", [(300, 498), (BLOCK, BLOCK), (129, 67)])
def test_gpu_reduction_equals_the_cpu_metrics(gl_ctx, bunny, size):
    scene = SceneRenderer(gl_ctx, *bunny, PRECISIONS["8bit"], "bilinear", size)
    reduction = ErrorReduction(gl_ctx)
    try:
        for light in [(0.3, 0.5, 0.8), (-0.7, 0.2, -0.4)]:
            frame = scene.frame(OrbitCamera(yaw_deg=50), Lighting(light, material=(0.9, 0.7, 0.5)))
            reference, mask = scene.reference_float(frame)
            reference_target = scene.modes[ModeName.REFERENCE].float_target
            for mode in (ModeName.VERTEX, ModeName.OIM):
                target = scene.render(mode, frame)
                expected = error_metrics(target.read()[..., :3], reference, mask)
                measured = reduction.measure(target.colour[0], reference_target.colour[0])
                assert measured.pixels == expected.pixels == int(mask.sum())
                assert measured.max_lsb == pytest.approx(expected.max_lsb, abs=1e-3)
                assert measured.rmse_lsb == pytest.approx(expected.rmse_lsb, rel=1e-4)
                assert expected.max_lsb > 0.0  # a render that is not the reference: the figures mean something
    finally:
        reduction.release()
        scene.release()


def test_gpu_reduction_of_an_uncovered_image_is_none(gl_ctx):
    image = gl_ctx.texture((20, 20), 4, np.full((20, 20, 4), 200, np.uint8).tobytes())
    empty_reference = gl_ctx.texture((20, 20), 4, np.zeros((20, 20, 4), np.float32).tobytes(), dtype="f4")
    reduction = ErrorReduction(gl_ctx)
    try:
        assert reduction.measure(image, empty_reference) is None
    finally:
        reduction.release()
        image.release()
        empty_reference.release()


def test_gpu_reduction_sees_a_single_bad_pixel(gl_ctx):
    """One pixel off by 40 LSB in a flat, exact image: the max finds it, the RMSE is sqrt(40^2 / (3 N))."""
    width, height = 77, 45
    values = np.full((height, width, 4), 100, np.uint8)
    reference = np.concatenate([np.full((height, width, 3), 100 / 255, np.float32), np.ones((height, width, 1), np.float32)], -1)
    values[30, 60, 1] = 140
    image = gl_ctx.texture((width, height), 4, values.tobytes())
    reference_texture = gl_ctx.texture((width, height), 4, reference.tobytes(), dtype="f4")
    reduction = ErrorReduction(gl_ctx)
    try:
        measured = reduction.measure(image, reference_texture)
        assert measured.pixels == width * height
        assert measured.max_lsb == pytest.approx(40.0, abs=1e-3)
        assert measured.rmse_lsb == pytest.approx(np.sqrt(40.0**2 / (3 * width * height)), rel=1e-4)
    finally:
        reduction.release()
        image.release()
        reference_texture.release()
