"""Specular highlights from the same six maps: Blinn-Phong's max(0, N.H)^n Cl Cs (GL-free).

With a directional light and an infinite viewer the half vector H = normalize(L + V) is one vector
a frame, so N.H = sum_i Hi Ni is lit exactly as L.N is: one more group of passes over the six maps,
white, additive first, into a target of its own (the 8-bit clamp gives max(0, N.H)). The exponent
n = 2^k is k squaring passes, as 1999 GL did it: the target copied to a texture and drawn with
glBlendFunc(GL_DST_COLOR, GL_ZERO), d <- d x d. Then one pass times Cl Cs (DST_COLOR, ZERO with a
constant colour), and the result added, clamped at 0, to the diffuse sum.

Where N.L < 0 but N.H > 0 (the light behind the surface, the viewer in front) OIM draws the
highlight; so does the reference here, which computes the formula above and no self-shadowing
step. The largest highlight there is sin(theta / 2)^n, theta the angle between L and V
(self_shadow_bound): below half an 8-bit LSB unless the light is nearly behind the surface.

Each squaring doubles N.H's relative error (d(x^2)/x^2 = 2 dx/x), so an error of e in N.H becomes
about n x^(n-1) e in x^n, largest n e at the highlight's centre, and every squaring's rounding adds
half an LSB that the later squarings amplify too (precision_bound_lsb). At 8 bits a highlight of
n = 32 has levels 1/255 of N.H apart becoming steps of up to 32/255: it bands.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from oim.errors import OimError

MAX_SHININESS = 128
SHININESS_VALUES = tuple(2**k for k in range(8))  # 1, 2, 4, ... 128: a whole number of squarings


def shininess_error(value: int) -> str:
    """'' for a valid shininess, else why not (one line)."""
    if value not in SHININESS_VALUES:
        return (f"shininess must be a power of two from 1 to {MAX_SHININESS} (OIM raises N.H to it by squaring "
                f"passes, one per doubling), got {value}")
    return ""


def squarings(shininess: int) -> int:
    """k with 2^k = shininess."""
    error = shininess_error(shininess)
    if error:
        raise OimError(error)
    return int(shininess).bit_length() - 1


@dataclass(frozen=True)
class Specular:
    """The specular material: Cs and the Blinn-Phong exponent. Cs all zero turns specular off."""

    colour: tuple[float, float, float] = (0.0, 0.0, 0.0)
    shininess: int = 32

    def __post_init__(self) -> None:
        squarings(self.shininess)  # raises the one-line error
        if len(self.colour) != 3 or not all(math.isfinite(c) and c >= 0 for c in self.colour):
            raise OimError(f"specular colour must be three finite numbers not below 0, got {self.colour}")

    @property
    def on(self) -> bool:
        return any(c > 0 for c in self.colour)


OFF = Specular()


def half_vector(light: Sequence[float], viewer: Sequence[float]) -> tuple[float, float, float]:
    """H = normalize(L + V), both unit and pointing away from the surface. L = -V (no half vector)
    gives V's perpendicular nearest L, which lights nothing anyway: N.H^n there is 0 where N.V > 0."""
    total = [float(a) + float(b) for a, b in zip(light, viewer)]
    length = math.sqrt(sum(c * c for c in total))
    if length < 1e-12:
        return (0.0, 0.0, 0.0)
    return tuple(c / length for c in total)  # type: ignore[return-value]


def viewer_direction(eye: Sequence[float], target: Sequence[float]) -> tuple[float, float, float]:
    """The infinite viewer's V (world space): from the target towards the eye, unit."""
    direction = [float(e) - float(t) for e, t in zip(eye, target)]
    length = math.sqrt(sum(c * c for c in direction))
    return tuple(c / length for c in direction)  # type: ignore[return-value]


def blinn_phong(normals: np.ndarray, lights: Sequence[tuple[Sequence[float], Sequence[float]]],
                material: Sequence[float], viewer: Sequence[float], specular: Specular,
                ambient: Sequence[float] = (0.0, 0.0, 0.0)) -> np.ndarray:
    """The float reference (..., 3): sum over lights of max(0, L.N) Cl Cd + max(0, N.H)^n Cl Cs,
    plus Ca Cd; unit normals (..., 3), directions in the normals' space. No self-shadowing step."""
    normals = np.asarray(normals, dtype=np.float64)
    cd, cs = np.asarray(material, np.float64), np.asarray(specular.colour, np.float64)
    colour = np.zeros(normals.shape[:-1] + (3,)) + np.asarray(ambient, np.float64) * cd
    for direction, light_colour in lights:
        cl = np.asarray(light_colour, np.float64)
        h = np.asarray(half_vector(direction, viewer))
        colour += np.maximum(normals @ np.asarray(direction, np.float64), 0.0)[..., None] * cl * cd
        if specular.on:
            with np.errstate(under="ignore"):  # a small N.H to the 128th is below the smallest double: 0
                colour += (np.maximum(normals @ h, 0.0) ** specular.shininess)[..., None] * cl * cs
    return colour


def self_shadow_bound(light: Sequence[float], viewer: Sequence[float], shininess: int) -> float:
    """The largest max(0, N.H)^n over unit N with N.L <= 0: sin(theta / 2)^n, theta = angle(L, V).

    H is theta / 2 from L, so the N nearest H with N.L <= 0 is 90 - theta / 2 from H. What a
    self-shadowing reference (N.L > 0 times the highlight) would remove and OIM does not.
    """
    cosine = max(-1.0, min(1.0, sum(float(a) * float(b) for a, b in zip(light, viewer))))
    return math.sin(math.acos(cosine) / 2.0) ** shininess


def precision_bound_lsb(precision: str, shininess: int, specular_peak: float = 1.0, half_vector_error_lsb: float | None = None) -> float:
    """The worst error of OIM's highlight, in LSB of the image, over any unit normal (docs/precision.md).

    e0, the error of N.H before squaring: at 8bit the diffuse group's arithmetic for a unit white
    vector (three passes: 0.5 fragment + 0.5 |Hi| map each, the sum of |Hi| at most sqrt 3) ~ 2.4
    LSB; at 16f the 8-bit maps' 0.5 sum |Hi| plus half-float roundings; at 32f ~0. Each squaring
    x -> x^2 turns an error e into at most 2 e (x <= 1) and rounds once (0.5 at 8 bits), so after k:
    e_k <= 2^k e0 + (2^k - 1) 0.5 (8bit). The pass times Cl Cs (<= 1 at 8 bits; `specular_peak`,
    the largest channel) scales it and rounds once more; the sum into the image adds nothing at
    8 bits (integers).
    """
    n = int(shininess)
    if precision == "8bit":
        e0 = 1.5 + 0.5 * math.sqrt(3) + 0.01 if half_vector_error_lsb is None else half_vector_error_lsb
        return specular_peak * (n * e0 + 0.5 * (n - 1)) + 0.5 + 0.5
    if precision == "16f":
        e0 = 0.5 * math.sqrt(3) + 12 * 0.125 if half_vector_error_lsb is None else half_vector_error_lsb
        # half floats near 1 step by 2^-11 (0.125 LSB); each squaring rounds once more
        return specular_peak * (n * e0 + 0.125 * (n - 1)) + 0.5 + 0.125
    # 32f: float maps and target; accum's 16-bit buffer holds N.H to 2^-15 a pass (three passes)
    return specular_peak * n * 3 * 255 / 2**15 + 0.5 + 1e-3
