"""The emulator's blending arithmetic against framebuffer values worked out by hand, pass by pass.

Every blend (add, reverse-subtract, scale-up, multiply, clamp at zero) at every target format,
the continuation from a given framebuffer, the per-light clamp and the half-float rounding. The
numbers in the comments are the arithmetic; pixels are chosen so that a clamp, a rounding or a
wrong channel shows. Mutation testing found these paths held only to the precision bound.
"""

import numpy as np
import pytest

from oim.core.lighting.emulate import accumulate_passes, emulate_oim, texels_from_normals
from oim.core.lighting.passes import GLOBAL, Blend, PassStep
from oim.core.lighting.precision import PRECISIONS

EIGHT, HALF, SINGLE = PRECISIONS["8bit"], PRECISIONS["16f"], PRECISIONS["32f"]
WHITE = (1.0, 1.0, 1.0)


def step(blend: Blend, map_index: int | None = 0, colour=WHITE, light: int = 0, skipped: str = "") -> PassStep:
    return PassStep(map_index, tuple(colour), blend, "by hand", skipped, light)


def texels(*maps, pixels: int = 1, base=None) -> np.ndarray:
    """(6, P) map values (0 where not given: maps is (index, values) pairs), then R, G, B of `base`."""
    values = np.zeros((6, pixels))
    for index, row in maps:
        values[index] = row
    if base is not None:
        values = np.concatenate([values, np.asarray(base, float).reshape(3, pixels)])
    return values


def lsb(states) -> list:
    """Each yielded framebuffer in 8-bit LSB, as plain integers (exact for a fixed-point target)."""
    return [np.round(np.asarray(state) * 255).astype(int).tolist() for state in states]


def test_8bit_additions_clamp_at_one_and_subtractions_at_zero():
    maps = texels((0, [200 / 255, 100 / 255]), (3, [0.0, 150 / 255]), pixels=2)
    plan = [step(Blend.ADD, 0), step(Blend.ADD, 0), step(Blend.REVERSE_SUBTRACT, 3), step(Blend.REVERSE_SUBTRACT, 3)]
    # pixel 0: 200, 400 -> 255, 255 - 0, 255 - 0; pixel 1: 100, 200, 200 - 150 = 50, 50 - 150 -> 0
    assert lsb(accumulate_passes(plan, maps, EIGHT)) == [[[200] * 3, [100] * 3], [[255] * 3, [200] * 3],
                                                          [[255] * 3, [50] * 3], [[255] * 3, [0] * 3]]


def test_8bit_fragments_and_colours_are_rounded_to_whole_lsb():
    # colour 0.5 is glColor 128/255 (127.5 rounds to even); 51/255 x 128/255 = 25.6 LSB -> 26;
    # colour 0.25 -> 64/255 (63.75): 51 x 64 / 255 = 12.8 -> 13; a pass without a map reads 1: 64
    maps = texels((0, [51 / 255]))
    plan = [step(Blend.ADD, 0, (0.5, 0.25, 1.0)), step(Blend.ADD, None, (0.0, 0.25, 0.0))]
    assert lsb(accumulate_passes(plan, maps, EIGHT)) == [[[26, 13, 51]], [[26, 77, 51]]]


def test_8bit_scale_up_adds_the_rounded_product_with_the_framebuffer():
    # framebuffer 100; scale colour (1, 0.5, 0) is (255, 128, 0) LSB: d + round(s d / 255) =
    # 100 + 100, 100 + round(50.2) = 150, 100 + 0; then again from (200, 150, 100): 255 (clamped),
    # 150 + round(75.3) = 225, 100
    maps = texels((1, [100 / 255]))
    plan = [step(Blend.ADD, 1), step(Blend.SCALE_UP, None, (1.0, 0.5, 0.0)), step(Blend.SCALE_UP, None, (1.0, 0.5, 0.0))]
    assert lsb(accumulate_passes(plan, maps, EIGHT)) == [[[100] * 3], [[200, 150, 100]], [[255, 225, 100]]]


def test_8bit_multiply_by_the_base_colour_texture_or_by_the_colour_alone():
    # framebuffer (200, 150, 100) from three additions; base colour (255, 128, 51) LSB:
    # round(255 x 200 / 255) = 200, round(128 x 150 / 255) = round(75.29) = 75, round(51 x 100 / 255) = 20
    maps = texels((0, [200 / 255]), (2, [150 / 255]), (4, [100 / 255]), base=[1.0, 128 / 255, 51 / 255])
    plan = [step(Blend.ADD, 0, (1, 0, 0)), step(Blend.ADD, 2, (0, 1, 0)), step(Blend.ADD, 4, (0, 0, 1)),
            step(Blend.MODULATE, None, WHITE, GLOBAL)]
    assert lsb(accumulate_passes(plan, maps, EIGHT))[-1] == [[200, 75, 20]]
    # without a texture (six maps only) the pass multiplies by its colour: 0.5 is 128, round(128 x 200 / 255) = 100
    plan[-1] = step(Blend.MODULATE, None, (0.5, 1.0, 0.0), GLOBAL)
    assert lsb(accumulate_passes(plan, maps[:6], EIGHT))[-1] == [[100, 150, 0]]


def test_8bit_continues_from_a_given_framebuffer_and_draws_no_skipped_pass():
    initial = np.array([[51, 200, 250]]) / 255
    plan = [step(Blend.ADD, None, (10 / 255,) * 3), step(Blend.ADD, None, WHITE, skipped="below half an LSB")]
    assert lsb(accumulate_passes(plan, texels(), EIGHT, initial=initial)) == [[[61, 210, 255]]]


def test_8bit_scale_up_rounds_the_product_once():
    # 120 x 131 / 255 = 61.65 -> 62, so 120 + 62 = 182 (a product over 256 would give 61.4 -> 61)
    plan = [step(Blend.ADD, 0), step(Blend.SCALE_UP, None, (131 / 255,) * 3)]
    assert lsb(accumulate_passes(plan, texels((0, [120 / 255])), EIGHT))[-1] == [[182] * 3]


def test_8bit_clamp_pass_leaves_a_fixed_point_framebuffer_as_it_is():
    plan = [step(Blend.ADD, 0), step(Blend.CLAMP, None, (0.0, 0.0, 0.0))]
    assert lsb(accumulate_passes(plan, texels((0, [77 / 255])), EIGHT)) == [[[77] * 3], [[77] * 3]]


def test_8bit_colour_is_a_float32_uniform_so_half_of_one_lsb_rounds_up():
    # float32(1/255) = 0.0039215688593..., a hair above 1/255: a texel of 0.5 gives 0.50000003 LSB,
    # which rounds to 1 (in float64 it would be exactly 0.5, rounded to even: 0)
    assert lsb(accumulate_passes([step(Blend.ADD, 0, (1 / 255,) * 3)], texels((0, [0.5])), EIGHT)) == [[[1] * 3]]


def test_a_grid_of_pixels_multiplies_each_by_its_own_base_colour_texel():
    # (9, 2, 3) texels: a 2 x 3 image; base colour red rises along x, green along y
    maps = np.zeros((9, 2, 3))
    maps[0] = 1.0
    maps[6] = [[0.0, 0.5, 1.0], [0.0, 0.5, 1.0]]
    maps[7] = [[0.25, 0.25, 0.25], [1.0, 1.0, 1.0]]
    plan = [step(Blend.ADD, 0), step(Blend.MODULATE, None, WHITE, GLOBAL)]
    result = list(accumulate_passes(plan, maps, SINGLE))[-1]
    assert result.shape == (2, 3, 3)
    assert result[..., 0].tolist() == [[0.0, 0.5, 1.0], [0.0, 0.5, 1.0]] and result[..., 1].tolist() == [[0.25] * 3, [1.0] * 3]
    assert (result[..., 2] == 0).all()


@pytest.mark.parametrize("precision", [HALF, SINGLE], ids=["16f", "32f"])
def test_float_targets_keep_negative_and_above_one_values_until_the_clamp_pass(precision):
    maps = texels((0, [0.25]), (3, [0.5]))
    plan = [step(Blend.ADD, 0, (0.5, 1.0, 6.0)), step(Blend.REVERSE_SUBTRACT, 3), step(Blend.CLAMP, None, (0.0, 0.0, 0.0)),
            step(Blend.SCALE_UP, None, WHITE), step(Blend.MODULATE, None, (0.5, 0.25, 0.5), GLOBAL)]
    states = [state.reshape(3).tolist() for state in accumulate_passes(plan, maps, precision)]
    # 0.25 x (0.5, 1, 6) = (0.125, 0.25, 1.5); - 0.5 = (-0.375, -0.25, 1.0); max with 0 = (0, 0, 1);
    # scale up d + 1 x d = (0, 0, 2); multiply by (0.5, 0.25, 0.5) = (0, 0, 1): all exact in half floats
    assert states == [[0.125, 0.25, 1.5], [-0.375, -0.25, 1.0], [0.0, 0.0, 1.0], [0.0, 0.0, 2.0], [0.0, 0.0, 1.0]]


def test_float_targets_multiply_by_the_base_colour_texture():
    maps = texels((0, [0.5]), base=[0.5, 0.25, 1.0])
    plan = [step(Blend.ADD, 0, (1.0, 1.0, 1.5)), step(Blend.MODULATE, None, WHITE, GLOBAL)]
    assert accumulate_passes(plan, maps, SINGLE).__next__().reshape(3).tolist() == [0.5, 0.5, 0.75]
    assert list(accumulate_passes(plan, maps, SINGLE))[-1].reshape(3).tolist() == [0.25, 0.125, 0.75]


def test_float_targets_continue_from_a_given_framebuffer_stored_in_their_format():
    initial = np.array([[0.5, -0.25, 2.0]])
    plan = [step(Blend.REVERSE_SUBTRACT, None, (0.25, 0.25, 0.5))]
    for precision in (HALF, SINGLE):
        assert list(accumulate_passes(plan, texels(), precision, initial=initial))[-1].reshape(3).tolist() == [0.25, -0.5, 1.5]
    # 1/3 is first stored as the target holds it: half 1365/4096 (1.0101010101 x 2^-2, the next bit
    # 0), single float32(1/3); a clamp pass then keeps that value
    clamp = [step(Blend.CLAMP, None, (0.0, 0.0, 0.0))]
    third = np.full((1, 3), 1 / 3)
    assert list(accumulate_passes(clamp, texels(), HALF, initial=third))[-1].tolist() == [[1365 / 4096] * 3]
    assert list(accumulate_passes(clamp, texels(), SINGLE, initial=third))[-1].tolist() == [[float(np.float32(1 / 3))] * 3]


def test_half_floats_round_toward_zero_or_to_nearest_as_asked():
    # 0.7 = 1.0110011001|1001... x 2^-1: ten mantissa bits keep 409/1024, and the next bit is 1, so
    # toward zero gives (1 + 409/1024) / 2 = 0.69970703125 and to nearest (1 + 410/1024) / 2 = 0.7001953125
    maps = texels((0, [0.7]))
    plan = [step(Blend.ADD, 0), step(Blend.ADD, 0)]
    toward_zero = [s.reshape(3).tolist() for s in accumulate_passes(plan, maps, HALF)]
    nearest = [s.reshape(3).tolist() for s in accumulate_passes(plan, maps, HALF, half_rounding="nearest")]
    assert toward_zero[0] == [0.69970703125] * 3 and nearest[0] == [0.7001953125] * 3
    # the sums: 2 x 0.69970703125 = 1.3994140625 exactly; 0.7001953125 + 0.7 = 1.4001953125 lies
    # between the half floats 1.400390625 and 1.3994140625 (steps of 2^-10 above 1), nearer the first
    assert toward_zero[1] == [1.3994140625] * 3 and nearest[1] == [1.400390625] * 3
    # and at 32f the value is only made a single float
    assert list(accumulate_passes(plan, maps, SINGLE))[0].reshape(3).tolist() == [float(np.float32(0.7))] * 3
    with pytest.raises(ValueError, match="half_rounding"):
        list(accumulate_passes(plan, maps, HALF, half_rounding="up"))


def test_each_light_is_clamped_at_zero_before_the_lights_are_added_at_8_bits():
    # Light 1's pass comes first in the plan. Pixel 0: light 0 = 102 - 153 -> 0 in its own
    # framebuffer, light 1 = 51; then the texture 128/255: 51 x 128 / 255 = 25.6 -> 26, and an
    # ambient of 10: 36. One shared framebuffer would hold 51 + 102 - 153 = 0: light 0's shadow
    # would eat light 1's light.
    maps = texels((0, [102 / 255, 200 / 255]), (3, [153 / 255, 0.0]), (4, [51 / 255, 200 / 255]), pixels=2)
    plan = [step(Blend.ADD, 4, light=1), step(Blend.ADD, 0, light=0), step(Blend.REVERSE_SUBTRACT, 3, light=0),
            step(Blend.MODULATE, None, (0.5, 0.5, 0.5), GLOBAL), step(Blend.ADD, None, (10 / 255,) * 3, GLOBAL)]
    image = np.round(emulate_oim(plan, maps, EIGHT) * 255).astype(int)
    # pixel 1: 200 + 200 = 400, clamped at 255 when the lights are added: 255 x 128 / 255 = 128, + 10
    # (unclamped, 400 x 128 / 255 would give 201)
    assert image.tolist() == [[36] * 3, [138] * 3]


@pytest.mark.parametrize("precision", [HALF, SINGLE], ids=["16f", "32f"])
def test_each_light_is_clamped_at_zero_on_its_own_and_the_sum_is_not_clamped_at_one_on_a_float_target(precision):
    maps = texels((0, [0.375, 0.75]), (3, [0.625, 0.0]), (4, [0.25, 0.75]), pixels=2)
    plan = [step(Blend.ADD, 4, light=1), step(Blend.ADD, 0, light=0), step(Blend.REVERSE_SUBTRACT, 3, light=0),
            step(Blend.MODULATE, None, (0.5, 0.5, 0.5), GLOBAL)]
    image = np.round(emulate_oim(plan, maps, precision) * 255).astype(int)
    # pixel 0: light 0 = 0.375 - 0.625 = -0.25 -> 0, light 1 = 0.25, x 0.5 = 0.125: 31.9 -> 32 LSB
    # (one framebuffer would give (0.375 - 0.625 + 0.25) x 0.5 = 0). Pixel 1: 0.75 + 0.75 = 1.5,
    # not clamped before the multiply: 0.75, 191.25 -> 191 (clamped at 1 first it would be 128)
    assert image.tolist() == [[32] * 3, [191] * 3]


def test_one_light_or_none():
    maps = texels((0, [0.4]))
    assert emulate_oim([], maps, EIGHT).tolist() == [[0.0, 0.0, 0.0]]  # nothing drawn: black
    assert emulate_oim([step(Blend.ADD, 0, skipped="zero")], maps, SINGLE).tolist() == [[0.0, 0.0, 0.0]]
    # one light: no per-light framebuffer; 0.4 x 255 = 102 at every precision
    for precision in (EIGHT, HALF, SINGLE):
        assert (np.round(emulate_oim([step(Blend.ADD, 0)], maps, precision) * 255) == 102).all()
    # one light at 16f rounds to half as asked: 0.7 is 0.69970703125 toward zero (178.4 LSB: 178)
    # and 0.7001953125 to nearest (178.55: 179)
    assert (np.round(emulate_oim([step(Blend.ADD, 0)], texels((0, [0.7])), HALF) * 255) == 178).all()
    assert (np.round(emulate_oim([step(Blend.ADD, 0)], texels((0, [0.7])), HALF, half_rounding="nearest") * 255) == 179).all()
    two_lights = [step(Blend.ADD, 0, light=0), step(Blend.ADD, 1, light=1)]  # the second light adds 0
    assert (np.round(emulate_oim(two_lights, texels((0, [0.7])), HALF) * 255) == 178).all()
    assert (np.round(emulate_oim(two_lights, texels((0, [0.7])), HALF, half_rounding="nearest") * 255) == 179).all()
    # a light's passes and then only the ambient: still one group, the ambient added on top
    assert np.round(emulate_oim([step(Blend.ADD, 0), step(Blend.ADD, None, (0.2,) * 3, GLOBAL)], maps, SINGLE) * 255).tolist() == [[153.0] * 3]


def test_the_six_map_values_of_a_normal_by_hand():
    normal = np.array([0.6, -0.8, 0.0])
    # Nx+ 0.6, Nx- 0, Ny+ 0, Ny- 0.8, Nz+ 0, Nz- 0: 8-bit maps hold 153/255 and 204/255
    assert np.round(texels_from_normals(normal) * 255).tolist() == [153, 0, 0, 204, 0, 0]
    assert texels_from_normals(normal, "f4").tolist() == [float(np.float32(0.6)), 0.0, 0.0, float(np.float32(0.8)), 0.0, 0.0]
    assert texels_from_normals(normal, "f2").tolist() == [float(np.float16(0.6)), 0.0, 0.0, float(np.float16(0.8)), 0.0, 0.0]


def test_half_float_sums_and_products_are_worked_exactly_then_rounded_toward_zero():
    # Above 1 a half float steps by 2^-10. 1 + 3/4096 = 1 + 0.75 step: toward zero 1.0 (half
    # arithmetic rounding to nearest would give 1 + 2^-10).
    maps = texels((0, [1.0]))
    plan = [step(Blend.ADD, 0), step(Blend.ADD, None, (3 / 4096,) * 3)]
    assert [s.reshape(3).tolist() for s in accumulate_passes(plan, maps, HALF)] == [[1.0] * 3, [1.0] * 3]
    # 1.75 x (1 + 2^-10) = 1.75 + 1.75 steps: toward zero 1.75 + 1 step = 1.7509765625 (nearest: 1.751953125)
    multiply = [step(Blend.ADD, 0, (1.75,) * 3), step(Blend.MODULATE, None, (1 + 2**-10,) * 3, GLOBAL)]
    assert list(accumulate_passes(multiply, maps, HALF))[-1].reshape(3).tolist() == [1.7509765625] * 3
    # scale-up: d + (d x c) = 1.75 + 1.7509765625 = 3.5009765625, half a step (2^-9 above 2) over 3.5: 3.5
    scale = [step(Blend.ADD, 0, (1.75,) * 3), step(Blend.SCALE_UP, None, (1 + 2**-10,) * 3)]
    states = list(accumulate_passes(scale, maps, HALF))
    assert states[-1].reshape(3).tolist() == [3.5] * 3
    assert all(state.dtype == np.float64 for state in states)  # yielded as float64 at every precision


def test_texels_read_as_float32_are_worked_in_float64():
    # The GPU's texel reads come as float32; 0.5 x float32(1/255) x 255 = 0.50000003 in float64
    # rounds to 1 LSB, where float32 arithmetic would land on 0.5 and round to even, 0.
    maps = texels((0, [0.5])).astype(np.float32)
    assert lsb(accumulate_passes([step(Blend.ADD, 0, (1 / 255,) * 3)], maps, EIGHT)) == [[[1] * 3]]


def test_the_lights_are_summed_at_the_targets_precision_and_the_ambient_rounded_as_asked():
    # light 0 gives 0.5 - 2^-11, light 1 gives 3 x 2^-13 (both half floats); their sum 0.5 - 2^-13
    # lies halfway between two half floats. 32f: exact in a float32, 127.47 LSB: 127.
    maps = texels((0, [0.5 - 2**-11]), (2, [3 * 2**-13]))
    two_lights = [step(Blend.ADD, 0, light=0), step(Blend.ADD, 2, light=1)]
    assert (np.round(emulate_oim(two_lights, maps, SINGLE) * 255) == 127).all()
    # 16f: the sum is a blend into a half-float target, rounded as the passes are: toward zero
    # 0.5 - 2^-12 (127.44 LSB: 127), to nearest the tie goes to the even 0.5 (127.5: 128)
    assert (np.round(emulate_oim(two_lights, maps, HALF) * 255) == 127).all()
    assert (np.round(emulate_oim(two_lights, maps, HALF, half_rounding="nearest") * 255) == 128).all()
    # 16f: the ambient after two dark lights, 0.7, is rounded as asked: toward zero 0.69970703125
    # (178.4 LSB: 178), to nearest 0.7001953125 (178.55: 179)
    dark = [step(Blend.ADD, 1, light=0), step(Blend.ADD, 1, light=1), step(Blend.ADD, None, (0.7,) * 3, GLOBAL)]
    assert (np.round(emulate_oim(dark, maps, HALF) * 255) == 178).all()
    assert (np.round(emulate_oim(dark, maps, HALF, half_rounding="nearest") * 255) == 179).all()


def test_16f_blends_in_float32_from_the_unrounded_fragment_and_rounds_once_as_it_stores():
    """As llvmpipe blends into RGBA16F. 0.5 in the target, then a fragment of 0.5 - 2^-25 (a float32,
    below half float's step): 1 - 2^-25 is a float32 tie, to even 1.0, stored 1.0. Summed exactly it
    would be stored 1 - 2^-11 (toward zero); with the fragment first rounded to half (0.49975586)
    0.99975586, stored 1 - 2^-11 too. A subtraction the same way: 1.0 - (0.5 - 2^-25) = 0.5 + 2^-25 is
    a float32, stored 0.5."""
    below_half = 0.5 - 2.0 ** -25
    assert np.float32(below_half) == below_half and np.float32(0.5) + np.float32(below_half) == 1.0
    maps = texels((0, [1.0]))
    plan = [step(Blend.ADD, None, (0.5,) * 3), step(Blend.ADD, 0, (below_half,) * 3), step(Blend.REVERSE_SUBTRACT, 0, (below_half,) * 3)]
    states = [state[0].tolist() for state in accumulate_passes(plan, maps, HALF)]
    assert states == [[0.5] * 3, [1.0] * 3, [0.5] * 3]
    nearest = [state[0].tolist() for state in accumulate_passes(plan, maps, HALF, half_rounding="nearest")]
    assert nearest == [[0.5] * 3, [1.0] * 3, [0.5] * 3]
    # Rounding to nearest half: 1 + (2^-11 + 2^-30) is 1 + 2^-11 in float32, half float's tie between
    # 1 and 1 + 2^-10, to even: 1.0; summed in float64 it would round up to 1 + 2^-10.
    above_tie = 2.0 ** -11 + 2.0 ** -30
    assert np.float32(above_tie) == above_tie and np.float32(1.0) + np.float32(above_tie) == 1.0 + 2.0 ** -11
    tie = [step(Blend.ADD, None, (1.0,) * 3), step(Blend.ADD, 0, (above_tie,) * 3)]
    assert [state[0].tolist() for state in accumulate_passes(tie, maps, HALF, half_rounding="nearest")] == [[1.0] * 3, [1.0] * 3]
