"""The OIM pass plan: plain data that the GPU executor, the CPU emulator and the UI all read.

L.N = sum_i Li Ni, and each signed Ni = Ni+ - Ni- with Ni+- = clamp(+-Ni, 0, 1) (Equation 3 of the
draft). So a light component Li contributes |Li| Ni+ and -|Li| Ni- when Li > 0, and the opposite when
Li < 0: one additive and one subtractive pass per non-zero component, each drawing the mesh with
one map times the colour |Li| Cl Cd. Drawing every additive pass before any subtractive one lets the
fixed-point framebuffer's clamp at 0, applied as each subtraction lands, yield max(0, L.N).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Sequence

AXES = "xyz"
# Map index 2*axis + side, side 0 for the positive half (Ni+), 1 for the negative half (Ni-).
MAP_NAMES = ("Nx+", "Nx-", "Ny+", "Ny-", "Nz+", "Nz-")

RGB = tuple[float, float, float]


class Blend(enum.Enum):
    """The blend equation of a pass; the blend function is always ONE, ONE."""

    ADD = "add"  # framebuffer + fragment
    REVERSE_SUBTRACT = "reverse-subtract"  # framebuffer - fragment

    @property
    def sign(self) -> int:
        return 1 if self is Blend.ADD else -1


class PassOrder(enum.Enum):
    ADDITIVE_FIRST = "additive-first"  # correct: the clamp at 0 acts once, at the end
    NAIVE = "subtractive-first"  # for teaching: early subtractions clamp at 0 and are lost


@dataclass(frozen=True)
class PassStep:
    """One rendering pass of the mesh: framebuffer <- framebuffer +- map * colour."""

    map_index: int  # index into MAP_NAMES
    colour: RGB  # premultiplied |Li| Cl Cd
    blend: Blend
    reason: str

    @property
    def map_name(self) -> str:
        return MAP_NAMES[self.map_index]


def plan_passes(
    light_dir_object: Sequence[float],
    light_colour: Sequence[float] = (1.0, 1.0, 1.0),
    material_colour: Sequence[float] = (1.0, 1.0, 1.0),
    order: PassOrder = PassOrder.ADDITIVE_FIRST,
) -> list[PassStep]:
    """The ordered passes that light a surface from `light_dir_object` (object space, unit length).

    A zero component gives no pass. Within each group the passes go x, y, z.
    """
    if len(light_dir_object) != 3 or not all(math.isfinite(c) for c in light_dir_object):
        raise ValueError(f"light direction must be three finite numbers, got {tuple(light_dir_object)}")
    base = tuple(float(cl) * float(cd) for cl, cd in zip(light_colour, material_colour))
    additive: list[PassStep] = []
    subtractive: list[PassStep] = []
    for axis, component in enumerate(light_dir_object):
        if component == 0:
            continue
        weight = abs(float(component))
        colour: RGB = (weight * base[0], weight * base[1], weight * base[2])
        lit_side = 0 if component > 0 else 1  # the half of the normal that faces the light
        name = f"L{AXES[axis]}={component:+.3f}"
        lit_map, dark_map = MAP_NAMES[2 * axis + lit_side], MAP_NAMES[2 * axis + 1 - lit_side]
        additive.append(PassStep(2 * axis + lit_side, colour, Blend.ADD, f"{name}: add {weight:.3f} {lit_map}"))
        subtractive.append(PassStep(
            2 * axis + 1 - lit_side, colour, Blend.REVERSE_SUBTRACT,
            f"{name}: subtract {weight:.3f} {dark_map}" + (" after the additive passes" if order is PassOrder.ADDITIVE_FIRST else ""),
        ))
    return additive + subtractive if order is PassOrder.ADDITIVE_FIRST else subtractive + additive
