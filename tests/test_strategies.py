"""Properties of the strategies' CPU models that a broken one would violate.

blend is the emulator; accum's image does not depend on the pass order; multitexture with terms of
one sign is blending; the shader at 32f is the float dot product of the maps; and each strategy
stays within its error bound (docs/strategies.md), worked out per sample, on random normals.
"""

from dataclasses import replace

import numpy as np
import pytest

from oim.core.lighting.draw_kinds import ACCUM_ONE
from oim.core.lighting.emulate import emulate_oim, texels_from_normals
from oim.core.lighting.passes import Blend, PassOrder, plan_lights
from oim.core.lighting.precision import PRECISIONS
from oim.core.lighting.strategies import STRATEGIES
from oim.core.lighting.strategy_models import emulate_strategy, model_draws, rgb_normal_map

EIGHT, HALF, SINGLE = PRECISIONS["8bit"], PRECISIONS["16f"], PRECISIONS["32f"]
LIGHTS = [(0.3, 0.5, 0.8), (1.0, 1.0, 1.0), (-0.7, 0.1, 0.2), (0.05, -0.9, -0.4), (0.0, 0.0, 1.0)]
COLOURS = [((1.0, 1.0, 1.0), (1.0, 1.0, 1.0)), ((1.0, 0.95, 0.8), (0.9, 0.85, 0.75)), ((0.4, 0.7, 1.0), (0.5, 1.0, 0.25))]


def unit(vector) -> np.ndarray:
    vector = np.asarray(vector, dtype=np.float64)
    return vector / np.linalg.norm(vector, axis=-1, keepdims=True)


@pytest.fixture(scope="module")
def normals() -> np.ndarray:
    return unit(np.random.default_rng(7).normal(size=(3000, 3)))


def plan_for(strategy, precision, light, light_colour=(1.0, 1.0, 1.0), material=(1.0, 1.0, 1.0), order=PassOrder.ADDITIVE_FIRST,
             **options):
    return plan_lights([(unit(light), light_colour)], material, order, target_clamps=strategy.plan_scaled(precision),
                       quantised_colour=precision.quantised_colour, **options)


@pytest.mark.parametrize("precision", [EIGHT, HALF, SINGLE], ids=["8bit", "16f", "32f"])
def test_blend_is_the_emulator_for_every_kind_of_plan(normals, precision):
    texels = np.concatenate([texels_from_normals(normals, precision.map_dtype), np.full((3, len(normals)), 0.6)])
    scaled = precision.target.clamps
    plans = [
        plan_lights([(unit((0.3, 0.5, 0.8)), (2.5, 2.0, 1.0))], (0.9, 0.85, 0.75), target_clamps=scaled, ambient=(0.1, 0.2, 0.1)),
        plan_lights([(unit((0.3, 0.5, 0.8)), (1, 1, 1)), (unit((-1, 0.2, 0)), (0.5, 0.5, 1))], target_clamps=scaled, colour_texture=True),
        plan_lights([(unit((0.6, -0.2, 0.3)), (1, 1, 1))], order=PassOrder.NAIVE, target_clamps=scaled, ambient=(0.2,) * 3,
                    ambient_first=True),
    ]
    for plan in plans:
        for rounding in ("toward-zero", "nearest"):
            expected = emulate_oim(plan, texels, precision, half_rounding=rounding)
            assert np.array_equal(emulate_strategy(STRATEGIES["blend"], plan, texels, precision, half_rounding=rounding), expected)


def test_accum_gives_the_same_image_in_either_pass_order(normals):
    texels = texels_from_normals(normals)
    accum = STRATEGIES["accum"]
    for light in LIGHTS:
        for light_colour, material in COLOURS + [((3.0, 2.0, 2.5), (0.9, 0.85, 0.75))]:
            first, naive = (plan_for(accum, EIGHT, light, light_colour, material, order) for order in PassOrder)
            image = emulate_strategy(accum, first, texels, EIGHT)
            assert np.array_equal(image, emulate_strategy(accum, naive, texels, EIGHT))
            # and in any other order of the terms
            shuffled = list(np.random.default_rng(1).permutation(len(first)))
            draws = accum.group_light([first[i] for i in shuffled if first[i].blend is not Blend.SCALE_UP]
                                      + [s for s in first if s.blend is Blend.SCALE_UP])
            assert np.array_equal(list(model_draws(draws, texels, EIGHT))[-1], image)
    # blending does depend on it: subtracting first clamps at 0 early and loses light
    blend = STRATEGIES["blend"]
    first, naive = (plan_for(blend, EIGHT, LIGHTS[0], order=order) for order in PassOrder)
    assert np.abs(emulate_strategy(blend, first, texels, EIGHT) - emulate_strategy(blend, naive, texels, EIGHT)).max() > 50 / 255


@pytest.mark.parametrize("name", ["multitex2", "multitex4"])
def test_multitexture_with_terms_of_one_sign_is_blending(normals, name):
    texels = texels_from_normals(normals)
    blend, multitex = STRATEGIES["blend"], STRATEGIES[name]
    for light in LIGHTS:
        for light_colour, material in COLOURS:
            plan = plan_for(blend, EIGHT, light, light_colour, material)
            additive = [step for step in plan if step.blend is Blend.ADD]
            assert np.array_equal(emulate_strategy(multitex, additive, texels, EIGHT), emulate_oim(additive, texels, EIGHT))
            # at 8 bits each stage adds a whole LSB to a whole LSB, as a blend does, so the full plan
            # (additive draws, then subtractive ones, or the other way) is blending too: only the
            # pass count differs
            for order in PassOrder:
                plan = plan_for(blend, EIGHT, light, light_colour, material, order)
                assert np.array_equal(emulate_strategy(multitex, plan, texels, EIGHT), emulate_oim(plan, texels, EIGHT))


def test_multitexture_at_16f_rounds_fewer_times_than_blending(normals):
    texels = texels_from_normals(normals, HALF.map_dtype)
    plan = plan_for(STRATEGIES["blend"], HALF, LIGHTS[1])
    exact = np.maximum(normals @ unit(LIGHTS[1]), 0)[:, None]
    blend = np.abs(emulate_strategy(STRATEGIES["blend"], plan, texels, HALF) - exact).mean()
    multitex = np.abs(emulate_strategy(STRATEGIES["multitex4"], plan, texels, HALF) - exact).mean()
    assert multitex < blend


def test_the_shader_at_32f_is_the_float_dot_product_of_the_maps(normals):
    texels = texels_from_normals(normals, SINGLE.map_dtype)
    shader = STRATEGIES["shader"]
    for light in LIGHTS:
        for light_colour, material in COLOURS:
            plan = plan_for(shader, SINGLE, light, light_colour, material)
            (draws,), _ = shader.light_draws(plan)
            fragment = list(model_draws(draws, texels, SINGLE))[-1]
            signed = texels[0::2] - texels[1::2]  # Ni = Ni+ - Ni-
            exact = np.maximum(signed.T @ unit(light), 0.0)[:, None] * np.multiply(light_colour, material)
            assert np.abs(fragment - exact).max() <= 1e-6


def _bound_terms(normals, light, colour):
    """n_i, k_i (..., 3 axes, 3 channels) and where the texel a term reads is not 0 (8-bit maps:
    n_i at least half an LSB). A zero texel adds exactly 0, so it has no fragment or colour
    rounding, but the map's rounding still costs n_i k_i < 0.5 k_i: the map's term counts on every axis."""
    n, k = np.abs(normals)[..., None], np.abs(unit(light))[:, None] * np.asarray(colour)
    return n, k, np.round(n * 255) > 0


def accum_bound(normals, light, colour) -> np.ndarray:
    """Per sample and channel, in LSB: the return's rounding, then per axis the map's 0.5 k_i, and
    per axis whose texel is not 0 the colour buffer's 0.5 w_i (its colour / w rounded, times n_i;
    its fragment rounded), the product of those roundings and the accumulation's half step."""
    n, k, texel = _bound_terms(normals, light, colour)
    w = k.max(-1, keepdims=True)
    per_axis = 0.5 * w * (1 + n) + 0.25 / 255 * w + 0.5 * 255 / ACCUM_ONE
    return 0.5 + (0.5 * k + per_axis * texel).sum(-2)


def blend_bound(normals, light, colour) -> np.ndarray:
    """docs/precision.md: per axis the map's 0.5 k_i, and where the texel is not 0 0.5 (the
    fragment) + 0.5 n_i (the colour) + 0.25/255."""
    n, k, texel = _bound_terms(normals, light, colour)
    return (0.5 * k + (0.5 + 0.5 * n + 0.25 / 255) * texel).sum(-2)


def shader_bound(normals, light, colour) -> np.ndarray:
    """One rounding of the float sum, then per axis the map's 0.5 k_i, and the colour's 0.5 n_i
    where the texel is not 0."""
    n, k, texel = _bound_terms(normals, light, colour)
    return 0.5 + (0.5 * k + (0.5 * n + 0.25 / 255) * texel).sum(-2)


def dot3_bound(normals, light, colour) -> np.ndarray:
    """(|N|1 + |L|1) for the 8-bit map and light (1/255 each in N and L), 3/255 for their product,
    0.5 for the stored dot, 0.5 D for Cl Cd in 8 bits, 0.5 for the fragment."""
    c = np.minimum(np.asarray(colour), 1.0)
    dot = np.maximum(normals @ unit(light), 0.0)[:, None]
    l1 = np.abs(normals).sum(-1)[:, None] + np.abs(unit(light)).sum()
    return (l1 + 3 / 255 + 0.5) * c + 0.5 * dot + 0.5


BOUNDS = {"blend": blend_bound, "multitex2": blend_bound, "multitex4": blend_bound, "accum": accum_bound,
          "shader": shader_bound, "dot3": dot3_bound}


@pytest.mark.parametrize("name", list(STRATEGIES))
def test_each_strategy_stays_within_its_8bit_error_bound(normals, name):
    strategy = STRATEGIES[name]
    texels, rgb = texels_from_normals(normals), rgb_normal_map(normals)
    worst = 0.0
    for light in LIGHTS:
        for light_colour, material in COLOURS:
            colour = np.multiply(light_colour, material)
            exact = np.maximum(normals @ unit(light), 0.0)[:, None] * colour
            image = emulate_strategy(strategy, plan_for(strategy, EIGHT, light, light_colour, material), texels, EIGHT, normal_texels=rgb)
            error = np.abs(image - exact) * 255
            bound = BOUNDS[name](normals, light, colour)
            assert (error <= bound + 1e-9).all(), (light, colour, error.max(), bound[error > bound])
            worst = max(worst, float((error / bound).max()))
    assert worst > 0.3  # the bound is not so loose that anything passes


def test_a_texel_that_rounds_to_0_still_costs_the_maps_half_lsb_in_the_shaders_bound():
    """N_x = -0.0009 is 0.23 LSB in Nx-: its texel is 0, the sum misses 0.9686 x 0.8922 x 0.23 LSB of
    it. Error 1.41 LSB; summed over the non-zero texels alone the bound was 1.30, with the map's
    0.5 k_i on every axis it is 1.73."""
    normal = np.array([[-0.00090219, -0.86794569, 0.4966583]])
    light, red = (0.96863617, 0.00647694, 0.24839893), 0.89220749
    texels = texels_from_normals(normal)
    assert texels[1, 0] == 0 and texels[0, 0] == 0  # Nx- rounds to 0 (and Nx+ is 0)
    shader = STRATEGIES["shader"]
    image = emulate_strategy(shader, plan_for(shader, EIGHT, light, (red, red, red)), texels, EIGHT)
    exact = max(0.0, float(normal[0] @ unit(light))) * red
    error = abs(image[0, 0] - exact) * 255
    n, k = np.abs(normal[0]), np.abs(unit(light)) * red
    nonzero = np.round(n * 255) > 0
    assert error == pytest.approx(1.41, abs=0.005)
    assert error > 0.5 + (0.5 * n * nonzero + 0.5 * k * nonzero).sum() + 0.01  # the old bound (1.30): broken
    assert (error <= shader_bound(normal, light, (red, red, red))[0]).all()  # 1.73
    assert shader_bound(normal, light, (red, red, red))[0, 0] == pytest.approx(1.73, abs=0.005)


def test_at_32f_every_strategy_is_within_half_an_lsb_and_its_accumulation(normals):
    texels, rgb = texels_from_normals(normals, SINGLE.map_dtype), rgb_normal_map(normals, SINGLE.map_dtype)
    for name, strategy in STRATEGIES.items():
        for light in LIGHTS:
            exact = np.maximum(normals @ unit(light), 0.0)[:, None]
            image = emulate_strategy(strategy, plan_for(strategy, SINGLE, light), texels, SINGLE, normal_texels=rgb)
            slack = 3 * 0.5 * 255 / ACCUM_ONE if name == "accum" else 1e-4
            assert np.abs(image - exact).max() * 255 <= 0.5 + slack, name


def test_a_plan_that_scales_the_light_keeps_accum_in_its_range_and_is_scaled_back_up(normals):
    texels = texels_from_normals(normals)
    accum = STRATEGIES["accum"]
    plan = plan_for(accum, SINGLE, LIGHTS[0], (2.0, 2.0, 2.0))  # scaled even at 32f: the accumulation holds [-1, 1]
    assert any(step.blend is Blend.SCALE_UP for step in plan) and accum.plan_scaled(SINGLE)
    (draws,), _ = accum.light_draws(plan)
    states = list(model_draws(draws, texels, SINGLE))
    # within [-1, 1] up to the 8-bit maps' rounding (a texel of 255 where n_i is 0.998): 1.00027 here,
    # 9 steps a real 16-bit buffer would saturate, while the models (and an RGBA32F target) carry them
    assert all(np.abs(state).max() <= 1.0 + 0.5 / 255 * np.sqrt(3) for state in states[:-1])
    exact = np.minimum(np.maximum(normals @ unit(LIGHTS[0]), 0.0) * 2.0, 1.0)[:, None]
    assert np.abs(emulate_strategy(accum, plan, texels, SINGLE) - exact).max() * 255 <= 2 * (1.5 + np.sqrt(3))
    assert not STRATEGIES["shader"].plan_scaled(SINGLE) and STRATEGIES["shader"].plan_scaled(EIGHT)
    # a scaled plan with a colour of exactly zero still accumulates (nothing) and returns
    dark = [replace(step, colour=(0.0, 0.0, 0.0)) if step.blend is not Blend.SCALE_UP else step for step in plan]
    assert (emulate_strategy(accum, dark, texels, EIGHT) == 0).all()
