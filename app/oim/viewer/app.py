"""`oim view`: the interactive viewer (moderngl-window's glfw window, an imgui-bundle interface).

The loop draws only when something changed (input, an animation, a load or bake finishing) and
otherwise sleeps in glfw.wait_events_timeout, so an idle viewer uses almost no CPU.
Loading and unwrapping run on a worker thread (xatlas in its own child process, as always); the
GPU half of a bake runs on this thread (GL contexts are per thread), its CPU half on the worker.
"""

from __future__ import annotations

import os
import sys
import time
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path


from oim.errors import OimError
from oim.viewer.file_browser import FileBrowser, native_dialog_available
from oim.viewer.jobs import BackgroundJobs
from oim.viewer.keymap import binding_for
from oim.viewer.panes import PaneRenderer
from oim.viewer.tour_control import ViewerTour


def check_display() -> None:
    """A window needs a display; say how to do without one (exit code 2 via OimError)."""
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise OimError("no display (neither DISPLAY nor WAYLAND_DISPLAY is set): render headless with `oim shot`, "
                       "or run the viewer on a virtual screen with `xvfb-run -a oim view`")


class Viewer(BackgroundJobs, PaneRenderer):
    def __init__(self, model: str | None = None, size: tuple[int, int] = (1280, 720), visible: bool = True,
                 map_size: int | None = None, simplify: int | None = None, scene: str | None = None,
                 crease_deg: float | None = None, tour=None, max_faces: int | None = None,
                 unwrap_timeout_s: float | None = None, supersample: bool = False, look: dict | None = None, state=None):
        check_display()
        import glfw
        import moderngl
        from imgui_bundle import imgui
        from moderngl_window.context.glfw.window import Window

        from oim.core.metrics import HEAT_BACKGROUND, HEAT_RAMP
        from oim.gl.programs import load_program
        from oim.viewer.imgui_renderer import ImguiRenderer
        from oim.session import ViewerState

        self.glfw, self.imgui, self.moderngl = glfw, imgui, moderngl
        try:
            self.window = Window(title="OIM viewer", size=size, gl_version=(3, 3), vsync=False, resizable=True,
                                 visible=visible, samples=0)
        except Exception as error:
            raise OimError(f"cannot open a window ({error}); try `oim shot`, or `xvfb-run -a oim view`") from None
        self.ctx = self.window.ctx
        self.window.exit_key = None  # Esc is ours: it closes what is open (keymap.py)
        self.window.fullscreen_key = None  # F11 is a row of the key map like every other key
        self.state = state if state is not None else ViewerState()  # `oim view --state`: a saved view (viewer_for_state)
        if map_size:
            self.state.map_size = map_size
        else:
            self.state.map_size_by_need = True
        if crease_deg is not None:
            self.state.crease_deg = crease_deg
        if look:
            self.state.start_as(**look)
        self.imgui_context = imgui.create_context()
        io = imgui.get_io()
        io.set_ini_filename("")  # no imgui.ini next to wherever the user started us
        from oim.viewer.fonts import load_ui_font

        self.ui_font = load_ui_font(imgui)
        self.ui_renderer = ImguiRenderer(self.ctx)
        self._ui_scale = 1.0
        self._scale_ui_for_dpi()
        # One program per way of showing a pane (0 one image, 1 wipe, 2 heatmap): no branch per pixel.
        self.pane_programs = [load_program(self.ctx, "pane.glsl", {"RAMP_SIZE": len(HEAT_RAMP), "SHOW": show}) for show in range(3)]
        for program in self.pane_programs:
            for unit, sampler in enumerate(("left_image", "right_image")):
                if sampler in program:
                    program[sampler].value = unit
        heatmap = self.pane_programs[2]
        heatmap["ramp"].write((HEAT_RAMP / 255.0).astype("f4").tobytes())
        heatmap["background"].value = (HEAT_BACKGROUND / 255.0,) * 3
        self.pane_vaos = [self.ctx.vertex_array(program, []) for program in self.pane_programs]
        self._timer_query = self.ctx.query(time=True)  # made once: no GL object is created per frame
        from oim.gl.error_reduction import ErrorReduction

        self.error_reduction = ErrorReduction(self.ctx)  # the live error figures, reduced on the GPU
        self.profile_parts = False  # --benchmark: finish and time each part of a frame
        self.part_samples: dict[str, list[float]] = {}
        self.worker = ThreadPoolExecutor(max_workers=1, thread_name_prefix="oim-load")
        self.scene = None  # SceneRenderer of the current model
        self.full_plan = ()  # this frame's plan before the user's choices (pass switches, pass k of n)
        self.thumbnails = None  # SceneRenderer at thumbnail size, for the pass strip
        self.prepared = None
        self.maps = None
        self.loading: Future | None = None
        self.loading_path: str | None = None
        self.baking: Future | None = None
        self.error_message = ""
        self.status_message = ""
        self.notice_message = ""  # what loading repaired, a fallback atlas, a larger map than asked: one line each (amber bar)
        self.facing_note = ""  # the facing-away warning in the notice, while the view on screen earns it
        self._facing_looks = None  # the model, camera and lighting it was measured for
        self.show_help = False
        self.close_popups = False  # Esc: close imgui's open menus and popups in the next frame
        self.include_ui_in_screenshots = False
        self.pane_errors: dict[str, tuple[float, float]] = {}
        self.errors_of = None  # the maps the pane errors were last measured with
        self.pane_times: dict[str, float] = {}
        self._errors_version = -1
        self._errors_time = 0.0
        self._last_change = time.perf_counter()
        self._seen_version = -1
        self._drawn_version = -1
        self._redraw_frames = 2
        self._drag = None  # what the current mouse drag does: "orbit", "pan", "light", "wipe", "ui"
        self._last_time = time.perf_counter()
        self.frame_ms = 0.0
        self._thumb_targets: list = []
        self.strip_labels = None  # a strategy's pass strip: (label, sign) a draw; None: the plan's passes
        self._thumb_shows = None  # what the pass strip last drew: re-drawn only when that changes
        self.thumbnail_renders = 0  # how often the strip was drawn (the tests count them)
        self._thumb_time = 0.0
        self._map_images: list = []
        self.recent = self._read_recent()
        self.state.simplify = simplify
        self.tour = ViewerTour(self)
        self.probe = None  # the PixelProbe of state.probe, measured with the last frame drawn
        self.probe_gpu = None  # the OIM pane's own pixel there, to show that the replay matches it
        self._live_probe = None
        self._queued_open = None  # ("model", path) or ("scene", name, keep_pitch), opened when the current load ends
        self._text_scale = 1.0
        self.file_browser = FileBrowser.remembered()  # File > Open when no native dialog tool is installed
        # The model options of `oim view`, as `oim shot` takes them (None: the pipeline's default).
        self.load_options = {k: v for k, v in (("max_faces", max_faces), ("unwrap_timeout_s", unwrap_timeout_s)) if v is not None}
        self.supersample = supersample
        self.reference_scene = None  # the original surface, when the maps are baked high-to-low
        self.wireframe_overlay = None  # made when the wireframe is first turned on
        self._connect_events()
        if scene:
            self.open_scene(scene, keep_pitch=bool(look) or state is not None)  # `oim view` chose the pitch: the user's, or the scene's default
        else:
            self.open_model(model)
        if tour is not None:
            self.tour.start(tour)

    # --- frames ------------------------------------------------------------------------------

    def request_redraw(self, frames: int = 2) -> None:
        # ImGui settles a frame after the input that changed it, so draw a couple.
        self._redraw_frames = max(self._redraw_frames, frames)

    def needs_redraw(self) -> bool:
        return (self._redraw_frames > 0 or self.state.version != self._drawn_version or self.state.sweep
                or self.loading is not None or self.baking is not None
                or self.tour.moving)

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
        self._poll_background_work()
        now = time.perf_counter()
        if self.state.version != self._seen_version:
            self._seen_version, self._last_change = self.state.version, now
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
        self.ctx.screen.use()
        self.ctx.viewport = (0, 0, fb_width, fb_height)
        self.ctx.clear(0.11, 0.11, 0.12)
        frame = None
        if self.scene is not None:
            frame = self._render_panes()
        part = time.perf_counter()
        imgui.new_frame()
        from oim.viewer import ui

        ui.draw(self, frame)
        imgui.render()
        part = self._part_done("UI built", part)
        if include_ui:
            self.ui_renderer.render(imgui.get_draw_data())
            self._part_done("UI drawn", part)
        self._drawn_version = self.state.version
        self._redraw_frames = max(self._redraw_frames - 1, 0)
        self.frame_ms = (time.perf_counter() - start) * 1e3
    # --- input -------------------------------------------------------------------------------

    def _connect_events(self) -> None:
        window = self.window
        window.key_event_func = self.on_key
        window.mouse_position_event_func = self.on_mouse_move
        window.mouse_drag_event_func = self.on_mouse_drag
        window.mouse_press_event_func = self.on_mouse_press
        window.mouse_release_event_func = self.on_mouse_release
        window.mouse_scroll_event_func = self.on_scroll
        window.unicode_char_entered_func = self.on_char
        window.resize_func = lambda width, height: (self.state.changed(), self.request_redraw())
        self.glfw.set_drop_callback(window._window, lambda _window, paths: self.on_files_dropped(list(paths)))

    def _pixel(self, x: float, y: float) -> tuple[float, float]:
        """Window coordinates (top-left origin) to framebuffer pixels (bottom-left origin, as GL)."""
        scale = self.window.buffer_size[0] / max(self.window.size[0], 1)
        return x * scale, self.window.buffer_size[1] - y * scale

    def pane_at(self, x: float, y: float) -> int | None:
        px, py = self._pixel(x, y)
        for index, (rx, ry, rw, rh) in enumerate(self.pane_rects()):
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
        pane_size = self._pane_size()
        if self._drag == "orbit":
            self.state.orbit(dx, dy)
        elif self._drag == "pan":
            self.state.pan(dx * scale, dy * scale, pane_size[1])
        elif self._drag == "light":
            self.state.drag_light(dx * scale, dy * scale, pane_size)
        elif self._drag == "probe" and self.pane_at(x, y) is not None:
            self._place_probe(x, y, self.pane_at(x, y))
        elif self._drag == "wipe":
            rx, _, rw, _ = self.pane_rects()[0]
            self.state.wipe_position = min(max((self._pixel(x, y)[0] - rx) / rw, 0.02), 0.98)
            self.state.changed()

    def _place_probe(self, x: float, y: float, pane: int) -> None:
        """The probe at this window point, as fractions of the pane (so every pane shows the same pixel)."""
        from oim.viewer.probe_panel import probe_position

        rect = self.pane_rects()[pane]
        px, py = self._pixel(x, y)
        self.state.probe = probe_position(rect, px - rect[0], rect[1] + rect[3] - py)
        self.state.changed()

    def _near_divider(self, x: float) -> bool:
        rx, _, rw, _ = self.pane_rects()[0]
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
        imgui_key = _imgui_key(imgui, keys, key)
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
        """Scale the whole interface (text, widgets, panel, strip) for a projector: 1 to 3."""
        scale = min(max(round(scale * 4) / 4, 1.0), 3.0)
        if scale == self._text_scale:
            return
        style = self.imgui.get_style()
        style.scale_all_sizes(scale / self._text_scale)
        style.font_scale_main = scale
        self._ui_scale *= scale / self._text_scale
        self._text_scale = scale
        self.state.changed()

    @property
    def text_scale(self) -> float:
        return self._text_scale

    @property
    def ui_scale(self) -> float:
        return self._ui_scale

    def _scale_ui_for_dpi(self) -> None:
        """HiDPI: scale ImGui's sizes and fonts by the monitor's content scale."""
        try:
            scale = max(self.glfw.get_window_content_scale(self.window._window))
        except Exception:
            scale = 1.0
        self._ui_scale = scale if scale > 0 else 1.0
        style = self.imgui.get_style()
        if self._ui_scale != 1.0:
            style.scale_all_sizes(self._ui_scale)
            style.font_scale_dpi = self._ui_scale

    def close(self) -> None:
        self.worker.shutdown(wait=False, cancel_futures=True)
        self._release_probe()
        for scene in (self.scene, self.thumbnails, self.reference_scene):
            if scene is not None:
                scene.release()
        for target in self._thumb_targets:
            target.release()
        self.error_reduction.release()
        if self.wireframe_overlay is not None:
            self.wireframe_overlay.release()
        self.ui_renderer.release()
        self.imgui.destroy_context(self.imgui_context)
        self.window.destroy()

def _imgui_key(imgui, keys, key):
    table = {keys.TAB: imgui.Key.tab, keys.LEFT: imgui.Key.left_arrow, keys.RIGHT: imgui.Key.right_arrow,
             keys.UP: imgui.Key.up_arrow, keys.DOWN: imgui.Key.down_arrow, keys.ENTER: imgui.Key.enter,
             keys.BACKSPACE: imgui.Key.backspace, keys.DELETE: imgui.Key.delete, keys.ESCAPE: imgui.Key.escape,
             keys.HOME: imgui.Key.home, keys.END: imgui.Key.end, keys.A: imgui.Key.a, keys.C: imgui.Key.c,
             keys.V: imgui.Key.v, keys.X: imgui.Key.x, keys.Z: imgui.Key.z}
    return table.get(key)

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
