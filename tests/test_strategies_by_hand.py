"""Each strategy's draws and arithmetic against values worked out by hand.

How a plan's steps are grouped into draws, and what each draw computes: the texture combiner's
8-bit stages, the 16-bit accumulation buffer and its GL_RETURN, DOT3 on the (N + 1) / 2 map, the
one float sum of the shader. The numbers in the comments are the arithmetic, in 8-bit LSB
(k/255) unless said otherwise; pixels are chosen so that a rounding, a clamp or a sign shows.
"""

import numpy as np
import pytest

from oim.core.lighting.draw_kinds import ACCUM_ONE, Draw, DrawKind
from oim.core.lighting.passes import GLOBAL, Blend, PassOrder, PassStep, plan_lights, plan_passes
from oim.core.lighting.precision import PRECISIONS
from oim.core.lighting.strategies import STRATEGIES, combined
from oim.core.lighting.strategy_models import emulate_strategy, model_draws, rgb_normal_map

EIGHT, HALF, SINGLE = PRECISIONS["8bit"], PRECISIONS["16f"], PRECISIONS["32f"]
WHITE = (1.0, 1.0, 1.0)


def step(blend: Blend, map_index: int | None, colour=WHITE, light: int = 0) -> PassStep:
    return PassStep(map_index, tuple(colour), blend, "by hand", "", light)


def texels(*maps, pixels: int = 1) -> np.ndarray:
    """(6, P) map values, 0 where not given (maps: (index, values) pairs)."""
    values = np.zeros((6, pixels))
    for index, row in maps:
        values[index] = row
    return values


def lsb(state) -> list:
    return np.round(np.asarray(state) * 255).astype(int).tolist()


def kinds(draws) -> list[str]:
    return [f"{draw.kind.value}{len(draw.steps)}" for draw in draws]


# --- grouping -------------------------------------------------------------------------------------

def test_the_draws_of_a_light_with_three_components():
    plan = plan_passes((0.36, 0.48, 0.8))  # additive Nx+ Ny+ Nz+, then subtractive Nx- Ny- Nz-
    draws = {name: strategy.light_draws(plan)[0][0] for name, strategy in STRATEGIES.items()}
    assert kinds(draws["blend"]) == ["blend1"] * 6
    assert kinds(draws["accum"]) == ["accumulate1"] * 6 + ["return0"]
    assert kinds(draws["multitex2"]) == ["combine2", "combine1", "combine2", "combine1"]
    assert kinds(draws["multitex4"]) == ["combine3", "combine3"]
    assert kinds(draws["dot3"]) == ["dot36"] and kinds(draws["shader"]) == ["shader6"]
    assert {name: strategy.draw_count(plan) for name, strategy in STRATEGIES.items()} == {
        "blend": 6, "accum": 7, "multitex2": 4, "multitex4": 2, "dot3": 1, "shader": 1}
    # signs never mix inside a draw: the first two draws add x, y then z, the last two subtract them
    assert [(draw.sign, [s.map_name for s in draw.steps]) for draw in draws["multitex2"]] == [
        (1, ["Nx+", "Ny+"]), (1, ["Nz+"]), (-1, ["Nx-", "Ny-"]), (-1, ["Nz-"])]


def test_subtractive_first_is_grouped_in_its_own_order_and_accum_takes_w_and_the_colour_over_w():
    plan = plan_passes((0.6, 0.0, -0.8), (1.0, 1.0, 1.0), (1.0, 0.5, 0.25), PassOrder.NAIVE)
    # L = (0.6, 0, -0.8): subtract Nx- then Nz+, add Nx+ then Nz-
    assert [(d.sign, [s.map_name for s in d.steps]) for d in STRATEGIES["multitex2"].light_draws(plan)[0][0]] == [
        (-1, ["Nx-", "Nz+"]), (1, ["Nx+", "Nz-"])]
    accum = STRATEGIES["accum"].light_draws(plan)[0][0]
    # the colour |Li| Cl Cd = 0.6 x (1, 0.5, 0.25): w = 0.6, the colour buffer draws (1, 0.5, 0.25)
    assert [(d.sign, round(d.value, 12)) for d in accum[:4]] == [(-1, 0.6), (-1, 0.8), (1, 0.6), (1, 0.8)]
    assert all(np.allclose(d.colour, (1.0, 0.5, 0.25)) for d in accum[:4]) and accum[-1].kind is DrawKind.RETURN


def test_scale_up_passes_stay_blends_except_in_accum_where_they_are_the_returns_gain():
    plan = plan_passes((0.36, 0.48, 0.8), (2.5, 2.5, 2.5))  # peak 2.5: scaled by 0.4, then x2 and x1.25
    scale_ups = [s for s in plan if s.blend is Blend.SCALE_UP]
    assert len(scale_ups) == 2
    counts = {name: strategy.draw_count(plan) for name, strategy in STRATEGIES.items()}
    assert counts == {"blend": 8, "accum": 7, "multitex2": 6, "multitex4": 4, "dot3": 3, "shader": 3}
    (accum,), _ = STRATEGIES["accum"].light_draws(plan)
    assert accum[-1].kind is DrawKind.RETURN and accum[-1].value == pytest.approx(2.5)
    (dot3,), _ = STRATEGIES["dot3"].light_draws(plan)
    assert kinds(dot3) == ["dot36", "blend1", "blend1"]


def test_several_lights_and_the_global_steps():
    plan = plan_lights([((0.6, 0.0, 0.8), WHITE), ((0.0, -1.0, 0.0), WHITE)], ambient=(0.1, 0.1, 0.1))
    lights, tail = STRATEGIES["shader"].light_draws(plan)
    assert [kinds(draws) for draws in lights] == [["shader4"], ["shader2"]] and kinds(tail) == ["blend1"]
    lights, tail = STRATEGIES["accum"].light_draws(plan)
    assert [kinds(draws) for draws in lights] == [["accumulate1"] * 4 + ["return0"], ["accumulate1"] * 2 + ["return0"]]
    assert STRATEGIES["multitex4"].draw_count(plan) == 2 + 2 + 1


def test_an_ambient_inside_the_light_is_accumulated_in_accum_and_blended_before_the_others():
    plan = plan_lights([((0.6, 0.0, 0.8), WHITE)], ambient=(0.2, 0.2, 0.2), ambient_first=True)
    assert plan[0].map_index is None and plan[0].light == 0
    assert kinds(STRATEGIES["accum"].light_draws(plan)[0][0]) == ["accumulate1"] * 5 + ["return0"]
    assert kinds(STRATEGIES["shader"].light_draws(plan)[0][0]) == ["blend1", "shader4"]
    assert kinds(STRATEGIES["multitex2"].light_draws(plan)[0][0]) == ["blend1", "combine2", "combine2"]
    with pytest.raises(ValueError, match="texture units"):
        combined(5)


def test_dot3_recovers_the_light_from_the_terms_and_takes_its_colour_from_the_plan():
    plan = plan_passes((0.6, 0.0, -0.8), (1.0, 1.0, 1.0), (0.9, 0.85, 0.75))
    (draws,), _ = STRATEGIES["dot3"].light_draws(plan)
    # each channel's weights are L x Cd_channel: the brightest's direction is L; Cl Cd is the plan's, exactly
    assert np.allclose(draws[0].light, (0.6, 0.0, -0.8)) and draws[0].colour == (0.9, 0.85, 0.75)
    scaled = plan_passes((0.6, 0.0, -0.8), (2.0, 2.0, 2.0), (0.9, 0.85, 0.75))  # scaled by 1/1.8 against saturation
    (draws,), _ = STRATEGIES["dot3"].light_draws(scaled)
    assert draws[0].colour == pytest.approx((1.0, 0.85 / 0.9, 0.75 / 0.9), abs=1e-15)
    with pytest.raises(ValueError, match="light_colour"):
        STRATEGIES["dot3"].light_draws([step(Blend.ADD, 0)])  # a term made without its light's Cl Cd


@pytest.mark.parametrize("light", [(-0.7, 0.4, -0.7), (-0.7, 0.5, -0.6), (0.3, 0.5, 0.8), (1.0, 1.0, 1.0)])
def test_dot3s_stage_colour_of_0_9_is_230_for_every_light(light):
    """0.9 x 255 = 229.5, a tie that rounds to even: 230; the default material (0.9, 0.7, 0.5).
    Recovered from the terms as a length, Cl Cd was 0.8999999999999999 for the first two lights
    (normalised; and for 282 of 2,000 random ones), and the stage took 229."""
    from oim.core.lighting.draw_kinds import dot3_colour

    direction = np.asarray(light) / np.linalg.norm(light)
    (draws,), _ = STRATEGIES["dot3"].light_draws(plan_passes(tuple(direction), (1.0, 1.0, 1.0), (0.9, 0.7, 0.5)))
    assert draws[0].colour == (0.9, 0.7, 0.5)
    assert [round(c * 255) for c in dot3_colour(draws[0], EIGHT)] == [230, 178, 128]  # 178.5 and 127.5: ties to even


# --- multitexture ---------------------------------------------------------------------------------

def test_8bit_combiner_stages_round_and_clamp_after_each_unit():
    # Colour 0.5 is glColor 128 (127.5 rounds to even), 0.25 is 64. Pixel 0: Nx+ 200, Ny+ 150.
    # Stage 0: 200 x 128 / 255 = 100.39 -> 100; stage 1: 100 + 150 x 64 / 255 = 100 + 37.65 = 137.65 -> 138.
    # Pixel 1: Nx+ 255, Ny+ 150: stage 0 = 128, stage 1 = 128 + 37.65 = 165.65 -> 166.
    maps = texels((0, [200 / 255, 1.0]), (2, [150 / 255, 150 / 255]), pixels=2)
    add = Draw(DrawKind.COMBINE, (step(Blend.ADD, 0, (0.5,) * 3), step(Blend.ADD, 2, (0.25,) * 3)), sign=1)
    assert lsb(list(model_draws([add], maps, EIGHT))[-1]) == [[138] * 3, [166] * 3]
    # the same pair subtracted from framebuffers of 200 and 150: 200 - 138 = 62, 150 - 166 -> 0
    subtract = Draw(DrawKind.COMBINE, add.steps, sign=-1)
    initial = np.array([[200] * 3, [150] * 3]) / 255
    assert lsb(list(model_draws([subtract], maps, EIGHT, initial=initial))[-1]) == [[62] * 3, [0] * 3]
    # colour 1 on unit 0: pixel 1's stage 0 is 255 and stage 1, 255 + 37.65, is clamped to 255 inside
    # the draw; added to 100 the framebuffer clamps again: 255
    colour_one = Draw(DrawKind.COMBINE, (step(Blend.ADD, 0, WHITE), step(Blend.ADD, 2, (0.25,) * 3)), sign=1)
    assert lsb(list(model_draws([colour_one], maps, EIGHT, initial=np.full((2, 3), 100 / 255)))[-1])[1] == [255] * 3
    # each stage rounds on its own: texel 0.5 times colour 1/255 (a float32 uniform, a hair above) is
    # 0.50000003 LSB: stage 0 = 1, stage 1 = round(1.50000003) = 2, where one rounding of the sum
    # (1.00000006) would give 1
    tiny = Draw(DrawKind.COMBINE, (step(Blend.ADD, 0, (1 / 255,) * 3), step(Blend.ADD, 2, (1 / 255,) * 3)), sign=1)
    assert lsb(list(model_draws([tiny], texels((0, [0.5]), (2, [0.5])), EIGHT))[-1]) == [[2] * 3]


def test_float_combiner_stages_are_one_unclamped_sum():
    # 32f: 0.75 x 1 + 0.5 x 1 = 1.25 (a float target holds it); then subtract 0.5 x 1.5 = 0.75: 0.5
    maps = texels((0, [0.75]), (2, [0.5]))
    add = Draw(DrawKind.COMBINE, (step(Blend.ADD, 0), step(Blend.ADD, 2)), sign=1)
    subtract = Draw(DrawKind.COMBINE, (step(Blend.REVERSE_SUBTRACT, 2, (1.5,) * 3),), sign=-1)
    assert [s.reshape(3).tolist() for s in model_draws([add, subtract], maps, SINGLE)] == [[1.25] * 3, [0.5] * 3]
    # 16f rounds the sum once: 0.7 + 0.7 = 1.4 -> half toward zero 1.3994140625 (steps of 2^-10 above 1)
    maps = texels((0, [0.7]), (2, [0.7]))
    assert list(model_draws([add], maps, HALF))[0].reshape(3).tolist() == [1.3994140625] * 3


# --- accumulation buffer --------------------------------------------------------------------------

def test_accum_adds_w_times_the_colour_buffer_in_16_bit_steps_in_any_order():
    # L = (0.6, 0, 0.8)-like terms, white: add Nx+ with w = 0.6, subtract Nz+ with w = 0.8; the colour
    # buffer holds the map itself (colour / w = 1). Nx+ = 204/255 = 0.8, Nz+ = 51/255 = 0.2.
    # ACCUM: 0.8 x 0.6 x 32767 = 15728.16 -> 15728; 0.2 x 0.8 x 32767 = 5242.72 -> 5243.
    # A = 15728 - 5243 = 10485; RETURN: 10485 / 32767 x 255 = 81.597 -> 82 (exact: 0.32 x 255 = 81.6).
    maps = texels((0, [204 / 255]), (4, [51 / 255]))
    plan = [step(Blend.ADD, 0, (0.6,) * 3), step(Blend.REVERSE_SUBTRACT, 4, (0.8,) * 3)]
    draws = STRATEGIES["accum"].group_light(plan)
    states = list(model_draws(draws, maps, EIGHT))
    assert [np.round(s * ACCUM_ONE).astype(int).tolist() for s in states[:2]] == [[[15728] * 3], [[10485] * 3]]
    assert lsb(states[-1]) == [[82] * 3]
    # blend rounds each pass to 8 bits: 204 x 153 / 255 = 122.4 -> 122, 51 x 204 / 255 = 40.8 -> 41: 81
    assert lsb(emulate_strategy(STRATEGIES["blend"], plan, maps, EIGHT)) == [[81] * 3]
    # subtracting first: blend clamps 0 - 41 at 0 and ends at 122; the accumulation holds -5243: 82
    reversed_plan = plan[::-1]
    assert lsb(emulate_strategy(STRATEGIES["blend"], reversed_plan, maps, EIGHT)) == [[122] * 3]
    assert lsb(emulate_strategy(STRATEGIES["accum"], reversed_plan, maps, EIGHT)) == [[82] * 3]


def test_accum_colour_buffer_rounds_a_coloured_term_and_return_multiplies_and_clamps():
    # colour (0.6, 0.3, 0): w = 0.6, colour / w = (1, 0.5, 0), as glColor (255, 128, 0). Nx+ = 204:
    # the colour buffer holds (204, 204 x 128 / 255 = 102.4 -> 102, 0); ACCUM: 204/255 x 0.6 x 32767 =
    # 15728.16 -> 15728, 102/255 x 0.6 x 32767 = 7864.08 -> 7864, 0.
    maps = texels((0, [204 / 255]))
    draws = STRATEGIES["accum"].group_light([step(Blend.ADD, 0, (0.6, 0.3, 0.0))])
    assert np.round(list(model_draws(draws, maps, EIGHT))[0] * ACCUM_ONE).astype(int).tolist() == [[15728, 7864, 0]]
    # RETURN with gain 2 (a x2 scale-up): 2 x 15728 / 32767 = 0.96 -> 244.8 -> 245; 2 x 7864 / 32767 x 255 = 122.4 -> 122
    doubled = STRATEGIES["accum"].group_light([step(Blend.ADD, 0, (0.6, 0.3, 0.0)), step(Blend.SCALE_UP, None)])
    assert doubled[-1].value == 2.0 and lsb(list(model_draws(doubled, maps, EIGHT))[-1]) == [[245, 122, 0]]
    # RETURN clamps to [0, 1] at 8 bits: three such terms hold 3 x 15728 = 47184 steps, 1.44: 255
    triple = STRATEGIES["accum"].group_light([step(Blend.ADD, 0, (0.6,) * 3)] * 3)
    assert lsb(list(model_draws(triple, maps, EIGHT))[-1]) == [[255] * 3]
    # a float target keeps the 1.44 (the final resolve clamps it) but still clamps the light at 0
    assert list(model_draws(triple, maps, SINGLE))[-1].reshape(3) == pytest.approx([3 * 15728 / 32767] * 3, abs=1e-6)
    negative = STRATEGIES["accum"].group_light([step(Blend.REVERSE_SUBTRACT, 0, (0.6,) * 3)])
    assert list(model_draws(negative, maps, SINGLE))[-1].reshape(3).tolist() == [0.0] * 3


# --- DOT3 -----------------------------------------------------------------------------------------

def test_the_rgb_normal_map_by_hand():
    # N = (0.6, 0, -0.8): (N + 1) / 2 = (0.8, 0.5, 0.1): 204 and 127.5 -> 128 (to even); 0.1 is
    # (1 - 0.8) / 2 = 0.09999999999999998 in floating point, 25.499999 -> 25, not a tie
    assert lsb(rgb_normal_map(np.array([0.6, 0.0, -0.8]))) == [204, 128, 25]
    assert rgb_normal_map(np.array([0.6, 0.0, -0.8]), "f4").tolist() == [float(np.float32(0.8)), 0.5, float(np.float32(0.1))]
    assert rgb_normal_map(np.zeros((2, 5, 3))).shape == (3, 2, 5)


def test_dot3_is_four_times_the_biased_products_clamped_and_stored_in_8_bits():
    # N = (0.6, 0, 0.8): map (204, 128, 230) (229.5 rounds to even: 230). L = (0, 0, 1) as a colour:
    # (127.5 -> 128, 128, 255). 4 (a/255 - .5)(b/255 - .5) = (2a - 255)(2b - 255) / 255^2, so in LSB
    # (153 x 1 + 1 x 1 + 205 x 255) / 255 = 52429 / 255 = 205.60 -> 206 (exact N.L: 0.8, 204).
    normal = rgb_normal_map(np.array([[0.6, 0.0, 0.8], [0.6, 0.0, -0.8]]))
    plan = plan_passes((0.0, 0.0, 1.0))
    assert lsb(emulate_strategy(STRATEGIES["dot3"], plan, texels(pixels=2), EIGHT, normal_texels=normal)) == [[206] * 3, [0] * 3]
    # (the second pixel, N.L = -0.8: (153 + 1 - 52275) / 255 < 0, clamped to 0)
    # times Cl Cd = 0.5, glColor 128: 206 x 128 / 255 = 103.40 -> 103
    half = plan_passes((0.0, 0.0, 1.0), (0.5, 0.5, 0.5))
    assert lsb(emulate_strategy(STRATEGIES["dot3"], half, texels(pixels=2), EIGHT, normal_texels=normal))[0] == [103] * 3
    # at 32f the float map and the float light give N.L itself: 0.8 -> 204
    exact = rgb_normal_map(np.array([[0.6, 0.0, 0.8]]), "f4")
    assert lsb(emulate_strategy(STRATEGIES["dot3"], plan_passes((0.0, 0.0, 1.0)), texels(), SINGLE, normal_texels=exact)) == [[204] * 3]
    with pytest.raises(ValueError, match="normal_texels"):
        emulate_strategy(STRATEGIES["dot3"], plan, texels(), EIGHT)


def test_dot3_of_a_dark_light_a_light_of_one_term_and_a_full_dot():
    """A light of colour 0: one DOT3 draw of colour 0 (and its terms). A light on z whose Nz- is
    empty draws one term: its colour is that term's Cl Cd. N = L = (0, 0, 1): the dot is 1 (255,
    128 x 128 twice adds 4 x (0.5/255)^2, nothing at 8 bits), times glColor 230 (0.9): 230."""
    (dark,), _ = STRATEGIES["dot3"].light_draws(plan_passes((0.0, 0.0, 1.0), (0.0, 0.0, 0.0)))
    assert dark[0].kind.value == "dot3" and dark[0].colour == (0.0, 0.0, 0.0) and len(dark[0].steps) == 2
    lone = [s for s in plan_passes((0.0, 0.0, 1.0), (1.0, 1.0, 1.0), (0.9, 0.7, 0.5), map_max=[1, 1, 1, 1, 1, 0]) if s.drawn]
    (draws,), _ = STRATEGIES["dot3"].light_draws(lone)
    assert len(draws[0].steps) == 1 and draws[0].colour == (0.9, 0.7, 0.5) and draws[0].light == pytest.approx((0.0, 0.0, 1.0))
    # a material with no blue: the light is recovered from its brightest channel, not from blue's zero weights
    (no_blue,), _ = STRATEGIES["dot3"].light_draws(plan_passes((0.6, 0.0, -0.8), (1.0, 1.0, 1.0), (0.9, 0.7, 0.0)))
    assert no_blue[0].light == pytest.approx((0.6, 0.0, -0.8)) and no_blue[0].colour == (0.9, 0.7, 0.0)
    up = rgb_normal_map(np.array([[0.0, 0.0, 1.0]]))
    full = emulate_strategy(STRATEGIES["dot3"], plan_passes((0.0, 0.0, 1.0), (1.0, 1.0, 1.0), (0.9, 0.9, 0.9)), texels(), EIGHT,
                            normal_texels=up)
    assert lsb(full) == [[230] * 3]


def test_dot3_lights_a_back_face_by_the_light_negated():
    """Two-sided: (-N).L = N.(-L). L = (0, 0, 1) negated as a colour: (127.5 -> 128, 128, 0). For
    N = (0.6, 0, 0.8) (map 204, 128, 230): (153 x 1 + 1 x 1 + 205 x -255) / 255 < 0, clamped to 0;
    for N = (0.6, 0, -0.8) (map 204, 128, 25): (153 + 1 + -205 x -255) / 255 = 205.60 -> 206, what
    the front face of the first normal gets. A front face keeps the light as it is."""
    from oim.core.lighting.draw_kinds import dot3_back_light_colour, dot3_light_colour

    plan = plan_passes((0.0, 0.0, 1.0))
    (draws,), _ = STRATEGIES["dot3"].light_draws(plan)
    assert lsb(dot3_light_colour(draws[0], EIGHT)) == [128, 128, 255] and lsb(dot3_back_light_colour(draws[0], EIGHT)) == [128, 128, 0]
    normal = rgb_normal_map(np.array([[0.6, 0.0, 0.8], [0.6, 0.0, -0.8]]))
    back = emulate_strategy(STRATEGIES["dot3"], plan, texels(pixels=2), EIGHT, normal_texels=normal, back_faces=np.array([True, True]))
    assert lsb(back) == [[0] * 3, [206] * 3]
    mixed = emulate_strategy(STRATEGIES["dot3"], plan, texels(pixels=2), EIGHT, normal_texels=normal, back_faces=np.array([False, True]))
    assert lsb(mixed) == [[206] * 3, [206] * 3]
    # at 32f the float map and light: N.(-L) = 0.8 for the second normal, 204
    exact = rgb_normal_map(np.array([[0.6, 0.0, -0.8]]), "f4")
    assert lsb(emulate_strategy(STRATEGIES["dot3"], plan, texels(), SINGLE, normal_texels=exact, back_faces=np.array([True]))) == [[204] * 3]


# --- one float pass -------------------------------------------------------------------------------

def test_shader_sums_the_six_products_in_float_and_rounds_once():
    # L = (0.6, 0, 0.8), white: colours 0.6 -> 153, 0.8 -> 204. Pixel: Nx+ 204, Nz- 51.
    # (204 x 153 - 51 x 204) / 255 = 20808 / 255 = 81.6 -> 82; blend rounds twice: 122 - 41 = 81.
    maps = texels((0, [204 / 255]), (5, [51 / 255]))
    plan = plan_passes((0.6, 0.0, 0.8))
    assert lsb(emulate_strategy(STRATEGIES["shader"], plan, maps, EIGHT)) == [[82] * 3]
    assert lsb(emulate_strategy(STRATEGIES["blend"], plan, maps, EIGHT)) == [[81] * 3]
    # clamped at 0 once: Nx+ 51, Nz- 204: (51 x 153 - 204 x 204) / 255 < 0 -> 0
    assert lsb(emulate_strategy(STRATEGIES["shader"], plan, texels((0, [0.2]), (5, [0.8])), EIGHT)) == [[0] * 3]


def test_the_global_steps_follow_every_strategy():
    # light 0: shader, 0.5 x 0.5 = 0.25 (63.75 -> 64); light 1 below zero -> 0; ambient 10 LSB: 74
    maps = texels((0, [0.5]), (3, [0.5]))
    plan = [step(Blend.ADD, 0, (0.5,) * 3, light=0), step(Blend.REVERSE_SUBTRACT, 3, WHITE, light=1),
            step(Blend.ADD, None, (10 / 255,) * 3, GLOBAL)]
    for name in ("shader", "multitex2", "accum", "blend"):
        assert lsb(emulate_strategy(STRATEGIES[name], plan, maps, EIGHT)) == [[74] * 3], name
