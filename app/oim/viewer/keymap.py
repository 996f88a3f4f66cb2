"""The viewer's keys as data: each row dispatches a key and documents it (help window, README).

A row is (keys, modifiers, action name, description, handler). The window's key handler looks a
pressed key up here and calls the row's handler with the viewer; the help window lists the rows;
tests/test_project.py checks the README's table against them and tests/test_viewer.py presses
every row's key through the real handler. Mouse gestures are not keys: MOUSE_BINDINGS only documents them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

# How a key's moderngl-window name is written for a reader.
KEY_LABELS = {"ENTER": "Enter", "ESCAPE": "Esc", "SPACE": "Space", "LEFT": "Left", "RIGHT": "Right", "PAGE_UP": "Page Up",
              "PAGE_DOWN": "Page Down", "LEFT_BRACKET": "[", "RIGHT_BRACKET": "]", "EQUAL": "=", "MINUS": "-"}


@dataclass(frozen=True)
class KeyBinding:
    keys: tuple[str, ...]  # moderngl-window key names (window.keys.<name>); any of them
    modifiers: tuple[str, ...]  # "ctrl": held; a row without it answers only when Ctrl is not held
    action: str
    description: str
    handler: Callable

    @property
    def label(self) -> str:
        names = ", ".join(KEY_LABELS.get(key, key.removeprefix("NUMBER_")) for key in self.keys)
        return f"Ctrl + {names}" if "ctrl" in self.modifiers else names


def close_what_is_open(viewer) -> None:
    """Esc closes the open menu, popup, Open dialog, map window or help, the top one first; it
    never quits (a lecturer reaching for Esc to leave a menu keeps the viewer): Ctrl+Q quits."""
    from imgui_bundle import imgui

    state = viewer.state
    if imgui.is_popup_open("", imgui.PopupFlags_.any_popup_id | imgui.PopupFlags_.any_popup_level):
        viewer.ui.close_popups = True  # done inside the next frame, where imgui allows it
    elif viewer.file_browser.is_open:
        viewer.file_browser.is_open = False
    elif state.map_view is not None:
        state.map_view = None
        state.changed()
    elif viewer.ui.show_help:
        viewer.ui.show_help = False


def _toggle(attribute: str):
    def toggle(viewer) -> None:
        setattr(viewer.state, attribute, not getattr(viewer.state, attribute))
        viewer.state.changed()
    return toggle


def _preset(name: str):
    return lambda viewer: viewer.state.view_preset(name)


def _step_pass(delta: int):
    def step(viewer) -> None:
        state = viewer.state
        if viewer.panes.scene is None:
            return
        total = len([s for s in viewer.panes.current_frame()[1] if s.drawn])
        shown = total if state.passes_shown is None else state.passes_shown
        shown = max(0, min(total, shown + delta))
        state.passes_shown = None if shown == total else shown
        state.changed()
    return step


def _while_touring(method: str):
    def act(viewer) -> None:
        if viewer.tour.player is not None:
            getattr(viewer.tour, method)()
    return act


def _skip_animation(viewer) -> None:
    if viewer.tour.player is not None:
        viewer.tour.player.finish_transition()


def _toggle_tour(viewer) -> None:
    viewer.tour.stop() if viewer.tour.player is not None else viewer.tour.start()


def _toggle_help(viewer) -> None:
    viewer.ui.show_help = not viewer.ui.show_help


def _toggle_fullscreen(viewer) -> None:
    viewer.window.fullscreen = not viewer.window.fullscreen


def _text_scale(step: float | None):
    return lambda viewer: viewer.set_text_scale(1.0 if step is None else viewer.text_scale + step)


KEY_MAP: tuple[KeyBinding, ...] = (
    KeyBinding(("R", "ENTER"), (), "reset view", "reset the view", lambda viewer: viewer.state.reset_view()),
    KeyBinding(("NUMBER_1",), (), "front view", "front view", _preset("front")),
    KeyBinding(("NUMBER_1",), ("ctrl",), "back view", "back view", _preset("back")),
    KeyBinding(("NUMBER_3",), (), "right view", "right view", _preset("right")),
    KeyBinding(("NUMBER_3",), ("ctrl",), "left view", "left view", _preset("left")),
    KeyBinding(("NUMBER_7",), (), "top view", "top view", _preset("top")),
    KeyBinding(("NUMBER_7",), ("ctrl",), "bottom view", "bottom view", _preset("bottom")),
    KeyBinding(("NUMBER_0",), (), "three-quarter view", "three-quarter view", _preset("three-quarter")),
    KeyBinding(("L",), (), "light sweep", "light sweep on / off", _toggle("sweep")),
    KeyBinding(("LEFT_BRACKET",), (), "previous pass", "one OIM pass fewer (\"after pass k of n\")", _step_pass(-1)),
    KeyBinding(("RIGHT_BRACKET",), (), "next pass", "one OIM pass more (\"after pass k of n\")", _step_pass(+1)),
    KeyBinding(("W",), (), "wireframe", "wireframe over the per-vertex and OIM panes on / off (the tessellation)", _toggle("wireframe")),
    KeyBinding(("D",), (), "wipe", "wipe (a divider in pane 1) on / off", _toggle("wipe")),
    KeyBinding(("B",), (), "two-sided", "back faces lit too, with the opposite normal, on / off (open surfaces seen from behind)",
               _toggle("two_sided")),
    KeyBinding(("O",), (), "open", "open a model", lambda viewer: viewer.open_file_dialog()),
    KeyBinding(("F12",), (), "screenshot", "save the panes with their captions as a PNG, the view beside it as JSON",
               lambda viewer: viewer.save_screenshot()),
    KeyBinding(("T",), (), "tour", "the teaching tour on / off (Tour menu: another tour file)", _toggle_tour),
    KeyBinding(("RIGHT", "PAGE_DOWN", "SPACE"), (), "tour next", "tour: next step (a presenter's clicker sends these)", _while_touring("next")),
    KeyBinding(("LEFT", "PAGE_UP"), (), "tour back", "tour: previous step", _while_touring("back")),
    KeyBinding(("S",), (), "skip animation", "tour: skip the animation to the step's end", _skip_animation),
    KeyBinding(("P",), (), "probe", "pixel probe on / off; then click a pane: how that pixel was built, pass by pass", _toggle("probing")),
    KeyBinding(("F11",), (), "full screen", "full screen on / off", _toggle_fullscreen),
    KeyBinding(("EQUAL",), ("ctrl",), "larger text", "larger text and UI (for a projector)", _text_scale(0.25)),
    KeyBinding(("MINUS",), ("ctrl",), "smaller text", "smaller text and UI", _text_scale(-0.25)),
    KeyBinding(("NUMBER_0",), ("ctrl",), "normal text", "normal text and UI", _text_scale(None)),
    KeyBinding(("H", "F1"), (), "help", "this help", _toggle_help),
    KeyBinding(("ESCAPE",), (), "close", "close the open menu, popup, dialog or window (never quits)", close_what_is_open),
    KeyBinding(("Q",), ("ctrl",), "quit", "quit (also File > Quit)", lambda viewer: viewer.window.close()),
)

MOUSE_BINDINGS = (
    ("left drag", "orbit the camera"),
    ("Shift + left drag, middle drag", "pan"),
    ("wheel", "zoom"),
    ("right drag, Ctrl + Shift + left drag", "turn the light (virtual trackball)"),
    ("drag the yellow divider", "move the wipe"),
)  # the probe's click is said once, in P's row: "P, then click a pane" here too read as a second meaning of P


def documented_rows() -> list[tuple[str, str]]:
    """(binding, what it does), mouse first: the help window's table and the README's."""
    return list(MOUSE_BINDINGS) + [(row.label, row.description) for row in KEY_MAP]


def binding_for(keys, key, ctrl: bool) -> KeyBinding | None:
    """The row a pressed key (a moderngl-window key code) with Ctrl held or not dispatches to."""
    for row in KEY_MAP:
        if ("ctrl" in row.modifiers) == ctrl and any(getattr(keys, name) == key for name in row.keys):
            return row
    return None


def imgui_key_for(imgui, keys, key):
    """The ImGui key of a moderngl-window key code, for the keys ImGui's own widgets use (text fields, tables)."""
    table = {keys.TAB: imgui.Key.tab, keys.LEFT: imgui.Key.left_arrow, keys.RIGHT: imgui.Key.right_arrow,
             keys.UP: imgui.Key.up_arrow, keys.DOWN: imgui.Key.down_arrow, keys.ENTER: imgui.Key.enter,
             keys.BACKSPACE: imgui.Key.backspace, keys.DELETE: imgui.Key.delete, keys.ESCAPE: imgui.Key.escape,
             keys.HOME: imgui.Key.home, keys.END: imgui.Key.end, keys.A: imgui.Key.a, keys.C: imgui.Key.c,
             keys.V: imgui.Key.v, keys.X: imgui.Key.x, keys.Z: imgui.Key.z}
    return table.get(key)
