"""oim stress: every case passes on this implementation, and a broken one is caught."""


from oim.commands import stress
from oim.core.lighting.passes import PassOrder, plan_passes


def test_light_cases_all_pass_within_their_bounds():
    results = stress.run_light_cases(quick=True)
    assert results and all(r.passed for r in results), [f for r in results for f in r.failures]
    random_case = next(r for r in results if r.name == "random on the sphere")
    assert 0 < random_case.worst_lsb["8bit"] <= random_case.bound_lsb["8bit"]


def test_a_wrong_pass_order_fails_the_stress_test(monkeypatch):
    monkeypatch.setattr(stress, "plan_passes", lambda *a, **k: plan_passes(*a, **{**k, "order": PassOrder.NAIVE}))
    results = stress.run_light_cases(quick=True)
    assert any(not r.passed for r in results)


def test_specular_cases_pass_up_to_n_128_and_one_squaring_too_few_fails(monkeypatch):
    results = stress.run_specular_cases(quick=True)
    names = {r.name for r in results}
    assert {"half vector random, n = 128", "grazing light, n = 128", "half vector on an axis, n = 128"} <= names
    assert all(r.passed for r in results), [f for r in results for f in r.failures]
    from oim.core.lighting import specular

    real = specular.squarings
    monkeypatch.setattr(specular, "squarings", lambda n: max(real(n) - 1, 0))  # n / 2: the highlight too wide
    assert any(not r.passed for r in stress.run_specular_cases(quick=True))


def test_geometry_cases_all_pass(gl_ctx):
    results = stress.run_geometry_cases(quick=True)
    names = {r.name for r in results}
    assert {"scaled to 1e-6", "offset by 1e6", "flipped normals", "non-manifold edges", "every face twice"} <= names
    assert all(r.passed for r in results), [(r.name, r.failures) for r in results if not r.passed]


def test_the_vertex_check_compares_the_gpu_with_the_cpu_and_can_fail(gl_ctx, monkeypatch):
    """It replaced per-vertex against reference at the vertices: both ran lighting.glsl on the same
    input, so that could not fail. A light uniform that is off by a sign must be caught."""
    import numpy as np
    from scenes import uv_sphere

    import oim.gl.modes as modes
    from oim.core.camera import OrbitCamera
    from oim.core.lighting.light import Lighting
    from oim.core.lighting.precision import PRECISIONS
    from oim.core.unwrap.atlas import prepare_atlas
    from oim.gl.bake import bake_oim_maps
    from oim.gl.scene import SceneRenderer

    model, _ = prepare_atlas(uv_sphere(48, 24))
    scene = SceneRenderer(gl_ctx, model, bake_oim_maps(gl_ctx, model, 128), PRECISIONS["32f"], "bilinear", (192, 192))
    try:
        frame = scene.frame(OrbitCamera(), Lighting((0.3, 0.5, 0.8), ambient=(0.1, 0.1, 0.1)))
        good = stress.CaseResult("geometry", "sphere")
        stress._check_vertices(gl_ctx, scene, frame, good)
        assert good.passed, good.failures
        real = modes.set_light_uniforms

        def flipped(program, frame):
            real(program, frame)
            program["light_directions"].value = [tuple(-np.asarray(d)) for d, _ in frame.all_lights] + [(0.0, 0.0, 0.0)] * 3

        monkeypatch.setattr(modes, "set_light_uniforms", flipped)
        bad = stress.CaseResult("geometry", "sphere")
        stress._check_vertices(gl_ctx, scene, frame, bad)
        assert not bad.passed and "differ" in bad.failures[0]
    finally:
        scene.release()


def test_the_texture_and_ambient_case_holds_8bit_to_the_clamp_first_reference():
    results = {r.name: r for r in stress.run_light_cases(quick=True)}
    case = results["ambient 0.3 and the base-colour texture"]
    assert case.passed and case.worst_lsb["8bit"] <= case.bound_lsb["8bit"]
    assert "against the exact product: up to" in case.note  # the clamp's cost, measured
