"""CPU models of every strategy's draws: the arithmetic of each era on the texels a pixel reads.

The same inputs as oim.core.lighting.emulate: texels (6, ...) map values (Nx+ ... Nz-), a precision
model; dot3 also reads the RGB normal map, normal_texels (3, ...) values of (N + 1) / 2. At 8 bits a
fixed-point value is kept in whole LSB, as the emulator keeps it, so these are bit-exact with the
GL versions (shaders/strategy_*.glsl) wherever the exact value is not within float32 rounding of a
rounding boundary; docs/strategies.md has the formula of each draw and where it comes from.

`StrategyCpuBackend` is the executor's CPU back end for a strategy's draws: the executor groups
the lights, sums them and resolves, for every strategy alike.
"""

from __future__ import annotations

from typing import Iterator, Sequence

import numpy as np

from oim.core.lighting.emulate import CpuBackend, CpuTarget
from oim.core.lighting.executor import Recorder, execute
from oim.core.lighting.passes import PassStep
from oim.core.lighting.precision import PrecisionModel, TargetFormat, quantise_unorm8
from oim.core.lighting.strategies import (
    ACCUM_ONE, Draw, DrawKind, Strategy, accumulate_colour, combine_colours, dot3_colour, dot3_light_colour,
    is_highlight, shader_map_colours, shader_tint,
)


def rgb_normal_map(normals: np.ndarray, map_dtype: str = "f1") -> np.ndarray:
    """The RGB normal map (3, ...) that DOT3 reads, from unit normals (..., 3): (N + 1) / 2.

    "f1": 8-bit unorm, round(255 (N + 1) / 2) / 255, so a component's error is 0.5/255 in the map
    and 1/255 in N (signed data in 8 bits: twice the OIM maps' 1/510); N = 0 is not a level (127.5
    rounds to even, 128). "f2" / "f4": half or single float.
    """
    encoded = np.moveaxis((np.asarray(normals, dtype=np.float64) + 1.0) / 2.0, -1, 0)
    if map_dtype == "f1":
        return quantise_unorm8(encoded)
    return encoded.astype(np.float16 if map_dtype == "f2" else np.float32).astype(np.float64)


def stored_rgb_normal_map(normals: np.ndarray, map_dtype: str = "f1") -> np.ndarray:
    """The RGB normal map (3, S, S) as the GPU stores it: uint8 for "f1", float16 / float32 else."""
    values = rgb_normal_map(normals, map_dtype)
    if map_dtype == "f1":
        return np.round(values * 255).astype(np.uint8)
    return values.astype(np.float16 if map_dtype == "f2" else np.float32)


class StrategyCpuBackend(CpuBackend):
    """The CPU back end of a strategy's draws (Draw objects): BLEND draws as CpuBackend's passes,
    the others by their era's arithmetic. The accumulation buffer (accum) is whole steps of
    1 / ACCUM_ONE, emptied by each GL_RETURN, so each light starts from an empty one."""

    def __init__(self, texels: np.ndarray, precision: PrecisionModel, half_rounding: str = "toward-zero",
                 normal_texels: np.ndarray | None = None):
        super().__init__(texels, precision, half_rounding)
        self.normal_texels = normal_texels
        self.accumulation = np.zeros(self.texels.shape[1:] + (3,), dtype=np.int64)

    def draw(self, draw, target: CpuTarget) -> None:
        if isinstance(draw, tuple) or draw.kind is DrawKind.BLEND:
            super().draw(draw if isinstance(draw, tuple) else draw.steps, target)
        elif draw.kind is DrawKind.ACCUMULATE:
            self.accumulation = self.accumulation + draw.sign * _accumulated(draw, self.texels, self.precision, self.store)
        elif draw.kind is DrawKind.RETURN:
            returned = self.accumulation / ACCUM_ONE * draw.value
            target.clamped = "at 0" if (returned < 0).any() else ""
            if self.fixed_point:
                target.clamped = target.clamped or ("at 1" if (returned > 1).any() else "")
                target.values = np.round(quantise_unorm8(returned) * 255).astype(np.int64)
            else:
                target.values = self.store(np.maximum(returned, 0.0)).astype(self.storage)
            self.accumulation = np.zeros_like(self.accumulation)
        else:
            fragment = draw.sign * _fragment(draw, self.texels, self.precision, self.normal_texels)
            target.clamped = ""
            with np.errstate(under="ignore"):
                if self.fixed_point:
                    values = self._clamp(target.values + fragment.astype(np.int64), target)
                else:
                    values = self.store(target.values.astype(np.float64) + self.store(np.abs(fragment)) * np.sign(fragment))
            target.values = np.broadcast_to(values, target.values.shape).astype(self.storage)

    def read_accumulation(self) -> np.ndarray:
        """The accumulation buffer's signed value (..., 3), A / ACCUM_ONE."""
        return self.accumulation / ACCUM_ONE


def _fragment(draw: Draw, texels: np.ndarray, precision: PrecisionModel, normal_texels) -> np.ndarray:
    """The non-negative fragment (..., 3) a COMBINE, SHADER or DOT3 draw writes: whole LSB at 8 bits."""
    fixed = precision.target is TargetFormat.RGBA8
    if draw.kind is DrawKind.COMBINE:
        products = [_map(texels, step) * np.asarray(colour, dtype=np.float32)
                    for step, colour in zip(draw.steps, combine_colours(draw, precision))]
        if not fixed:  # float stages: the sum as a fragment program computes it, unclamped
            return sum(products)
        stage = np.zeros(products[0].shape)
        for product in products:  # each stage stored in 8 bits and clamped to [0, 1]
            stage = np.clip(np.round(stage + product * 255.0), 0.0, 255.0)
        return stage
    if draw.kind is DrawKind.SHADER:
        colours = shader_map_colours(draw, precision)
        total = sum(texels[index][..., None] * np.asarray(colours[index], dtype=np.float32) for index in range(6))
        total = np.maximum(total, 0.0)  # the light's clamp at 0, once
        if is_highlight(draw):  # max(0, N.H)^n Cl Cs, squared in float32 as the shader squares
            power = total[..., :1].astype(np.float32)
            with np.errstate(under="ignore"):  # as the GPU flushes it: 0
                for _ in range(int(draw.value).bit_length() - 1):
                    power = power * power
                total = power * np.asarray(shader_tint(draw, precision), dtype=np.float32)
        return np.round(total * 255.0) if fixed else total
    if draw.kind is DrawKind.DOT3:
        if normal_texels is None:
            raise ValueError("the dot3 strategy needs the RGB normal map's texels (normal_texels)")
        normal = np.moveaxis(np.asarray(normal_texels, dtype=np.float64), 0, -1)
        light = np.asarray(dot3_light_colour(draw, precision), dtype=np.float32)
        dot = 4.0 * ((normal - 0.5) * (light - 0.5)).sum(-1)  # DOT3_RGB
        if fixed:  # the combiner's result clamped to [0, 1] and stored in 8 bits
            dot = np.round(np.clip(dot, 0.0, 1.0) * 255.0) / 255.0
        product = np.maximum(dot, 0.0)[..., None] * np.asarray(dot3_colour(draw, precision), dtype=np.float32)
        return np.round(product * 255.0) if fixed else product
    raise ValueError(f"no fragment for a {draw.kind.value} draw")


def _accumulated(draw: Draw, texels: np.ndarray, precision: PrecisionModel, store) -> np.ndarray:
    """round(w x c x ACCUM_ONE), c the colour buffer after the term's pass, in float32 as the GL step computes it."""
    (step,) = draw.steps
    fragment = _map(texels, step) * np.asarray(accumulate_colour(draw, precision), dtype=np.float32)
    colour_buffer = quantise_unorm8(fragment) if store is None else store(fragment)
    scale = np.float32(np.float32(draw.value) * np.float32(ACCUM_ONE))
    return np.round(colour_buffer.astype(np.float32) * scale).astype(np.int64)


def _map(texels: np.ndarray, step: PassStep) -> np.ndarray:
    """What the step's map reads (..., 1); a step without a map reads 1."""
    return np.ones(texels.shape[1:] + (1,)) if step.map_index is None else texels[step.map_index][..., None]


def model_draws(
    draws: Sequence[Draw], texels: np.ndarray, precision: PrecisionModel, *, normal_texels: np.ndarray | None = None,
    initial: np.ndarray | None = None, half_rounding: str = "toward-zero",
) -> Iterator[np.ndarray]:
    """Yield what each draw leaves (..., 3): the target, or after an ACCUMULATE the accumulation buffer.

    The target starts at `initial` (values as yielded, k/255 for fixed point) or 0; the accumulation
    buffer at 0. The accumulation buffer is yielded as its signed value, A / ACCUM_ONE.
    """
    backend = StrategyCpuBackend(texels, precision, half_rounding, normal_texels)
    target = backend.target(precision.target)
    if initial is not None:
        backend.load(target, np.asarray(initial, dtype=np.float64) + np.zeros(target.values.shape))
    for draw in draws:
        backend.draw(draw, target)
        yield backend.read_accumulation() if draw.kind is DrawKind.ACCUMULATE else backend.read(target)


def emulate_strategy(strategy: Strategy, plan: Sequence[PassStep], texels: np.ndarray, precision: PrecisionModel, *,
                     normal_texels: np.ndarray | None = None, half_rounding: str = "toward-zero",
                     recorder: Recorder | None = None) -> np.ndarray:
    """The 8-bit image (..., 3), as floats k/255, that `strategy` gives for this plan and these texels:
    the executor on the strategy's CPU back end, with the strategy's draws (for blend, emulate_oim)."""
    backend = StrategyCpuBackend(texels, precision, half_rounding, normal_texels)
    return execute(plan, backend, precision.target, recorder, draws=strategy.draws)
