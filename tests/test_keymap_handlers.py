"""The key map's handlers (oim/viewer/keymap.py) on a stand-in viewer: what each kind of row does to the
state, worked by hand (tests/test_viewer.py presses every key in the real window)."""

from types import SimpleNamespace

from oim.viewer.keymap import _preset, _step_pass, _text_scale, _toggle, _while_touring
from oim.viewer.tour_values import needed_values, page_marks


class _State(SimpleNamespace):
    def changed(self):
        self.changes = getattr(self, "changes", 0) + 1

    def view_preset(self, name):
        self.preset = name


SCENE = object()


def _viewer(shown=None, drawn=(True, True, False, True), scene=SCENE):
    steps = [SimpleNamespace(drawn=d) for d in drawn]
    return SimpleNamespace(state=_State(passes_shown=shown, sweep=False), text_scale=1.5, scales=[],
                           panes=SimpleNamespace(scene=scene, current_frame=lambda: (None, steps)),
                           tour=SimpleNamespace(player=None, calls=[]))


def test_a_toggle_flips_its_attribute_and_marks_the_state_changed():
    viewer = _viewer()
    _toggle("sweep")(viewer)
    assert viewer.state.sweep is True and viewer.state.changes == 1
    _toggle("sweep")(viewer)
    assert viewer.state.sweep is False and viewer.state.changes == 2


def test_a_preset_and_the_text_scale_keys():
    viewer = _viewer()
    _preset("back")(viewer)
    assert viewer.state.preset == "back"
    viewer.set_text_scale = viewer.scales.append
    _text_scale(0.25)(viewer)
    _text_scale(-0.25)(viewer)
    _text_scale(None)(viewer)
    assert viewer.scales == [1.75, 1.25, 1.0]


def test_stepping_the_passes_counts_the_drawn_ones_and_holds_to_0_and_all():
    viewer = _viewer()  # three drawn passes, all shown (None)
    _step_pass(-1)(viewer)
    assert viewer.state.passes_shown == 2 and viewer.state.changes == 1
    _step_pass(+1)(viewer)
    assert viewer.state.passes_shown is None  # all three again
    _step_pass(+1)(viewer)
    assert viewer.state.passes_shown is None and viewer.state.changes == 3
    viewer.state.passes_shown = 1
    _step_pass(-1)(viewer)
    assert viewer.state.passes_shown == 0
    _step_pass(-1)(viewer)
    assert viewer.state.passes_shown == 0
    viewer.state.passes_shown = 0
    _step_pass(+1)(viewer)
    assert viewer.state.passes_shown == 1
    idle = _viewer(scene=None)
    _step_pass(-1)(idle)
    assert idle.state.passes_shown is None and not hasattr(idle.state, "changes")


def test_the_tour_keys_act_only_while_a_tour_plays():
    viewer = _viewer()
    viewer.tour.next = lambda: viewer.tour.calls.append("next")
    _while_touring("next")(viewer)
    assert viewer.tour.calls == []
    viewer.tour.player = object()
    _while_touring("next")(viewer)
    assert viewer.tour.calls == ["next"]


def test_no_step_needs_no_figures():
    assert needed_values(None) == frozenset() and page_marks(None) == {}
    assert needed_values(SimpleNamespace(equation="")) == frozenset() and page_marks(SimpleNamespace(equation="")) == {}
