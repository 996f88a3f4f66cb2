"""The interface's font: DejaVu Sans, which has the symbols the tour's text uses (− · √ ∑ ...) that
ImGui's built-in ProggyClean lacks (it draws them as '?').

Loaded from the system's font package (Debian's and Ubuntu's fonts-dejavu-core, Fedora's
dejavu-sans-fonts, Arch's ttf-dejavu); without one the built-in font stays, and the symbols show
as '?'. ImGui 1.92 rasterises glyphs as they are first drawn, so no glyph ranges are given.
"""

from __future__ import annotations

import os
from pathlib import Path

UI_FONT_PIXELS = 15.0
FONT_PATHS = (
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",  # Debian, Ubuntu
    "/usr/share/fonts/dejavu-sans-fonts/DejaVuSans.ttf",  # Fedora
    "/usr/share/fonts/TTF/DejaVuSans.ttf",  # Arch
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/local/share/fonts/DejaVuSans.ttf",
)


def ui_font_path() -> Path | None:
    """The first DejaVu Sans found ($OIM_UI_FONT first: another TTF, or an empty value for the built-in font)."""
    chosen = os.environ.get("OIM_UI_FONT")
    if chosen is not None:
        return Path(chosen) if chosen and Path(chosen).is_file() else None
    return next((Path(path) for path in FONT_PATHS if Path(path).is_file()), None)


def load_ui_font(imgui) -> Path | None:
    """Make the UI font ImGui's default (before the first frame); None: the built-in font stays."""
    path = ui_font_path()
    if path is None:
        return None
    try:
        imgui.get_io().fonts.add_font_from_file_ttf(str(path), UI_FONT_PIXELS)
    except Exception:  # an unreadable or damaged file: the built-in font still works
        return None
    return path
