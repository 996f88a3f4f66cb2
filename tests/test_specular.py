"""Specular from the same six maps: the plan, the squaring arithmetic by hand, every strategy's CPU
model against the float Blinn-Phong reference, the precision bound, the self-shadowing bound."""

import math

import numpy as np
import pytest

from oim.core.lighting.draw_kinds import DrawKind
from oim.core.lighting.emulate import accumulate_passes, emulate_oim, texels_from_normals
from oim.core.lighting.passes import SPECULAR, Blend, drawn_passes, plan_lights, plan_specular
from oim.core.lighting.precision import PRECISIONS
from oim.core.lighting.specular import (
    Specular,
    blinn_phong,
    half_vector,
    precision_bound_lsb,
    self_shadow_bound,
    shininess_error,
    squarings,
)
from oim.core.lighting.strategies import STRATEGIES
from oim.core.lighting.strategy_models import emulate_strategy, rgb_normal_map
from oim.errors import OimError

EIGHT, HALF, SINGLE = PRECISIONS["8bit"], PRECISIONS["16f"], PRECISIONS["32f"]
LIGHT = tuple(np.array([0.3, 0.5, 0.8]) / np.linalg.norm([0.3, 0.5, 0.8]))
VIEWER = tuple(np.array([0.0, 0.2, 1.0]) / np.linalg.norm([0.0, 0.2, 1.0]))
MATERIAL = (0.9, 0.85, 0.75)


def unit_normals(count: int, seed: int = 1) -> np.ndarray:
    normals = np.random.default_rng(seed).normal(size=(count, 3))
    return normals / np.linalg.norm(normals, axis=1, keepdims=True)


def test_shininess_must_be_a_power_of_two_up_to_128():
    assert [squarings(n) for n in (1, 2, 32, 128)] == [0, 1, 5, 7]
    for bad in (0, 3, 48, 256):
        assert "power of two from 1 to 128" in shininess_error(bad)
        with pytest.raises(OimError, match="squaring"):
            Specular((0.5,) * 3, bad)


def test_half_vector_is_the_unit_bisector():
    assert half_vector((1, 0, 0), (0, 1, 0)) == pytest.approx((math.sqrt(0.5), math.sqrt(0.5), 0.0))
    assert half_vector((0, 0, 1), (0, 0, -1)) == (0.0, 0.0, 0.0)


def test_the_plan_is_nh_passes_then_one_square_a_doubling_then_cl_cs():
    steps = plan_specular((0.6, 0.0, -0.8), (1.0, 1.0, 1.0), (0.5, 0.25, 0.0), 8)
    drawn = [(s.map_name, s.blend) for s in drawn_passes(steps)]
    assert drawn == [("Nx+", Blend.ADD), ("Nz-", Blend.ADD), ("Nx-", Blend.REVERSE_SUBTRACT), ("Nz+", Blend.REVERSE_SUBTRACT),
                     ("square", Blend.SQUARE), ("square", Blend.SQUARE), ("square", Blend.SQUARE), ("Cl Cs", Blend.TINT)]
    assert all(s.light == SPECULAR for s in steps)
    assert steps[0].colour == pytest.approx((0.6,) * 3) and steps[-1].colour == (0.5, 0.25, 0.0)
    # a float target clamps N.H at 0 before squaring: (-x)^2 would light the side facing away
    assert [s.blend for s in plan_specular((0, 0, 1), (1,) * 3, (1,) * 3, 2, target_clamps=False)][-3:] == \
        [Blend.CLAMP, Blend.SQUARE, Blend.TINT]


def test_off_changes_no_plan():
    lights = [(LIGHT, (1.0, 1.0, 1.0))]
    assert plan_lights(lights, MATERIAL) == plan_lights(lights, MATERIAL, specular=Specular((0.0,) * 3, 32),
                                                       half_vectors=[VIEWER])


def lsb(states) -> list:
    return [int(round(float(np.asarray(state).reshape(-1)[0]) * 255)) for state in states]


def test_8bit_squarings_by_hand():
    # N.H = 0.9 on Nz+: round(229.5) = 230 (half to even); then round(d d / 255):
    # 230^2/255 = 207.45 -> 207, 207^2/255 = 168.04 -> 168, 168^2/255 = 110.68 -> 111,
    # 111^2/255 = 48.32 -> 48, 48^2/255 = 9.04 -> 9; times Cs 0.5 (128/255): 9 x 128 / 255 = 4.52 -> 5.
    # (The second state is the subtraction of Nz-, which reads 0 here.)
    texels = np.zeros((6, 1))
    texels[4] = 0.9
    steps = plan_specular((0.0, 0.0, 1.0), (1.0,) * 3, (0.5,) * 3, 32)
    assert lsb(accumulate_passes(steps, texels, EIGHT)) == [230, 230, 207, 168, 111, 48, 9, 5]
    # the true 0.9^32 x 0.5 is 4.4 LSB; the 8-bit map's 230/255 alone makes it 4.7: the map's error x 32


def test_8bit_nh_clamps_at_zero_and_the_highlight_adds_to_the_diffuse_sum():
    # N = +z, L = +z, Cd 0.2: diffuse round(0.2 x 255) = 51; H = +z: N.H = 255, squares stay 255,
    # times 0.5: 128; the sum 179. A second pixel with N = -z: diffuse 0, N.H = 0 - 255 -> 0, 0.
    normals = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]])
    plan = plan_lights([((0.0, 0.0, 1.0), (1.0,) * 3)], (0.2,) * 3, specular=Specular((0.5,) * 3, 4),
                       half_vectors=[(0.0, 0.0, 1.0)])
    image = emulate_oim(plan, texels_from_normals(normals), EIGHT)
    assert (np.round(image[:, 0] * 255)).tolist() == [179, 0]


def test_16f_and_32f_squarings_store_the_product():
    texels = np.zeros((6, 1))
    texels[4] = 0.5
    steps = plan_specular((0.0, 0.0, 1.0), (1.0,) * 3, (1.0,) * 3, 4, target_clamps=False)
    single = [float(np.asarray(s).reshape(-1)[0]) for s in accumulate_passes(steps, texels, SINGLE)]
    assert single == [0.5, 0.5, 0.5, 0.25, 0.0625, 0.0625]  # N.H (+ Nz+, - Nz-), clamp, square, square, times 1
    texels[4], texels[5] = 0.0, 0.5  # N.H = -0.5: the clamp makes it 0, so squaring cannot light it
    assert [float(np.asarray(s).reshape(-1)[0]) for s in accumulate_passes(steps, texels, SINGLE)][-1] == 0.0


@pytest.mark.parametrize("precision", ["8bit", "16f", "32f"])
@pytest.mark.parametrize("strategy", sorted(STRATEGIES))
@pytest.mark.parametrize("shininess", [1, 8, 32, 128])
def test_every_strategy_within_the_bound_of_the_float_reference(precision, strategy, shininess):
    """Each strategy's CPU model on 8-bit / float maps of random normals against Blinn-Phong in float64."""
    model, chosen = PRECISIONS[precision], STRATEGIES[strategy]
    normals = unit_normals(6000, seed=shininess)
    specular = Specular((0.5, 0.5, 0.5), shininess)
    plan = plan_lights([(LIGHT, (1.0, 1.0, 1.0))], MATERIAL, target_clamps=chosen.plan_scaled(model),
                       quantised_colour=model.quantised_colour, specular=specular, half_vectors=[half_vector(LIGHT, VIEWER)])
    image = emulate_strategy(chosen, plan, texels_from_normals(normals, model.map_dtype), model,
                             normal_texels=rgb_normal_map(normals, model.map_dtype))
    reference = np.clip(blinn_phong(normals, [(LIGHT, (1.0, 1.0, 1.0))], MATERIAL, VIEWER, specular), 0, 1)
    error = np.abs(image - reference) * 255
    diffuse_bound = 1.5 + 0.5 * math.sqrt(3) + 0.5 * math.sqrt(3) if precision == "8bit" else 2.5
    assert error.max() <= precision_bound_lsb(precision, shininess, 0.5) + diffuse_bound
    # and not trivially: the highlight is there (a model without it is off by up to 127 LSB)
    assert (reference * 255 - np.clip(blinn_phong(normals, [(LIGHT, (1, 1, 1))], MATERIAL, VIEWER, Specular()), 0, 1) * 255).max() > 60


def test_the_shader_draws_a_highlight_in_one_pass_in_float():
    plan = plan_lights([(LIGHT, (1.0, 1.0, 1.0))], MATERIAL, target_clamps=False, quantised_colour=True,
                       specular=Specular((0.5,) * 3, 32), half_vectors=[half_vector(LIGHT, VIEWER)])
    lights, _ = STRATEGIES["shader"].light_draws(plan)
    assert [[d.kind for d in draws] for draws in lights] == [[DrawKind.SHADER], [DrawKind.HIGHLIGHT]]
    assert lights[1][0].value == 32.0 and lights[1][0].colour == (0.5, 0.5, 0.5)


def test_8bit_errors_grow_with_n_and_the_squaring_passes_add_to_them():
    """At 8 bits N.H's error (the maps' 1/510 per component and the passes' roundings) is multiplied
    by up to n at the highlight; the multipass squarings round at 8 bits each, so their highlight's
    max error is well above the one-pass shader's (which squares in float, from the same maps)."""
    normals = unit_normals(40000)
    half = half_vector(LIGHT, VIEWER)
    highlight = (normals @ np.asarray(half)) > 0.9
    largest = {}
    for shininess in (8, 32, 128):
        specular = Specular((0.5,) * 3, shininess)
        reference = np.clip(blinn_phong(normals, [(LIGHT, (1, 1, 1))], MATERIAL, VIEWER, specular), 0, 1)
        plan = plan_lights([(LIGHT, (1, 1, 1))], MATERIAL, quantised_colour=True, specular=specular, half_vectors=[half])
        for name in ("blend", "shader"):
            image = emulate_strategy(STRATEGIES[name], plan, texels_from_normals(normals), EIGHT)
            largest[name, shininess] = float((np.abs(image - reference) * 255)[highlight].max())
    for name in ("blend", "shader"):  # measured: blend 7.3, 18.3, 43.4; shader 5.0, 10.5, 27.0 LSB
        assert largest[name, 8] < largest[name, 32] < largest[name, 128]
    assert all(largest["blend", n] > 1.3 * largest["shader", n] for n in (8, 32, 128))


def test_self_shadow_bound_is_reached_and_not_passed():
    normals = unit_normals(200000, seed=7)
    for light in ((0.0, 0.0, 1.0), tuple(np.array([0.0, 0.9, -0.44]) / np.linalg.norm([0.0, 0.9, -0.44]))):
        half = np.asarray(half_vector(light, VIEWER))
        behind = normals[normals @ np.asarray(light) <= 0]
        largest = float((np.maximum(behind @ half, 0) ** 8).max())
        bound = self_shadow_bound(light, VIEWER, 8)
        assert largest <= bound + 1e-12 and largest >= 0.9 * bound
