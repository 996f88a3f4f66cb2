"""`oim view`: the interactive viewer (moderngl-window's glfw window, an imgui-bundle interface).

The loop draws only when something changed (input, an animation, a load or bake finishing) and
otherwise sleeps in glfw.wait_events_timeout, so an idle viewer uses almost no CPU.
Loading and unwrapping run on a worker thread (xatlas in its own child process, as always); the
GPU half of a bake runs on this thread (GL contexts are per thread), its CPU half on the worker.
"""

from __future__ import annotations

import os
import sys
import textwrap
import time
from pathlib import Path

import numpy as np

from oim.errors import OimError
from oim.viewer.file_browser import FileBrowser, native_dialog_available
from oim.viewer.jobs import ModelJobs
from oim.viewer.keymap import binding_for, imgui_key_for
from oim.viewer.panes import PaneRenderer
from oim.viewer.parts import Messages, Redraw, UiScale, largest_text_scale
from oim.viewer.tour_control import ViewerTour


def check_display() -> None:
    """A window needs a display; say how to do without one (exit code 2 via OimError)."""
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise OimError("no display (neither DISPLAY nor WAYLAND_DISPLAY is set): render headless with `oim shot`, "
                       "or run the viewer on a virtual screen with `xvfb-run -a oim view`")


class Viewer:
    """The window shell: it opens the window, builds the parts and hands each what it needs, turns
    input into their calls, and runs the loop. The parts: the jobs (load and bake in the background),
    the panes (what is on screen, drawn and measured), the tour, and the interface (ui.py)."""

    def __init__(self, model: str | None = None, size: tuple[int, int] = (1280, 720), visible: bool = True,
                 map_size: int | None = None, simplify: int | None = None, scene: str | None = None,
                 crease_deg: float | None = None, tour=None, max_faces: int | None = None,
                 unwrap_timeout_s: float | None = None, supersample: bool = False, look: dict | None = None, state=None):
        check_display()
        import glfw
        from imgui_bundle import imgui

        from oim.gl.pane_display import PaneDisplay
        from oim.viewer.fonts import load_ui_font
        from oim.viewer.imgui_renderer import ImguiRenderer
        from oim.viewer.ui import ViewerUI

        self.glfw, self.imgui = glfw, imgui
        self.window = _open_window(size, visible)
        self.ctx = self.window.ctx
        self.state = _starting_state(state, map_size, crease_deg, simplify, look)
        self.imgui_context = imgui.create_context()
        imgui.get_io().set_ini_filename("")  # no imgui.ini next to wherever the user started us
        self.ui_font = load_ui_font(imgui)
        self.ui_renderer = ImguiRenderer(self.ctx)
        self.scale = UiScale(dpi=self._content_scale())
        if self.scale.dpi != 1.0:  # HiDPI: ImGui's sizes and fonts by the monitor's content scale
            imgui.get_style().scale_all_sizes(self.scale.dpi)
            imgui.get_style().font_scale_dpi = self.scale.dpi
        self.messages, self.redraw = Messages(), Redraw()
        self.display = PaneDisplay(self.ctx)
        self.panes = PaneRenderer(self.state, self.window, self.scale, self.messages, self.redraw, self.display, self.ui_renderer)
        # The model options of `oim view`, as `oim shot` takes them (None: the pipeline's default).
        load_options = {k: v for k, v in (("max_faces", max_faces), ("unwrap_timeout_s", unwrap_timeout_s)) if v is not None}
        self.jobs = ModelJobs(self.ctx, self.state, self.messages, self.redraw, self.panes.use_maps, self._set_title,
                              load_options, supersample)
        self.tour = ViewerTour(self.state, self.messages, self.redraw, self.jobs, self.panes)
        self.file_browser = FileBrowser.remembered()  # File > Open when no native dialog tool is installed
        self.ui = ViewerUI(self)
        self.frame_ms = 0.0
        self._seen_version = self._drawn_version = -1
        self._drag: str | None = None  # what the current mouse drag does: "orbit", "pan", "light", "wipe", "probe", "ui"
        self._last_time = time.perf_counter()
        self._connect_events()
        if scene:
            # `oim view` chose the pitch (the user's, a saved view's), or the scene's default
            self.jobs.open_scene(scene, keep_pitch=bool(look) or state is not None)
        else:
            self.jobs.open_model(model)
        if tour is not None:
            self.tour.start(tour)

    def _set_title(self, title: str) -> None:
        self.window.title = title

    def _content_scale(self) -> float:
        try:
            scale = max(self.glfw.get_window_content_scale(self.window._window))
        except Exception:
            return 1.0
        return scale if scale > 0 else 1.0

    # --- the actions the keys, the menus and the tour share ----------------------------------

    def open_model(self, path: str | None) -> None:
        self.jobs.open_model(path)

    def rebake(self) -> None:
        self.jobs.rebake(self.panes.prepared)

    def reload_with_crease(self) -> None:
        self.jobs.reload_with_crease(self.panes.prepared)

    def request_redraw(self, frames: int = 2) -> None:
        self.redraw.request(frames)

    # --- frames ------------------------------------------------------------------------------

    def needs_redraw(self) -> bool:
        return self.redraw.frames > 0 or self.state.version != self._drawn_version or self.state.sweep or self.jobs.busy or self.tour.moving

    def run(self) -> None:
        while not self.window.is_closing:
            self.step()
        self.close()

    def step(self, wait: bool = True) -> bool:
        """Handle events, and draw a frame if anything changed. Returns whether it drew."""
        glfw = self.glfw
        if wait and not self.needs_redraw():
            glfw.wait_events_timeout(0.5)  # sleeps: no busy loop while idle
        else:
            glfw.poll_events()
        self.jobs.poll()
        now = time.perf_counter()
        if self.state.version != self._seen_version:
            self._seen_version, self.redraw.last_change = self.state.version, now
        elapsed, self._last_time = now - self._last_time, now
        if self.state.sweep:
            self.state.advance_sweep(min(elapsed, 0.1))
        self.tour.advance(min(elapsed, 0.1))
        if not self.needs_redraw():
            return False
        self.draw_frame(elapsed)
        self.window.swap_buffers()  # also polls events again
        return True

    def draw_frame(self, elapsed: float = 1 / 60, include_ui: bool = True) -> None:
        start = time.perf_counter()
        imgui = self.imgui
        io = imgui.get_io()
        width, height = self.window.size
        fb_width, fb_height = self.window.buffer_size
        io.display_size = (width, height)
        io.display_framebuffer_scale = (fb_width / max(width, 1), fb_height / max(height, 1))
        io.delta_time = max(elapsed, 1e-4)
        # The state as this frame draws it: a change the interface makes while it is built (a menu
        # item chosen) is drawn by the next frame, so the menu closes and its check mark moves at once.
        version = self.state.version
        self.display.begin_frame((fb_width, fb_height))
        frame = None
        parts = self.panes.parts
        if self.panes.scene is not None:
            frame, rendered = self.panes.render()
            part = time.perf_counter()
            self.tour.measure(frame, rendered)  # last: it may draw the OIM target again
            parts.done("tour figures", part)
        part = time.perf_counter()
        imgui.new_frame()
        self.ui.draw(frame)
        imgui.render()
        part = parts.done("UI built", part)
        if include_ui:
            self.ui_renderer.render(imgui.get_draw_data())
            parts.done("UI drawn", part)
            if self.ui.fit is not None:  # the check mode: every glyph against its clip rectangle
                self.ui.fit.scan(imgui.get_draw_data(), self.ui_renderer.own_texture_ids())
        self._drawn_version = version
        self.redraw.frames = max(self.redraw.frames - 1, 0)
        if io.mouse_released[0] or io.mouse_clicked[0]:  # a click ImGui took this frame: a popup opens or closes next frame
            self.redraw.request(2)
        self.frame_ms = (time.perf_counter() - start) * 1e3

    # --- screenshots -------------------------------------------------------------------------

    def screenshot_pixels(self, include_ui: bool = False) -> np.ndarray:
        """(H, W, 3) uint8 of the window, top row first: the panes, with or without the UI."""
        self.draw_frame(include_ui=include_ui)
        return self.display.read_screen(self.window.buffer_size)

    def panes_with_captions(self) -> np.ndarray:
        """The panes side by side with their captions under them, laid out as `oim shot`'s all.png
        (not the window, whose UI would leave grey where it was)."""
        from oim.compose import labelled_row
        from oim.viewer.captions import pane_caption

        pixels = self.screenshot_pixels(include_ui=False)
        if self.panes.scene is None:
            return pixels
        frame, _ = self.panes.current_frame()
        height = pixels.shape[0]
        rects = self.panes.pane_rects()
        width = min(w for _, _, w, _ in rects)  # the last pane takes the odd pixels: every tile at one size
        # labelled_row's font is width / 32 pixels (at least 12), a character about 0.6 of it: wrapped
        # to the tile, a caption never runs on under the next pane.
        characters = max(16, int(width / (0.6 * max(12, width // 32))))
        tiles = [(pixels[height - (y + h): height - y, x: x + width],
                  [part for line in pane_caption(self.panes, index, frame)[1] for part in textwrap.wrap(line, characters)])
                 for index, (x, y, w, h) in enumerate(rects)]
        return labelled_row(tiles)

    def save_screenshot(self) -> Path:
        from oim.compose import save_png
        from oim.state_file import write_state

        path = Path(f"oim-screenshot-{time.strftime('%Y%m%d-%H%M%S')}.png").resolve()
        save_png(path, self.screenshot_pixels(True) if self.ui.include_ui_in_screenshots else self.panes_with_captions())
        # Beside it, the view as data: `oim shot --state NAME.json` draws these panes again, `oim view --state` opens here.
        maps = self.panes.maps
        write_state(path.with_suffix(".json"), self.state, self.panes.pane_size(), maps.size if maps is not None else self.state.map_size,
                    self.jobs.supersample, path.name, tuple(self.window.size))
        print(f"saved {path} and {path.with_suffix('.json').name}", flush=True)
        self.messages.status = f"saved {path} and {path.with_suffix('.json').name}"
        self.redraw.request()
        return path

    # --- input -------------------------------------------------------------------------------

    def _connect_events(self) -> None:  # the drop callback: glfw's stub types C's (window, count, paths), its wrapper gives (window, paths)
        window = self.window
        window.key_event_func = self.on_key
        window.mouse_position_event_func = self.on_mouse_move
        window.mouse_drag_event_func = self.on_mouse_drag
        window.mouse_press_event_func = self.on_mouse_press
        window.mouse_release_event_func = self.on_mouse_release
        window.mouse_scroll_event_func = self.on_scroll
        window.unicode_char_entered_func = self.on_char
        window.resize_func = self._on_resize
        self.glfw.set_drop_callback(window._window, lambda _window, paths: self.on_files_dropped(list(paths)))  # type: ignore[arg-type, misc]

    def _on_resize(self, width: int, height: int) -> None:  # the largest text size the window fits changed
        self.set_text_scale(self.text_scale)
        self.state.changed()
        self.request_redraw()

    def _pixel(self, x: float, y: float) -> tuple[float, float]:
        """Window coordinates (top-left origin) to framebuffer pixels (bottom-left origin, as GL)."""
        scale = self.window.buffer_size[0] / max(self.window.size[0], 1)
        return x * scale, self.window.buffer_size[1] - y * scale

    def pane_rects(self):
        return self.panes.pane_rects()

    def pane_at(self, x: float, y: float) -> int | None:
        px, py = self._pixel(x, y)
        for index, (rx, ry, rw, rh) in enumerate(self.panes.pane_rects()):
            if rx <= px < rx + rw and ry <= py < ry + rh:
                return index
        return None

    def on_mouse_move(self, x, y, dx, dy) -> None:
        self.imgui.get_io().add_mouse_pos_event(x, y)
        self.request_redraw()

    def on_mouse_press(self, x, y, button) -> None:
        io = self.imgui.get_io()
        io.add_mouse_pos_event(x, y)
        io.add_mouse_button_event({1: 0, 2: 1, 3: 2}.get(button, 0), True)
        self.request_redraw()
        if io.want_capture_mouse:
            self._drag = "ui"
            return
        keys = self.window.modifiers
        pane = self.pane_at(x, y)
        if self.state.probing and button == 1 and pane is not None:
            self._place_probe(x, y, pane)
            self._drag = "probe"
        elif pane == 0 and self.state.wipe and self._near_divider(x):
            self._drag = "wipe"
        elif button == 2 or (button == 1 and keys.ctrl and keys.shift):
            self._drag = "light"  # MeshLab's Ctrl+Shift+left; F3D and most viewers' right drag
        elif button == 3 or (button == 1 and keys.shift):
            self._drag = "pan"
        elif button == 1:
            self._drag = "orbit"

    def on_mouse_release(self, x, y, button) -> None:
        self.imgui.get_io().add_mouse_button_event({1: 0, 2: 1, 3: 2}.get(button, 0), False)
        self._drag = None
        self.request_redraw()

    def on_mouse_drag(self, x, y, dx, dy) -> None:
        self.imgui.get_io().add_mouse_pos_event(x, y)
        self.request_redraw()
        scale = self.window.buffer_size[0] / max(self.window.size[0], 1)
        pane_size = self.panes.pane_size()
        if self._drag == "orbit":
            self.state.orbit(dx, dy)
        elif self._drag == "pan":
            self.state.pan(dx * scale, dy * scale, pane_size[1])
        elif self._drag == "light":
            self.state.drag_light(dx * scale, dy * scale, pane_size)
        elif self._drag == "probe" and (pane := self.pane_at(x, y)) is not None:
            self._place_probe(x, y, pane)
        elif self._drag == "wipe":
            rx, _, rw, _ = self.panes.pane_rects()[0]
            self.state.wipe_position = min(max((self._pixel(x, y)[0] - rx) / rw, 0.02), 0.98)
            self.state.changed()

    def _place_probe(self, x: float, y: float, pane: int) -> None:
        """The probe at this window point, as fractions of the pane (so every pane shows the same pixel)."""
        from oim.core.lighting.probe import probe_position

        rect = self.panes.pane_rects()[pane]
        px, py = self._pixel(x, y)
        self.state.probe = probe_position(rect, px - rect[0], rect[1] + rect[3] - py)
        self.state.changed()

    def _near_divider(self, x: float) -> bool:
        rx, _, rw, _ = self.panes.pane_rects()[0]
        return abs(self._pixel(x, 0)[0] - (rx + self.state.wipe_position * rw)) < 8 * self.ui_scale

    def on_scroll(self, x_offset, y_offset) -> None:
        io = self.imgui.get_io()
        io.add_mouse_wheel_event(x_offset, y_offset)
        self.request_redraw()
        if not io.want_capture_mouse:
            self.state.zoom(y_offset)

    def on_char(self, char: str) -> None:
        self.imgui.get_io().add_input_character(ord(char))
        self.request_redraw()

    def on_key(self, key, action, modifiers) -> None:
        imgui, keys = self.imgui, self.window.keys
        io = imgui.get_io()
        pressed = action == keys.ACTION_PRESS
        imgui_key = imgui_key_for(imgui, keys, key)
        if imgui_key is not None and action in (keys.ACTION_PRESS, keys.ACTION_RELEASE):
            io.add_key_event(imgui_key, pressed)
        io.add_key_event(imgui.Key.mod_ctrl, modifiers.ctrl)
        io.add_key_event(imgui.Key.mod_shift, modifiers.shift)
        io.add_key_event(imgui.Key.mod_alt, modifiers.alt)
        self.request_redraw()
        if not pressed or io.want_text_input:
            return
        row = binding_for(keys, key, bool(modifiers.ctrl))
        if row is not None:
            row.handler(self)

    def on_files_dropped(self, paths: list[str]) -> None:
        if paths:  # a tour file dropped on the window starts that tour
            (self.tour.open_file if str(paths[0]).lower().endswith(".toml") else self.open_model)(str(paths[0]))

    def open_file_dialog(self, tour: bool = False) -> None:
        """imgui-bundle's portable file dialog (zenity, kdialog), else the in-app file browser; `tour`: a tour file."""
        from oim.core.mesh.model import MODEL_EXTENSIONS

        extensions = ("toml",) if tour else MODEL_EXTENSIONS
        if not native_dialog_available():
            self.file_browser.open(extensions, tour)
            self.request_redraw()
            return
        try:
            from imgui_bundle import portable_file_dialogs as pfd

            patterns = " ".join(f"*.{ext}" for ext in extensions)
            chosen = pfd.open_file("Open a tour" if tour else "Open a model", str(self.file_browser.folder),
                                   ["Tours" if tour else "Models", patterns, "All files", "*"]).result()
        except Exception:
            self.file_browser.open(extensions, tour)  # the tool is there but failed: the in-app browser still works
            self.request_redraw()
            return
        if chosen:
            self.file_browser.enter(Path(chosen[0]).parent)
            (self.tour.open_file if tour else self.open_model)(chosen[0])

    # --- text size ---------------------------------------------------------------------------

    def set_text_scale(self, scale: float) -> None:
        """Scale the whole interface (text, widgets, panel, strip) for a projector: 1 to what the window fits."""
        if self.scale.set_text(scale, self.imgui.get_style(), largest_text_scale(self.window.size)):
            self.state.changed()

    @property
    def text_scale(self) -> float:
        return self.scale.text

    @property
    def ui_scale(self) -> float:
        return self.scale.ui

    def close(self) -> None:
        self.jobs.close()
        self.panes.release()
        self.display.release()
        self.ui_renderer.release()
        self.imgui.destroy_context(self.imgui_context)
        self.window.destroy()


def _open_window(size: tuple[int, int], visible: bool):
    from moderngl_window.context.glfw.window import Window

    try:
        window = Window(title="OIM viewer", size=size, gl_version=(3, 3), vsync=False, resizable=True, visible=visible, samples=0)
    except Exception as error:
        raise OimError(f"cannot open a window ({error}); try `oim shot`, or `xvfb-run -a oim view`") from None
    window.exit_key = None  # Esc is ours: it closes what is open (keymap.py)
    window.fullscreen_key = None  # F11 is a row of the key map like every other key
    return window


def _starting_state(state, map_size: int | None, crease_deg: float | None, simplify: int | None, look: dict | None):
    """The state `oim view`'s options ask for (`look`: the light, camera and rendering options), on a
    saved view's `state` if there is one (`oim view --state`, viewer_for_state)."""
    from oim.session import ViewerState

    state = state if state is not None else ViewerState()
    if map_size:
        state.map_size = map_size
    else:
        state.map_size_by_need = True
    if crease_deg is not None:
        state.crease_deg = crease_deg
    if look:
        state.start_as(**look)
    state.simplify = simplify
    return state


def viewer_for_state(saved, size: tuple[int, int] | None = None, **options) -> Viewer:
    """A viewer opened at a saved view (oim.state_file.SavedState): its model, the state's camera,
    lights and options, in a window of the size it was saved from (or `size`)."""
    import copy

    state = copy.deepcopy(saved.state)
    return Viewer(state.model_path, size=size or saved.window_size or (1280, 720), map_size=state.map_size, simplify=state.simplify,
                  scene=state.scene, crease_deg=state.crease_deg, supersample=saved.supersample, state=state, **options)


def run_viewer(model: str | None, map_size: int | None = None, benchmark_frames: int = 0, size=(1280, 720),
               simplify: int | None = None, scene: str | None = None, crease_deg: float | None = None,
               tour=None, **model_options) -> dict | None:
    """model_options: max_faces, unwrap_timeout_s, supersample, as `oim shot` takes them."""
    viewer = Viewer(model, size=size, map_size=map_size, simplify=simplify, scene=scene, crease_deg=crease_deg, tour=tour,
                    **model_options)  # look: the light, camera and rendering options
    if not benchmark_frames:
        viewer.run()
        return None
    from oim.viewer.benchmark import benchmark, benchmark_summary

    result = benchmark(viewer, benchmark_frames)
    print(benchmark_summary(result), file=sys.stderr)
    return result
