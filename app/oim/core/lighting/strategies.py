"""The ways the paper names multipass, as strategies: how a light's six signed terms reach the framebuffer.

"Multipass when referring to rendering techniques that take advantage of any of accumulation
buffering, blending, or multitexturing". The maps, the plan (signs, skips, light groups) and the
precision models are one; a strategy only groups a light's drawn PassSteps into draws and says what
each draw computes. The table is data (STRATEGIES); `oim.core.lighting.strategy_models` holds the
CPU model of every draw, and docs/strategies.md the arithmetic with its sources.

A term is a diffuse step: a map times |Li| Cl Cd, added or reverse-subtracted. Every other step of
a light (the scale-up passes against saturation, the ambient of --ambient-first) stays a blend
draw of its own, except in `accum`, whose GL_RETURN does the scaling (its value is the gain).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Callable, Sequence

from oim.core.lighting.passes import RGB, Blend, PassStep, colour_8bit, light_groups
from oim.core.lighting.precision import PrecisionModel

# The accumulation buffer modelled: 16 bits signed per channel, fixed point in [-1, 1] (the
# OpenGL 1.x range; 16 was the usual depth), so 1.0 is 2^15 - 1 steps, as a signed normalised value.
ACCUM_BITS = 16
ACCUM_ONE = 2 ** (ACCUM_BITS - 1) - 1
MAX_TEXTURE_UNITS = 4  # the multitex shader unrolls up to this many units (a define)


class DrawKind(enum.Enum):
    """What one draw of a strategy does (one rendering pass of the mesh, or a full-screen step)."""

    BLEND = "blend"  # one PassStep as today: map x colour, blended as the step says
    COMBINE = "combine"  # up to N same-sign terms summed by the texture units, the sum blended with their sign
    ACCUMULATE = "accumulate"  # one term drawn into the colour buffer, then glAccum(GL_ACCUM, sign x value)
    RETURN = "return"  # glAccum(GL_RETURN, value): the accumulation, times the gain, clamped, into the target
    DOT3 = "dot3"  # one pass of DOT3_RGB: the RGB normal map dotted with the light, times Cl Cd
    SHADER = "shader"  # one pass: the six maps times their signed colours summed in float, clamped at 0


@dataclass(frozen=True)
class Draw:
    """One draw of a strategy and the plan steps it stands for.

    sign: +1 or -1 for COMBINE and ACCUMULATE (the sign of every term in it).
    value: ACCUMULATE: w, the largest channel of the step's colour, given to glAccum as sign x w;
    RETURN: the gain, the product of the light's scale-up factors (1 + c).
    colour: ACCUMULATE: the colour-buffer draw's colour, the step's colour / w (so its largest
    channel is 1); DOT3: Cl Cd of the light (scaled with the plan).
    light: DOT3: the unit light direction in object space, recovered from the terms.
    """

    kind: DrawKind
    steps: tuple[PassStep, ...]
    sign: int = 1
    value: float = 1.0
    colour: RGB = (1.0, 1.0, 1.0)
    light: tuple[float, float, float] = (0.0, 0.0, 0.0)


def is_term(step: PassStep) -> bool:
    """A diffuse term: one map times its colour, added or subtracted (not ambient, scale-up, clamp, texture)."""
    return step.map_index is not None and step.blend in (Blend.ADD, Blend.REVERSE_SUBTRACT)


def one_step_a_draw(steps: Sequence[PassStep]) -> list[Draw]:
    """blend: every step is a pass of its own (today's executor)."""
    return [Draw(DrawKind.BLEND, (step,)) for step in steps]


def combined(units: int) -> Callable[[Sequence[PassStep]], list[Draw]]:
    """multitexN: runs of consecutive same-sign terms, up to `units` in one draw; signs never mix in a draw."""
    if not 1 <= units <= MAX_TEXTURE_UNITS:
        raise ValueError(f"from 1 to {MAX_TEXTURE_UNITS} texture units, got {units}")

    def group(steps: Sequence[PassStep]) -> list[Draw]:
        draws: list[Draw] = []
        run: list[PassStep] = []
        for step in steps:
            if run and (not is_term(step) or step.blend is not run[0].blend or len(run) == units):
                draws.append(Draw(DrawKind.COMBINE, tuple(run), sign=run[0].blend.sign))
                run = []
            if is_term(step):
                run.append(step)
            else:
                draws.append(Draw(DrawKind.BLEND, (step,)))
        if run:
            draws.append(Draw(DrawKind.COMBINE, tuple(run), sign=run[0].blend.sign))
        return draws

    return group


def accumulated(steps: Sequence[PassStep]) -> list[Draw]:
    """accum: every added or subtracted step one ACCUMULATE draw, then one RETURN.

    A step without a map (the ambient of --ambient-first) is accumulated too (it reads 1): GL_RETURN
    replaces the target, so nothing of the light may be blended there before it. The scale-up
    steps become the RETURN's value: glAccum(GL_RETURN, gain) multiplies as it writes.
    """
    draws: list[Draw] = []
    gain, scale_steps = 1.0, []
    after = _after_the_sum(steps)
    steps = steps[:len(steps) - len(after)]
    for step in steps:
        if step.blend in (Blend.ADD, Blend.REVERSE_SUBTRACT):
            weight = max(step.colour)
            colour = tuple(c / weight for c in step.colour) if weight > 0 else (0.0, 0.0, 0.0)
            draws.append(Draw(DrawKind.ACCUMULATE, (step,), sign=step.blend.sign, value=weight, colour=colour))
        elif step.blend is Blend.SCALE_UP:
            gain *= 1.0 + step.colour[0]  # a scale-up colour is grey
            scale_steps.append(step)
        else:
            raise ValueError(f"a {step.blend.value} step cannot be part of one light's accumulation")
    return draws + [Draw(DrawKind.RETURN, tuple(scale_steps), value=gain)] + one_step_a_draw(after)


def _after_the_sum(steps: Sequence[PassStep]) -> list[PassStep]:
    """A highlight's steps from its first SQUARE or TINT on: they act on the clamped sum N.H, so
    they are drawn on the target after the sum is made (blend draws), whatever the strategy."""
    for index, step in enumerate(steps):
        if step.blend in (Blend.SQUARE, Blend.TINT):
            return list(steps[index:])
    return []


def one_draw_a_light(kind: DrawKind) -> Callable[[Sequence[PassStep]], list[Draw]]:
    """dot3 / shader: all the light's terms in one draw, where its first term was; other steps stay blends.

    The other steps keep their places: before it the ambient of --ambient-first (which then is not
    inside the light's clamp: A + max(0, L.N), not max(0, A + L.N)), after it the scale-ups.
    """

    def group(steps: Sequence[PassStep]) -> list[Draw]:
        terms = tuple(step for step in steps if is_term(step))
        powers = _after_the_sum(steps) if kind is DrawKind.SHADER else []
        draws: list[Draw] = []
        for step in steps:
            if powers and (step.blend is Blend.CLAMP or any(step is power for power in powers)):
                continue  # the shader's highlight clamps N.H at 0, squares and tints in its one pass
            if not is_term(step):
                draws.append(Draw(DrawKind.BLEND, (step,)))
            elif step is terms[0]:
                draws.append(_dot3_draw(terms) if kind is DrawKind.DOT3 else _shader_draw(terms, powers))
        return draws

    return group


def _shader_draw(terms: tuple[PassStep, ...], powers: Sequence[PassStep]) -> Draw:
    """The SHADER draw; for a highlight its squarings and its Cl Cs too: max(0, N.H)^n Cl Cs in float,
    in the one pass (value: n, colour: Cl Cs as the TINT step has it); the scale-ups stay blends."""
    squares = [step for step in powers if step.blend is Blend.SQUARE]
    tints = [step for step in powers if step.blend is Blend.TINT]
    if not tints:
        return Draw(DrawKind.SHADER, terms)
    return Draw(DrawKind.SHADER, terms + tuple(squares) + tuple(tints), value=2.0 ** len(squares), colour=tints[0].colour)


def signed_weights(terms: Sequence[PassStep]) -> list[list[float]]:
    """w[axis][channel] = L_axis x (Cl Cd)_channel, from the terms.

    A term on map 2 axis + side (side 1: the negative half) with blend sign s adds s |Li| Cl Cd Ni+-,
    and Ni- = -Ni where it is not 0, so its weight on the signed Ni is s (+1 or -1 by side) times its
    colour; both terms of an axis carry the same weight (either may be skipped).
    """
    weights = [[0.0] * 3 for _ in range(3)]
    for step in terms:
        axis, side = divmod(step.map_index, 2)
        sign = step.blend.sign * (1 if side == 0 else -1)
        weights[axis] = [sign * c for c in step.colour]
    return weights


def _dot3_draw(terms: tuple[PassStep, ...]) -> Draw:
    """The DOT3 draw: the light direction and Cl Cd are what the terms' weights factor into.

    Every channel's weights are L times that channel's Cl Cd, and L is a unit vector, so each
    channel's length is its Cl Cd and the brightest channel's direction is L.
    """
    weights = signed_weights(terms)
    lengths = [math.sqrt(sum(weights[axis][channel] ** 2 for axis in range(3))) for channel in range(3)]
    brightest = max(range(3), key=lambda channel: lengths[channel])
    if lengths[brightest] == 0:
        return Draw(DrawKind.DOT3, terms, colour=(0.0, 0.0, 0.0))
    light = tuple(weights[axis][brightest] / lengths[brightest] for axis in range(3))
    return Draw(DrawKind.DOT3, terms, colour=tuple(lengths), light=light)


@dataclass(frozen=True)
class Strategy:
    """One way of getting a light's terms to the framebuffer.

    group_light: a light's drawn steps (in plan order) into draws. order_matters: whether the
    order of the terms can change the image (only where partial sums are clamped: the 8-bit
    framebuffer of blend and multitex). rgb_normal_map: needs the (N + 1) / 2 map beside the six.
    scaled_plan: its partial sums are held in a range that clamps whatever the target, so the plan
    must be scaled against saturation (accum's accumulation buffer holds [-1, 1]).
    """

    name: str
    summary: str
    era: str
    group_light: Callable[[Sequence[PassStep]], list[Draw]]
    order_matters: bool = True
    rgb_normal_map: bool = False
    scaled_plan: bool = False
    texture_units: int = MAX_TEXTURE_UNITS  # the units a draw may combine (multitexN: N; the shader sizes its arrays by it)

    def light_draws(self, plan: Sequence[PassStep]) -> tuple[list[list[Draw]], list[Draw]]:
        """The draws of each light (as light_groups orders them) and of the global steps after them."""
        groups, tail = light_groups(plan)
        return [self.group_light(group) for group in groups], one_step_a_draw(tail)

    def draws(self, steps: Sequence[PassStep]) -> list[Draw]:
        """The executor's `draws`: the steps of one target (one light's, the global ones, or with one
        light all of them) as this strategy's draws, each light's grouped, the global steps blends."""
        groups, tail = light_groups(steps)
        return [draw for group in groups for draw in self.group_light(group)] + one_step_a_draw(tail)

    def draw_count(self, plan: Sequence[PassStep]) -> int:
        """How many draws the plan takes (a RETURN counted as one)."""
        lights, tail = self.light_draws(plan)
        return sum(len(draws) for draws in lights) + len(tail)

    def strip_length(self, plan: Sequence[PassStep]) -> int:
        """The states a strip of this strategy's draws shows: each draw's, and with several lights
        each light's sum into the image."""
        lights = len(light_groups(plan)[0])
        return self.draw_count(plan) + (lights if lights > 1 else 0)

    def plan_scaled(self, precision: PrecisionModel) -> bool:
        """Whether the plan for this precision must be scaled against saturation (plan_passes' target_clamps)."""
        return self.scaled_plan or precision.target.clamps


STRATEGIES: dict[str, Strategy] = {strategy.name: strategy for strategy in (
    Strategy("blend", "each term one pass, blended ONE, ONE: added, or reverse-subtracted, additive passes first",
             "EXT_blend_subtract (1995), OIM (1999)", one_step_a_draw),
    Strategy("accum", "each term drawn into the colour buffer and added to a 16-bit signed accumulation buffer "
             "with glAccum(GL_ACCUM, +-w), then GL_RETURN: order no longer matters",
             "OpenGL 1.0 (1992)", accumulated, order_matters=False, scaled_plan=True),
    Strategy("multitex2", "two texture units a pass, same-sign terms summed by the texture combiners "
             "(8 bits, clamped to [0, 1] at each stage), the passes blended", "ARB_texture_env_combine, TNT (1998-2001)",
             combined(2), texture_units=2),
    Strategy("multitex4", "the same with four texture units", "GeForce 3 register combiners (2001)", combined(4), texture_units=4),
    Strategy("dot3", "one pass of DOT3_RGB: the (N + 1) / 2 RGB normal map dotted with the light as a colour, "
             "4((r - .5)(lr - .5) + ...) clamped, times Cl Cd", "EXT/ARB_texture_env_dot3 (2000-2001)",
             one_draw_a_light(DrawKind.DOT3), order_matters=False, rgb_normal_map=True),
    Strategy("shader", "one pass that samples the six maps and sums them in float, clamped at 0 once",
             "fragment programs (2002-)", one_draw_a_light(DrawKind.SHADER), order_matters=False),
)}
DEFAULT_STRATEGY = "blend"


def combine_colours(draw: Draw, precision: PrecisionModel) -> list[tuple[float, float, float]]:
    """The colour of each unit of a COMBINE draw as the GPU gets it (8 bits where the precision says so)."""
    return [_as_given(step.colour, precision) for step in draw.steps]


def accumulate_colour(draw: Draw, precision: PrecisionModel) -> tuple[float, float, float]:
    """The colour of an ACCUMULATE draw's colour-buffer pass, as the GPU gets it."""
    return _as_given(draw.colour, precision)


def shader_map_colours(draw: Draw, precision: PrecisionModel) -> list[tuple[float, float, float]]:
    """The signed colour of each of the six maps in a SHADER draw: +colour added, -colour subtracted, 0 absent."""
    colours = [(0.0, 0.0, 0.0)] * 6
    for step in filter(is_term, draw.steps):  # a highlight's squarings and tint are not maps
        colours[step.map_index] = tuple(step.blend.sign * c for c in _as_given(step.colour, precision))
    return colours


def is_highlight(draw: Draw) -> bool:
    """A SHADER draw of a highlight: N.H's terms, its squarings and Cl Cs (not a light's L.N)."""
    return draw.kind is DrawKind.SHADER and draw.steps[-1].blend is Blend.TINT


def shader_tint(draw: Draw, precision: PrecisionModel) -> tuple[float, float, float]:
    """Cl Cs of a SHADER highlight draw, as the GPU gets it."""
    return _as_given(draw.colour, precision)


def dot3_light_colour(draw: Draw, precision: PrecisionModel) -> tuple[float, float, float]:
    """The light as DOT3 takes it: (L + 1) / 2 as a colour, 8 bits where the precision rounds colours."""
    return _as_given(tuple((c + 1.0) / 2.0 for c in draw.light), precision)


def dot3_colour(draw: Draw, precision: PrecisionModel) -> tuple[float, float, float]:
    """Cl Cd of a DOT3 draw as its second stage multiplies by it."""
    return _as_given(draw.colour, precision)


def _as_given(colour: Sequence[float], precision: PrecisionModel) -> tuple[float, float, float]:
    if precision.quantised_colour:
        return tuple(colour_8bit(c) for c in colour)
    return tuple(float(c) for c in colour)
