"""The tour's numbers and settings of a specular highlight (issue 25): read from the frame's plan,
so the viewer and the exported page print the same."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any


def shininess_setting(value: Any) -> int:
    """A step's `shininess`: a power of two from 1 to 128 (one squaring pass per doubling)."""
    from oim.core.lighting.specular import shininess_error

    error = "" if isinstance(value, int) and not isinstance(value, bool) else f"must be a whole number, got {value!r}"
    error = error or shininess_error(value).replace("shininess must be", "must be")
    if error:
        raise ValueError(error)
    return value


def highlight_values(plan, shown, triple: Callable, term: Callable) -> dict[str, str]:
    """Light 1's highlight: H from its N.H passes (|Hi| on the map of Hi's sign), n from its
    squarings, Cs from its tint; empty when specular is off. triple, term: the equations' formats."""
    from oim.core.lighting.passes import SPECULAR, Blend

    group = [step for step in plan if step.light == SPECULAR]
    if not group:
        return {}
    half = [0.0, 0.0, 0.0]
    for step in group:
        if step.map_index is not None and step.blend is Blend.ADD:
            axis, side = divmod(step.map_index, 2)
            half[axis] = step.colour[0] * (1 if side == 0 else -1)
    shininess = 2 ** sum(1 for step in group if step.blend is Blend.SQUARE)
    tint = max((max(step.colour) for step in group if step.blend is Blend.TINT), default=0.0)
    return {"half": triple(half), "shininess": str(shininess),
            "squarings": str(sum(1 for step in shown if step.light == SPECULAR and step.blend is Blend.SQUARE)),
            "band": f"{255 * tint * (1 - (254 / 255) ** shininess):.1f}",
            "nh_sum": " ".join(term(step, half) for step in shown if step.light == SPECULAR and step.map_index is not None) or "0"}
