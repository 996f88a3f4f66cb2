"""oim stress: every case passes on this implementation, and a broken one is caught."""


from app import stress
from app.core.passes import PassOrder, plan_passes


def test_light_cases_all_pass_within_their_bounds():
    results = stress.run_light_cases(quick=True)
    assert results and all(r.passed for r in results), [f for r in results for f in r.failures]
    random_case = next(r for r in results if r.name == "random on the sphere")
    assert 0 < random_case.worst_lsb["8bit"] <= random_case.bound_lsb["8bit"]


def test_a_wrong_pass_order_fails_the_stress_test(monkeypatch):
    monkeypatch.setattr(stress, "plan_passes", lambda *a, **k: plan_passes(*a, **{**k, "order": PassOrder.NAIVE}))
    results = stress.run_light_cases(quick=True)
    assert any(not r.passed for r in results)


def test_geometry_cases_all_pass(gl_ctx):
    results = stress.run_geometry_cases(quick=True)
    names = {r.name for r in results}
    assert {"scaled to 1e-6", "offset by 1e6", "flipped normals", "non-manifold edges", "every face twice"} <= names
    assert all(r.passed for r in results), [(r.name, r.failures) for r in results if not r.passed]
