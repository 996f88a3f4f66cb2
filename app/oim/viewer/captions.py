"""What each pane's caption says (drawn over the pane, and under it in an F12 screenshot)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

from oim.core.metrics import vertex_below_oim_estimate
from oim.session import HEATMAP_OF, PANE_LABELS

if TYPE_CHECKING:
    from oim.core.lighting.passes import PassStep
    from oim.gl.modes import Frame
    from oim.session import ViewerState


class CaptionedPanes(Protocol):
    """What a caption reads of the panes (panes.py's PaneRenderer): the state, this frame's plan
    before the user's choices, and the live error figures."""

    state: ViewerState
    full_plan: tuple[PassStep, ...]
    pane_errors: dict[str, tuple[float, float]]


def pass_count_line(panes: CaptionedPanes, frame: Frame) -> str:
    """"4 of 6 passes shown": stepping ("after pass k of n") or switching passes off hides passes
    that the plan draws; "skipped" is said only of passes the plan itself skips."""
    planned = panes.full_plan or frame.plan
    drawable = sum(1 for step in planned if step.drawn)
    shown = sum(1 for step in frame.plan if step.drawn)
    skipped = len(planned) - drawable
    line = f"{shown} of {drawable} passes shown" + (f", {skipped} skipped by the plan" if skipped else "")
    if panes.state.strategy != "blend":
        from oim.core.lighting.strategies import STRATEGIES

        draws = STRATEGIES[panes.state.strategy].draw_count(frame.plan)
        line = f"{panes.state.strategy}: {draws} draw{'' if draws == 1 else 's'}; " + line
    return line


def pane_caption(panes: CaptionedPanes, index: int, frame: Frame) -> tuple[list[str], list[str]]:
    """(the modes pane `index` shows, its caption lines): the mode, its live error, the heatmap's scale, the passes."""
    state = panes.state
    if index == 0 and state.wipe:
        names = [PANE_LABELS[m] for m in state.wipe_modes]
        modes = list(state.wipe_modes)
        lines = [f"{names[0]}  |  {names[1]}"]
    else:
        modes = [state.pane_modes[index]]
        lines = [PANE_LABELS[modes[0]]]
    for mode in modes:
        key = HEATMAP_OF.get(mode, mode)
        if key == "reference":
            lines.append("(float, the reference; shown at 8 bits)")
        elif key in panes.pane_errors:
            worst, rmse = panes.pane_errors[key]
            partial = " (a partial sum)" if key == "oim" and state.passes_shown is not None else ""
            lines.append(f"{key}: max {worst:.2f}  RMSE {rmse:.2f} LSB{partial}")
            below_estimate = vertex_below_oim_estimate(rmse, state.precision) if key == "vertex" else None
            lines += below_estimate or []
    if any(mode in HEATMAP_OF for mode in modes):
        lines.append(f"black 0, white >= {state.heat_full_scale_lsb:g} LSB")
    if "oim" in modes or (index == 0 and state.wipe):
        lines.append(pass_count_line(panes, frame))
    return modes, lines
