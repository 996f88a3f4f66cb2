"""Each strategy drawn by the executor on the GPU (a real mesh: the bunny occludes itself) against
its CPU model run by the same executor on the CPU-sampled texels of the stored maps."""

import numpy as np
import pytest

from oim.core.camera import OrbitCamera
from oim.core.lighting.light import Lighting
from oim.core.lighting.passes import PassOrder
from oim.core.lighting.precision import PRECISIONS
from oim.core.lighting.strategies import STRATEGIES
from oim.core.lighting.strategy_models import emulate_strategy
from oim.core.metrics import error_metrics
from oim.gl.bake import bake_oim_maps
from oim.gl.modes import ModeName
from oim.gl.scene import SceneRenderer
from oim.pipeline import prepare_model

MATERIAL = (0.9, 0.7, 0.5)


@pytest.fixture(scope="module")
def bunny(gl_ctx):
    prepared = prepare_model(None)
    return prepared.model, bake_oim_maps(gl_ctx, prepared.model, 512, prepared.atlas.gutter_uv)


def draw_and_model(ctx, model, maps, precision, filtering, lighting, size=(192, 192)):
    """(GPU image, CPU model's image, reference, mask) of one frame."""
    scene = SceneRenderer(ctx, model, maps, PRECISIONS[precision], filtering, size)
    try:
        frame = scene.frame(OrbitCamera(), lighting)
        reference, mask = scene.reference_float(frame)
        gpu = scene.image(ModeName.OIM, frame)
        texels = scene.cpu_sampled_texels(frame)
        normals = scene.cpu_sampled_normal_texels(frame) if STRATEGIES[lighting.strategy].rgb_normal_map else None
    finally:
        scene.release()
    cpu = emulate_strategy(STRATEGIES[lighting.strategy], frame.plan, texels, PRECISIONS[precision], normal_texels=normals)
    return gpu, cpu, reference, mask


def test_the_cli_names_the_strategies_the_table_has():
    from oim.defaults import STRATEGY_NAMES

    assert STRATEGY_NAMES == tuple(STRATEGIES)


@pytest.mark.parametrize("name", sorted(STRATEGIES))
@pytest.mark.parametrize("precision, filtering", [("8bit", "bilinear"), ("8bit", "mipmap"), ("16f", "bilinear"), ("32f", "nearest")])
def test_each_strategy_on_the_gpu_equals_its_cpu_model(gl_ctx, bunny, name, precision, filtering):
    """Measured on llvmpipe at 192 x 192: 0 LSB at every covered pixel at 8bit and 16f for every
    strategy (at 16f blend and multitex matched on 96-99 % while the models rounded each fragment to
    half before the blend); at 32f within 1 LSB everywhere and exact on >= 99.98 %."""
    gpu, cpu, reference, mask = draw_and_model(gl_ctx, *bunny, precision, filtering,
                                               Lighting((0.3, 0.5, 0.8), material=MATERIAL, strategy=name))
    assert mask.mean() > 0.2
    difference = np.abs(gpu - cpu)[mask] * 255
    exact = (difference < 0.5).all(axis=-1).mean()
    if precision in ("8bit", "16f"):
        assert difference.max() <= 1e-3, (difference.max(), exact)
    else:
        assert difference.max() <= 1.0 + 1e-3 and exact >= 0.999, (difference.max(), exact)
    error = error_metrics(gpu, reference, mask)  # against the float reference: it lights the bunny, as well as measured
    measured_max, measured_rmse = IMAGE_ERROR_LSB[(name, precision, filtering)]
    assert error.max_lsb <= measured_max + 0.05 and error.rmse_lsb <= measured_rmse + 0.05, (error, measured_max, measured_rmse)


# Each strategy's image against the float reference, max / RMSE in LSB, measured on llvmpipe
# (bunny, 192 x 192, light (0.3, 0.5, 0.8), material (0.9, 0.7, 0.5); 2026-12-22), held to the
# measured value plus 0.05 LSB. 32f nearest is the maps' resolution alone, the same for all.
IMAGE_ERROR_LSB = {
    ("accum", "8bit", "bilinear"): (5.47, 0.537),
    ("blend", "8bit", "bilinear"): (4.97, 0.667),
    ("dot3", "8bit", "bilinear"): (5.96, 0.933),
    ("multitex2", "8bit", "bilinear"): (4.97, 0.667),
    ("multitex4", "8bit", "bilinear"): (4.97, 0.667),
    ("shader", "8bit", "bilinear"): (4.97, 0.525),
    ("accum", "8bit", "mipmap"): (5.47, 0.537),
    ("blend", "8bit", "mipmap"): (4.97, 0.667),
    ("dot3", "8bit", "mipmap"): (5.96, 0.933),
    ("multitex2", "8bit", "mipmap"): (4.97, 0.667),
    ("multitex4", "8bit", "mipmap"): (4.97, 0.667),
    ("shader", "8bit", "mipmap"): (4.97, 0.525),
    ("accum", "16f", "bilinear"): (5.47, 0.464),
    ("blend", "16f", "bilinear"): (5.47, 0.466),
    ("dot3", "16f", "bilinear"): (5.47, 0.644),
    ("multitex2", "16f", "bilinear"): (5.47, 0.464),
    ("multitex4", "16f", "bilinear"): (5.47, 0.460),
    ("shader", "16f", "bilinear"): (5.47, 0.453),
    ("accum", "32f", "nearest"): (22.87, 1.400),
    ("blend", "32f", "nearest"): (22.87, 1.400),
    ("dot3", "32f", "nearest"): (22.87, 1.400),
    ("multitex2", "32f", "nearest"): (22.87, 1.400),
    ("multitex4", "32f", "nearest"): (22.87, 1.400),
    ("shader", "32f", "nearest"): (22.87, 1.400),
}


@pytest.mark.parametrize("name", ["accum", "shader", "dot3", "multitex2"])
def test_two_lights_each_clamped_on_its_own(gl_ctx, bunny, name):
    lighting = Lighting((0.3, 0.5, 0.8), (1.0, 0.9, 0.8), MATERIAL, strategy=name, extra_lights=(((-0.8, 0.1, -0.3), (0.3, 0.4, 0.9)),))
    gpu, cpu, reference, mask = draw_and_model(gl_ctx, *bunny, "8bit", "bilinear", lighting)
    assert (np.abs(gpu - cpu)[mask] * 255).max() <= 1e-3
    assert error_metrics(gpu, reference, mask).rmse_lsb < 1.5


def test_accum_gives_the_same_image_in_either_pass_order_on_the_gpu(gl_ctx, bunny):
    """The accumulation buffer is signed and clamps only at GL_RETURN; blending, which clamps each
    pass, differs by tens of LSB when the subtractions come first."""
    images = {}
    for name in ("accum", "blend"):
        for order in (PassOrder.ADDITIVE_FIRST, PassOrder.NAIVE):
            images[name, order] = draw_and_model(gl_ctx, *bunny, "8bit", "bilinear",
                                                 Lighting((-0.7, 0.2, -0.4), material=MATERIAL, order=order, strategy=name))[0]
    assert np.array_equal(images["accum", PassOrder.ADDITIVE_FIRST], images["accum", PassOrder.NAIVE])
    assert np.abs(images["blend", PassOrder.ADDITIVE_FIRST] - images["blend", PassOrder.NAIVE]).max() * 255 > 20


@pytest.mark.parametrize("name", ["accum", "multitex2", "dot3", "shader"])
def test_the_probe_lists_the_strategys_draws_and_ends_on_the_gpus_pixel(gl_ctx, bunny, name):
    from oim.gl.probe import probe_frame

    scene = SceneRenderer(gl_ctx, *bunny, PRECISIONS["8bit"], "bilinear", (128, 128))
    try:
        frame = scene.frame(OrbitCamera(), Lighting((-0.7, 0.2, -0.4), material=MATERIAL, strategy=name))
        image = scene.image_uint8(ModeName.OIM, frame)
        _, mask = scene.reference_float(frame)
        rows, columns = np.nonzero(mask)
        for x, y in [(columns[k], rows[k]) for k in np.linspace(0, len(rows) - 1, 4).astype(int)]:
            probe = probe_frame(scene, frame, x, y)
            assert probe.covered and probe.oim == tuple(float(v) for v in image[y, x])
            kinds = [step.blend for step in probe.passes]
            assert kinds[0] == {"accum": "accumulate", "multitex2": "combine", "dot3": "dot3", "shader": "shader"}[name]
            assert len(kinds) == STRATEGIES[name].draw_count(frame.plan)
    finally:
        scene.release()


def test_shot_records_the_strategy_its_draws_and_the_verification(tmp_path):
    import json

    from oim.cli import main

    assert main(["shot", "--strategy", "multitex2", "--verify", "--size", "96x96", "--map-size", "128", "--out-dir", str(tmp_path)]) == 0
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["oim"]["strategy"] == "multitex2"
    draws = metrics["oim"]["passes"]
    assert [entry["draw"] for entry in draws] == ["combine"] * 4 and [len(entry["maps"]) for entry in draws] == [2, 1, 2, 1]
    assert metrics["verify"]["max_lsb"] == 0.0 and metrics["verify"]["exact_fraction"] == 1.0
    assert metrics["verify"]["covered_pixels"] == metrics["image"]["covered_pixels"] > 1000


@pytest.mark.parametrize("precision, filtering, textures",
                         [("8bit", "bilinear", 1), ("16f", "bilinear", 1), ("8bit", "mipmap", 2), ("32f", "bilinear", 2)])
def test_the_shader_reads_8bit_bilinear_maps_as_one_texture_of_words(gl_ctx, bunny, precision, filtering, textures):
    """One gather of the words where the shader can filter them as the sampler would (8-bit maps,
    as 8bit and 16f store them, bilinear); the two RGB textures and the sampler's own filter for
    mip-maps and float maps."""
    scene = SceneRenderer(gl_ctx, *bunny, PRECISIONS[precision], filtering, (64, 64))
    try:
        scene.image(ModeName.OIM, scene.frame(OrbitCamera(), Lighting((0.3, 0.5, 0.8), material=MATERIAL, strategy="shader")))
        mode = scene.modes[ModeName.OIM]
        assert len(mode.strategy_resources().packed_maps(mode.maps)) == textures
    finally:
        scene.release()
