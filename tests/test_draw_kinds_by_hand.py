"""The draw-kind table's small models against hand-worked values (what mutation testing found unchecked):
GL_RETURN's clamp report and its stored values, each blend's sign and whether it adds, and the pass
strip's and the probe's labels and colours of a draw."""

import numpy as np
import pytest

from oim.core.lighting.draw_kinds import ACCUM_ONE, DRAW_KINDS, Draw, DrawKind, KindBlend
from oim.core.lighting.passes import Blend, PassStep
from oim.core.lighting.precision import PRECISIONS
from oim.core.lighting.strategy_models import StrategyCpuBackend

EIGHT, SINGLE = PRECISIONS["8bit"], PRECISIONS["32f"]


def step(blend: Blend, map_index: int | None, colour=(1.0, 1.0, 1.0)) -> PassStep:
    return PassStep(map_index, tuple(colour), blend, "by hand", "", 0)


def returned(precision, accumulation, gain=1.0):
    """GL_RETURN of this accumulation (one pixel, whole steps of 1 / 32767) into a fresh target."""
    backend = StrategyCpuBackend(np.zeros((6, 1)), precision)
    target = backend.target(precision.target)
    backend.accumulation = np.array([accumulation], dtype=np.int64)
    DRAW_KINDS[DrawKind.RETURN].cpu_draw(backend, Draw(DrawKind.RETURN, (), value=gain), target)
    assert backend.accumulation.tolist() == [[0, 0, 0]]  # emptied
    return target


def test_return_at_8_bits_clamps_to_0_and_1_says_where_and_rounds_to_the_nearest_level():
    # -3277 / 32767 = -0.1 -> 0; 16384 / 32767 = 0.50002 x 255 = 127.5046 -> 128; 40000 / 32767 = 1.22 -> 255
    target = returned(EIGHT, [-3277, 16384, 40000])
    assert (target.clamped, target.values.tolist(), target.values.dtype) == ("at 0", [[0, 128, 255]], np.int64)
    target = returned(EIGHT, [0, 16384, 40000])
    assert (target.clamped, target.values.tolist()) == ("at 1", [[0, 128, 255]])
    # 20000 / 32767 x 255 = 155.64 -> 156; with gain 1.5: 0.91555 x 255 = 233.47 -> 233
    target = returned(EIGHT, [0, 16384, 20000])
    assert (target.clamped, target.values.tolist()) == ("", [[0, 128, 156]])
    target = returned(EIGHT, [0, 0, 20000], gain=1.5)
    assert (target.clamped, target.values.tolist()) == ("", [[0, 0, 233]])


def test_return_to_a_float_target_clamps_at_0_only_and_keeps_its_storage():
    # gain 2: -0.2 -> 0 ("at 0"), 2 x 16384 / 32767 = 1.00003 and 2.4415 kept (the resolve clamps them)
    target = returned(SINGLE, [-3277, 16384, 40000], gain=2.0)
    assert target.clamped == "at 0" and target.values.dtype == np.float32
    assert target.values.tolist() == [[0.0, pytest.approx(32768 / 32767), pytest.approx(80000 / 32767)]]
    target = returned(SINGLE, [0, 16384, 40000])
    assert target.clamped == "" and target.values.dtype == np.float32


def test_each_blend_has_its_sign_and_adds_where_its_fragment_is_added():
    minus, plus = Draw(DrawKind.COMBINE, (), sign=-1), Draw(DrawKind.COMBINE, (), sign=1)
    assert [KindBlend.SIGNED.sign(minus), KindBlend.SIGNED.sign(plus)] == [-1, 1]
    assert [blend.sign(minus) for blend in (KindBlend.ADD, KindBlend.REPLACE, KindBlend.PASSES)] == [1, 1, 1]
    assert [KindBlend.SIGNED.adds(minus), KindBlend.SIGNED.adds(plus)] == [False, True]
    assert [KindBlend.ADD.adds(minus), KindBlend.PASSES.adds(minus)] == [True, True]  # ACCUMULATE's sign is glAccum's
    assert [KindBlend.REPLACE.adds(plus), KindBlend.REPLACE.adds(minus)] == [False, False]


def test_the_strip_label_and_probe_name_of_each_kind():
    add, sub, ambient = step(Blend.ADD, 0), step(Blend.REVERSE_SUBTRACT, 4), step(Blend.ADD, None)
    blend = Draw(DrawKind.BLEND, (add, sub))
    assert DRAW_KINDS[DrawKind.BLEND].strip_label(blend) == ("+Nx+-Nz+", 1)
    assert DRAW_KINDS[DrawKind.BLEND].strip_label(Draw(DrawKind.BLEND, (sub, add))) == ("-Nz++Nx+", -1)
    assert DRAW_KINDS[DrawKind.BLEND].strip_label(Draw(DrawKind.BLEND, (step(Blend.SCALE_UP, None),))) == ("+scale", 0)
    assert DRAW_KINDS[DrawKind.BLEND].probe_name(blend) == "Nx+ Nz+"
    combine = Draw(DrawKind.COMBINE, (sub, step(Blend.REVERSE_SUBTRACT, 2)), sign=-1)
    assert DRAW_KINDS[DrawKind.COMBINE].strip_label(combine) == ("-(Nz+ Ny+)", -1)
    assert DRAW_KINDS[DrawKind.COMBINE].probe_name(Draw(DrawKind.COMBINE, (add,))) == "+(Nx+)"
    accum = Draw(DrawKind.ACCUMULATE, (sub,), sign=-1, value=0.8)
    assert DRAW_KINDS[DrawKind.ACCUMULATE].strip_label(accum) == ("accum -0.80 Nz+", -1)
    assert DRAW_KINDS[DrawKind.RETURN].strip_label(Draw(DrawKind.RETURN, (), value=2.5)) == ("return x2.50", 0)
    assert DRAW_KINDS[DrawKind.RETURN].probe_name(Draw(DrawKind.RETURN, (), value=2.5)) == "return x2.5"
    assert DRAW_KINDS[DrawKind.SHADER].probe_name(Draw(DrawKind.SHADER, (add, ambient))) == "shader (Nx+ ambient)"


def test_a_draw_alone_in_the_strip_and_the_probes_colour():
    add, sub, ambient = step(Blend.ADD, 0, (0.5, 0.25, 0.0)), step(Blend.REVERSE_SUBTRACT, 4), step(Blend.REVERSE_SUBTRACT, None)
    alone = DRAW_KINDS[DrawKind.BLEND].alone(Draw(DrawKind.BLEND, (add, sub, ambient), sign=-1))
    # each map's pass added, a pass of no map as it is, the sign kept
    assert [s.blend for s in alone.steps] == [Blend.ADD, Blend.ADD, Blend.REVERSE_SUBTRACT] and alone.sign == -1
    assert alone.steps[1].map_index == 4 and alone.steps[1].colour == (1.0, 1.0, 1.0)
    assert DRAW_KINDS[DrawKind.COMBINE].alone(Draw(DrawKind.COMBINE, (sub,), sign=-1)) == Draw(DrawKind.COMBINE, (sub,), sign=1)
    # the probe's colour: the first step's as the GPU gets it (8 bits: 0.5 -> 128/255, 0.25 -> 64/255), or a RETURN's gain
    colour = DRAW_KINDS[DrawKind.COMBINE].probe_colour(Draw(DrawKind.COMBINE, (add,)), EIGHT)
    assert tuple(np.round(np.asarray(colour) * 255, 6)) == (128.0, 64.0, 0.0)
    assert tuple(DRAW_KINDS[DrawKind.COMBINE].probe_colour(Draw(DrawKind.COMBINE, (add,)), SINGLE)) == (0.5, 0.25, 0.0)
    assert DRAW_KINDS[DrawKind.RETURN].probe_colour(Draw(DrawKind.RETURN, (), value=2.5), EIGHT) == (2.5, 2.5, 2.5)
    assert DRAW_KINDS[DrawKind.ACCUMULATE].probe_colour(Draw(DrawKind.ACCUMULATE, (add,), colour=(1.0, 0.5, 0.0)), EIGHT) == (1.0, 0.5, 0.0)
    assert ACCUM_ONE == 32767


def test_return_of_exactly_full_scale_is_no_clamp():
    target = returned(EIGHT, [32767, 0, 0])  # 32767 / 32767 = 1: stored as 255, nothing clamped
    assert (target.clamped, target.values.tolist()) == ("", [[255, 0, 0]])


def test_a_fragment_draw_clears_the_clamp_report_and_keeps_the_targets_storage():
    backend = StrategyCpuBackend(np.array([[0.5], [0], [0], [0], [0], [0]]), SINGLE)
    target = backend.target(SINGLE.target)
    target.clamped = "at 0"  # left by a RETURN before
    DRAW_KINDS[DrawKind.SHADER].cpu_draw(backend, Draw(DrawKind.SHADER, (step(Blend.ADD, 0, (0.5, 0.25, 0.0)),)), target)
    assert target.clamped == "" and target.values.dtype == np.float32
    assert target.values.tolist() == [[0.25, 0.125, 0.0]]  # 0.5 x (0.5, 0.25, 0)
    with pytest.raises(ValueError, match="^a return draw has no fragment model$"):
        DRAW_KINDS[DrawKind.SHADER].cpu_draw(backend, Draw(DrawKind.RETURN, ()), target)
    with pytest.raises(ValueError, match=r"^the dot3 strategy needs the RGB normal map's texels \(normal_texels\)$"):
        DRAW_KINDS[DrawKind.DOT3].fragment(Draw(DrawKind.DOT3, ()), backend.texels, SINGLE, None, None)


def test_an_8bit_combine_stage_is_clamped_at_full_scale():
    # Nx+ = 204/255 twice, white: 204, then 204 + 204 = 408 -> 255 (each stage stored in 8 bits)
    maps = np.array([[204 / 255], [0], [0], [0], [0], [0]])
    draw = Draw(DrawKind.COMBINE, (step(Blend.ADD, 0), step(Blend.ADD, 0)))
    assert DRAW_KINDS[DrawKind.COMBINE].fragment(draw, maps, EIGHT, None, None).tolist() == [[255.0, 255.0, 255.0]]
    single = DRAW_KINDS[DrawKind.COMBINE].fragment(draw, maps, SINGLE, None, None)
    assert single.tolist() == [[pytest.approx(408 / 255, abs=1e-6)] * 3]  # a float stage keeps the sum
