"""The interface's font has every character the tour's text uses (ImGui's built-in font draws '?')."""


from required import unavailable

from oim.viewer.fonts import ui_font_path


def _tour_characters() -> set[str]:
    from oim.tour.steps import load_tour

    tour = load_tour()
    text = "".join(f"{step.title}{step.text}{step.equation or ''}{step.try_this or ''}" for step in tour.steps)
    return {character for character in text if ord(character) > 127}


def test_the_ui_font_has_the_tours_symbols(monkeypatch):
    monkeypatch.delenv("OIM_UI_FONT", raising=False)
    path = ui_font_path()
    if path is None:
        unavailable("no DejaVu Sans installed (apt-get install fonts-dejavu-core): the viewer falls back to ImGui's font")
    from fontTools.ttLib import TTFont

    covered = set(map(chr, TTFont(path).getBestCmap()))
    needed = _tour_characters()
    assert {"\u2212", "\u00b7", "\u221a", "\u2211"} & needed  # the tour does use them
    assert needed <= covered, sorted(needed - covered)


def test_an_empty_oim_ui_font_keeps_the_built_in_font(monkeypatch, tmp_path):
    monkeypatch.setenv("OIM_UI_FONT", "")
    assert ui_font_path() is None
    monkeypatch.setenv("OIM_UI_FONT", str(tmp_path / "missing.ttf"))
    assert ui_font_path() is None
