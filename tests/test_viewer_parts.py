"""The viewer's small shared values (oim/viewer/parts.py) against hand-worked figures: the largest text
scale a window allows, the text scale a presenter sets, when to draw again. No window: a stand-in style."""

import time
from types import SimpleNamespace

import pytest

from oim.viewer import parts
from oim.viewer.parts import LARGEST_TEXT_SCALE, Messages, Redraw, UiScale, largest_text_scale


@pytest.mark.parametrize(("size", "scale"), [
    ((1280, 720), 2.0),   # the measured fit: 2.0 x min(1, 1)
    ((1920, 1080), 3.0),  # 2.0 x 1.5
    ((2560, 1440), 3.0),  # 2.0 x 2 = 4, held to the largest, 3
    ((1600, 900), 2.5),   # 2.0 x 1.25
    ((1540, 900), 2.25),  # 2.0 x 1540/1280 = 2.40625: down to the quarter below (rounding would give 2.5)
    ((2560, 800), 2.0),   # the height decides: 2.0 x 800/720 = 2.22
    ((640, 480), 1.0),    # 2.0 x 0.5
    ((320, 240), 1.0),    # 0.5, held to 1
])
def test_the_largest_text_scale_is_the_fit_at_720p_times_the_smaller_ratio_in_quarters(size, scale):
    assert largest_text_scale(size) == scale


class _Style:
    def __init__(self):
        self.factors = []
        self.font_scale_main = 1.0

    def scale_all_sizes(self, factor):
        self.factors.append(factor)


def test_setting_the_text_scale_rounds_to_a_quarter_holds_it_to_1_and_the_largest_and_scales_the_style_by_the_change():
    style = _Style()
    scale = UiScale(dpi=1.5)
    assert (scale.dpi, scale.text, scale.ui) == (1.5, 1.0, 1.5)
    assert scale.set_text(2.15, style) is True  # 8.6 quarters round to 9
    assert (scale.text, style.font_scale_main, style.factors, scale.ui) == (2.25, 2.25, [2.25], 3.375)
    assert scale.set_text(2.2, style) is False  # 8.8 rounds to 9 again: nothing changes
    assert style.factors == [2.25]
    assert scale.set_text(0.3, style) is True  # held to 1
    assert (scale.text, style.font_scale_main, style.factors[-1]) == (1.0, 1.0, 1.0 / 2.25)
    assert scale.set_text(5.0, style) is True  # held to the largest, 3
    assert (scale.text, style.factors[-1]) == (LARGEST_TEXT_SCALE, 3.0)
    assert scale.set_text(2.9, style, largest=2.5) is True  # 3, held to the largest given
    assert (scale.text, style.factors[-1]) == (2.5, 2.5 / 3.0)
    assert UiScale().ui == 1.0


def test_a_redraw_request_keeps_the_larger_count():
    redraw = Redraw()
    assert redraw.frames == 2
    redraw.request(5)
    assert redraw.frames == 5
    redraw.request(1)
    assert redraw.frames == 5
    redraw.frames = 0
    redraw.request()
    assert redraw.frames == 2


def test_the_picture_settles_the_given_seconds_after_it_last_changed(monkeypatch):
    before = time.perf_counter()
    assert before <= Redraw().last_change <= time.perf_counter()
    monkeypatch.setattr(parts, "time", SimpleNamespace(perf_counter=lambda: 10.0))
    redraw = Redraw(last_change=9.9)
    assert redraw.settling() is True  # 0.1 s ago, under 0.15
    assert redraw.settling(0.05) is False
    assert Redraw(last_change=10.0 - 0.125).settling() is True
    assert Redraw(last_change=10.0 - 0.1875).settling() is False
    assert Redraw(last_change=10.0 - 0.25).settling(0.25) is False  # exactly the seconds: settled
    assert Redraw(last_change=10.0 - 0.25).settling(0.5) is True


def test_the_messages_start_empty():
    assert Messages() == Messages("", "", "", "")
    assert (Messages().error, Messages().notice, Messages().status, Messages().facing_note) == ("", "", "", "")
