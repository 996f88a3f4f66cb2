"""Several coloured lights: each light's diffuse term clamped on its own, on the GPU as in the emulator."""

import numpy as np
import pytest

from app.core.emulate import emulate_oim, texels_from_normals
from app.core.passes import PassStep, plan_lights


def exact(normals, lights, material):
    return np.clip(sum(np.maximum(normals @ np.asarray(d), 0)[:, None] * np.asarray(c) * material for d, c in lights), 0, 1)


LIGHTS = [((0.0, 0.0, 1.0), (0.9, 0.3, 0.2)), ((1.0, 0.0, 0.0), (0.2, 0.4, 0.9)), ((-0.6, 0.8, 0.0), (0.3, 0.6, 0.2))]


def test_each_light_is_clamped_on_its_own_in_the_emulator():
    rng = np.random.default_rng(4)
    normals = rng.normal(size=(3000, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    material = np.array([1.0, 0.9, 0.8])
    from app.core.precision import PRECISIONS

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


@pytest.mark.parametrize("precision", ["8bit", "16f", "32f"])
def test_gpu_several_lights_equal_the_emulator_and_the_reference(gl_ctx, precision):
    from app.core.atlas import prepare_atlas
    from app.core.metrics import error_metrics
    from app.core.precision import PRECISIONS
    from app.gl.bake import bake_oim_maps
    from app.gl.scene import Lighting
    from scenes import render_oim, uv_sphere

    model, _ = prepare_atlas(uv_sphere(128, 64))
    maps = bake_oim_maps(gl_ctx, model, 1024)
    lighting = Lighting(LIGHTS[0][0], LIGHTS[0][1], (1.0, 0.9, 0.8), ambient=(0.1, 0.1, 0.1), extra_lights=tuple(LIGHTS[1:]))
    frame, oim, reference, mask, texels = render_oim(gl_ctx, model, maps, lighting, precision=precision)
    assert np.abs(oim - emulate_oim(frame.plan, texels, PRECISIONS[precision]))[mask].max() * 255 <= 1.0 + 1e-3
    error = error_metrics(oim, reference, mask)
    assert error.max_lsb <= 3 * 3.24 + 1 and error.rmse_lsb < 1.2, error


def test_two_renderers_drawing_several_lights_in_turn_stay_right(gl_ctx):
    """The viewer draws its panes and then the pass strip with a second renderer; an earlier depth
    pass that used a colour mask went wrong on llvmpipe after such an interleaving."""
    from app.core.atlas import prepare_atlas
    from app.core.camera import OrbitCamera
    from app.core.precision import PRECISIONS
    from app.gl.bake import bake_oim_maps
    from app.gl.modes import ModeName
    from app.gl.scene import Lighting, SceneRenderer
    from scenes import uv_sphere

    model, _ = prepare_atlas(uv_sphere(64, 32))
    maps = bake_oim_maps(gl_ctx, model, 256)
    lighting = Lighting(LIGHTS[0][0], LIGHTS[0][1], extra_lights=tuple(LIGHTS[1:]), ambient=(0.1, 0.1, 0.1))
    panes = SceneRenderer(gl_ctx, model, maps, PRECISIONS["8bit"], "bilinear", (160, 120))
    strip = SceneRenderer(gl_ctx, model, maps, PRECISIONS["8bit"], "bilinear", (48, 48))
    try:
        frame = panes.frame(OrbitCamera(), lighting)
        texels = panes.sample_map_texels(frame)
        _, mask = panes.reference_float(frame)
        expected = emulate_oim(frame.plan, texels, PRECISIONS["8bit"])
        for _ in range(3):
            strip.image(ModeName.OIM, strip.frame(OrbitCamera(), lighting))
            assert np.abs(panes.image(ModeName.OIM, frame) - expected)[mask].max() * 255 <= 1.0 + 1e-3
    finally:
        panes.release()
        strip.release()
