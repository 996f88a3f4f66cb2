"""The small values the viewer's parts share (app.py builds them once and hands each part the ones it
needs): the messages shown over the panes, when to draw again, and the interface's scale."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field


@dataclass
class Messages:
    """What the viewer tells the user, one line or a few: an error (a red bar: a bad file, the previous
    model stays loaded), a notice (amber: what loading repaired, a fallback atlas, a larger map than
    asked, a view facing away), and the status in the menu bar (loading, baking, saved)."""

    error: str = ""
    notice: str = ""
    status: str = ""
    facing_note: str = ""  # the facing-away warning in the notice, while the view on screen earns it


@dataclass
class Redraw:
    """The loop draws only when something changed: `frames` still to draw, and when the picture last
    changed (the error figures, thumbnails and tour figures wait until it settles)."""

    frames: int = 2
    last_change: float = field(default_factory=time.perf_counter)

    def request(self, frames: int = 2) -> None:
        # ImGui settles a frame after the input that changed it, so draw a couple.
        self.frames = max(self.frames, frames)

    def settling(self, seconds: float = 0.15) -> bool:
        """Whether the picture changed in the last `seconds` (a drag, a sweep)."""
        return time.perf_counter() - self.last_change < seconds


# The largest text size that leaves every label, slider value and table column whole beside panes
# still worth looking at (the fit check, tests/test_viewer.py, measured 2.0 at 1280 x 720 and cuts
# above it); a larger window allows more, up to 3.
FITTING_SCALE_AT_720P, LARGEST_TEXT_SCALE = 2.0, 3.0


def largest_text_scale(window_size: tuple[int, int]) -> float:
    width, height = window_size
    fitting = FITTING_SCALE_AT_720P * min(width / 1280, height / 720)
    return max(1.0, min(LARGEST_TEXT_SCALE, math.floor(fitting * 4) / 4))


@dataclass
class UiScale:
    """The interface's scale: the monitor's content scale times the text size a presenter chose (1 to 3)."""

    dpi: float = 1.0
    text: float = 1.0

    @property
    def ui(self) -> float:
        return self.dpi * self.text

    def set_text(self, scale: float, style, largest: float = LARGEST_TEXT_SCALE) -> bool:
        """Scale the whole interface (text, widgets, panel, strip) for a projector, 1 to `largest`; whether it changed."""
        scale = min(max(round(scale * 4) / 4, 1.0), largest)
        if scale == self.text:
            return False
        style.scale_all_sizes(scale / self.text)
        style.font_scale_main = scale
        self.text = scale
        return True
