"""The pass plan written out by hand: every step's map, colour, blend, light and the words the UI
and the tour show for it. The plan is shared by the GPU executor, the emulator and the UI, so a
comparison between them cannot see a fault in it; these can."""

import math

import pytest

from oim.core.lighting.passes import GLOBAL, Blend, PassOrder, PassStep, plan_lights, plan_passes

ADD, SUB, SCALE, CLAMP = Blend.ADD, Blend.REVERSE_SUBTRACT, Blend.SCALE_UP, Blend.CLAMP


WHITE = (1.0, 1.0, 1.0)  # a term's Cl Cd: white light, white material


def test_a_float_target_plan_with_an_ambient_in_full():
    plan = plan_passes((0.6, -0.8, 0.0), ambient=(0.1, 0.1, 0.1), target_clamps=False)
    assert plan == [
        PassStep(0, (0.6, 0.6, 0.6), ADD, "Lx=+0.600: add 0.600 Nx+", light_colour=WHITE),
        PassStep(3, (0.8, 0.8, 0.8), ADD, "Ly=-0.800: add 0.800 Ny-", light_colour=WHITE),
        PassStep(1, (0.6, 0.6, 0.6), SUB, "Lx=+0.600: subtract 0.600 Nx- after the additive passes", light_colour=WHITE),
        PassStep(2, (0.8, 0.8, 0.8), SUB, "Ly=-0.800: subtract 0.800 Ny+ after the additive passes", light_colour=WHITE),
        PassStep(None, (0.0, 0.0, 0.0), CLAMP, "max(0, framebuffer): a float target does not clamp, and the ambient "
                 "must not be added to a negative diffuse term", light=GLOBAL),
        PassStep(None, (0.1, 0.1, 0.1), ADD, "ambient Ca Cd, after the subtractive passes so they cannot eat into it", light=GLOBAL),
    ]


def test_a_fixed_point_target_needs_no_clamp_pass_before_the_ambient():
    plan = plan_passes((0.6, -0.8, 0.0), ambient=(0.1, 0.2, 0.0), material_colour=(0.5, 1.0, 1.0))
    assert [step.blend for step in plan] == [ADD, ADD, SUB, SUB, ADD]
    assert plan[-1] == PassStep(None, (0.05, 0.2, 0.0), ADD, "ambient Ca Cd, after the subtractive passes so they cannot eat into it",
                                light=GLOBAL)
    assert plan_passes((0.6, -0.8, 0.0), ambient=(0.0, 0.0, 0.0), target_clamps=False)[-1].blend is SUB  # no ambient: no clamp


def test_the_naive_order_says_nothing_about_after_the_additive_passes():
    assert [step.reason for step in plan_passes((0.6, -0.8, 0.0), order=PassOrder.NAIVE)] == [
        "Lx=+0.600: subtract 0.600 Nx-", "Ly=-0.800: subtract 0.800 Ny+", "Lx=+0.600: add 0.600 Nx+", "Ly=-0.800: add 0.800 Ny-"]


def test_the_light_index_marks_every_diffuse_step_and_is_0_by_default():
    assert {step.light for step in plan_passes((0.0, 0.6, 0.8))} == {0}
    assert {step.light for step in plan_passes((0.0, 0.6, 0.8), light_index=2)} == {2}
    # a bright light's scale-up passes belong to it too
    assert {(step.blend, step.light) for step in plan_passes((1.0, 0.0, 0.0), (3.0, 3.0, 3.0), light_index=1)} == {(ADD, 1), (SUB, 1),
                                                                                                                (SCALE, 1)}


def test_saturation_is_judged_on_the_map_maxima_and_on_the_largest_colour():
    # light colour 2: weights 1.2 and 1.6. With maps reaching 0.25 the additive sum peaks at
    # 0.25 (1.2 + 1.6) = 0.7, under the unit-normal bound |k| = 2; but colour 1.6 cannot be an
    # 8-bit colour: scaled by 1/1.6 (to 0.75 and 1.0) and back up by 1.6, one pass of colour 0.6.
    plan = plan_passes((0.6, 0.8, 0.0), (2.0, 2.0, 2.0), map_max=(0.25,) * 6)
    assert [step.blend for step in plan] == [ADD, ADD, SUB, SUB, SCALE]
    assert plan[0].colour == pytest.approx((0.75,) * 3) and plan[1].colour == pytest.approx((1.0,) * 3)
    assert plan[0].reason == "Lx=+0.600: add 0.600 Nx+, scaled by 0.625 against saturation"
    assert plan[-1].colour == pytest.approx((0.6,) * 3)
    assert plan[-1].reason == "scale the framebuffer by 1.600 (the additive sum peaked at 1.600 > 1)"
    # full maps: the sum can reach |k| = 2, so it is scaled by 1/2 and doubled once
    assert [step.colour[0] for step in plan_passes((0.6, 0.8, 0.0), (2.0, 2.0, 2.0))] == pytest.approx([0.6, 0.8, 0.6, 0.8, 1.0])
    # a peak of exactly 1 needs no scaling, and says none
    assert plan_passes((1.0, 0.0, 0.0))[0].reason == "Lx=+1.000: add 1.000 Nx+"


def test_a_plan_whose_additive_passes_are_all_skipped_still_plans():
    plan = plan_passes((0.6, 0.8, 0.0), map_max=(0.0, 1.0, 0.0, 1.0, 1.0, 1.0))
    assert [(step.map_name, step.skipped) for step in plan] == [("Nx+", "map Nx+ is empty"), ("Ny+", "map Ny+ is empty"),
                                                                ("Nx-", ""), ("Ny-", "")]


def test_a_pass_below_half_an_lsb_says_how_much_it_would_add():
    # colour 0.0015 is glColor 0/255 (0.38 LSB rounds down); at 32f it would add 0.0015 x 0.9 x 255 = 0.344 LSB
    (step, *_) = plan_passes((0.0015, 0.0, 0.999998875), map_max=(0.9,) * 6, quantised_colour=False)
    assert step.skipped == "adds at most 0.344 LSB before rounding: its fragment rounds to 0"


def test_bad_directions_and_colours_are_refused_with_their_numbers():
    with pytest.raises(ValueError, match=r"^light direction must be three finite numbers, got \(nan, 0\.0, 1\.0\)$"):
        plan_passes((math.nan, 0.0, 1.0))
    with pytest.raises(ValueError, match=r"^light and material colours must be finite and not negative, got \(-1\.0, 1\.0, 1\.0\)$"):
        plan_passes((0.0, 0.0, 1.0), (-1.0, 1.0, 1.0))
    with pytest.raises(ValueError, match="must be finite and not negative"):
        plan_passes((0.0, 0.0, 1.0), (math.inf, 1.0, 1.0))


def test_the_eighth_pass_multiplies_by_the_texture_and_belongs_to_no_light():
    plan = plan_lights([((0.0, 0.0, 1.0), (1.0, 1.0, 1.0))], colour_texture=True)
    assert plan[-1] == PassStep(None, (1.0, 1.0, 1.0), Blend.MODULATE, "times the base-colour texture (the original's eighth pass)",
                                light=GLOBAL)
