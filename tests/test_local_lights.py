"""Local lights as vertex colours (GL-free): the 12 passes' arithmetic against N . w by hand and at
random, the plan's skips, and the interpolation study's limits (a far light is directional; on a
flat triangle the maps buy nothing; renormalising per pixel removes the direction's error)."""

import math

import numpy as np
import pytest

from oim.core.lighting.local_lights import (
    attenuation,
    interpolation_study,
    point_light_vectors,
    signed_parts,
    vertex_light_plan,
    vertex_light_sum,
)
from oim.core.lighting.maps import six_maps

QUAD = (np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float), np.tile([0.0, 0.0, 1.0], (4, 1)), np.array([[0, 1, 2], [0, 2, 3]]))


def test_attenuation_and_vectors_by_hand():
    # 1 / (0.5 + 0.25 x 2 + 0.125 x 4) = 1 / 1.5; from (0, 0, 0) to a light at (0, 2, 0): (0, 1, 0) / 1.5
    assert attenuation(np.array(2.0), (0.5, 0.25, 0.125)) == pytest.approx(1 / 1.5)
    assert point_light_vectors(np.zeros((1, 3)), (0, 2, 0), (0.5, 0.25, 0.125))[0] == pytest.approx([0, 1 / 1.5, 0])


def test_the_twelve_passes_sum_to_n_dot_w_clamped():
    # N = (0.6, 0, -0.8), w = (0.5, -1.5, 0.25): N . w = 0.3 - 0.2 = 0.1; w = (-0.5, 0, 0): -0.3 -> 0
    normal = np.array([[0.6, 0.0, -0.8], [0.6, 0.0, -0.8]])
    weights = np.array([[0.5, -1.5, 0.25], [-0.5, 0.0, 0.0]])
    plan = vertex_light_plan()
    assert len(plan) == 12 and [p.sign for p in plan] == [1] * 6 + [-1] * 6
    assert vertex_light_sum(plan, six_maps(normal), signed_parts(weights)) == pytest.approx([0.1, 0.0])
    rng = np.random.default_rng(3)
    normals = rng.normal(size=(5000, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    w = rng.normal(size=(5000, 3)) * 2
    assert vertex_light_sum(plan, six_maps(normals), signed_parts(w)) == pytest.approx(np.maximum((normals * w).sum(-1), 0), abs=1e-12)


def test_a_vertex_colour_zero_everywhere_gives_no_pass():
    # a light above every vertex (w_z > 0 at all of them, w_x and w_y of both signs): 10 passes
    plan = vertex_light_plan([0.3, 0.2, 0.3, 0.4, 0.9, 0.0])
    assert len(plan) == 10 and all(p.weight_index != 5 for p in plan)
    assert {p.reason for p in plan} >= {"add Nz+ x wz+ (vertex colour)", "subtract Nz- x wz+ (vertex colour)"}


def test_a_far_light_is_a_directional_one_and_a_near_one_is_not():
    from oim.pipeline import prepare_model
    from oim.resources import bundled_model

    model = prepare_model(str(bundled_model("coarse_sphere.obj"))).model
    direction = np.array([0.3, 0.5, 0.8]) / math.sqrt(0.98)
    far = interpolation_study(model.positions, model.normals, model.faces, direction * 1000.0)
    near = interpolation_study(model.positions, model.normals, model.faces, direction * 1.25)
    assert far.oim_max < 0.1 and far.per_vertex_rmse > 5  # per-vertex's own error stays
    assert near.oim_rmse > 3 and near.oim_rmse <= 0.5 * near.per_vertex_rmse  # measured 6.02 against 14.86
    assert near.normalised_rmse < 0.5 * near.oim_rmse  # the direction's part removed


def test_on_a_flat_triangle_the_maps_buy_nothing():
    """N constant: N . interp(w) is interp(N . w), Gouraud's; renormalising per pixel (with the
    attenuation per pixel, as from a texture) is exact there."""
    result = interpolation_study(*QUAD, (0.0, 0.0, 0.5), samples=30)
    assert result.oim_rmse == pytest.approx(result.per_vertex_rmse) and result.oim_max > 100
    assert result.normalised_max < 1e-6
