"""Drives a real viewer window (under Xvfb) with synthetic input; prints what it measured as JSON.

Run by tests/test_viewer.py in a child process with a time limit, one scenario per process:
    python tests/viewer_driver.py SCENARIO [OUT.png]
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from oim.viewer.app import Viewer  # noqa: E402


def settle(viewer: Viewer, frames: int = 4) -> None:
    deadline = time.perf_counter() + 90
    while (viewer.panes.scene is None or viewer.jobs.loading is not None or viewer.jobs.baking is not None) and time.perf_counter() < deadline:
        viewer.step(wait=False)
        time.sleep(0.01)
    for _ in range(frames):
        viewer.request_redraw()
        viewer.step(wait=False)
    time.sleep(0.2)  # let the throttled error figures and thumbnails catch up
    for _ in range(2):
        viewer.request_redraw()
        viewer.step(wait=False)


def panes(viewer: Viewer, pixels: np.ndarray) -> list[np.ndarray]:
    """Each pane's pixels (top row first), cut from a window screenshot."""
    height = pixels.shape[0]
    return [pixels[height - (y + h): height - y, x: x + w] for x, y, w, h in viewer.pane_rects()]


def model_brightness(pane: np.ndarray) -> tuple[float, float, float]:
    """Mean brightness of the model's pixels: all, left half, right half (of the model's extent)."""
    grey = pane.astype(float).mean(axis=-1)
    covered = grey > 8
    columns = np.nonzero(covered.any(axis=0))[0]
    middle = (columns.min() + columns.max()) / 2
    cols = np.arange(pane.shape[1])[None, :].repeat(pane.shape[0], 0)
    return float(grey[covered].mean()), float(grey[covered & (cols < middle)].mean()), float(grey[covered & (cols >= middle)].mean())


def centre_of(viewer: Viewer, index: int) -> tuple[float, float]:
    x, y, w, h = viewer.pane_rects()[index]
    scale = viewer.window.buffer_size[0] / viewer.window.size[0]
    return (x + w / 2) / scale, (viewer.window.buffer_size[1] - (y + h / 2)) / scale


def drag(viewer: Viewer, button: int, start: tuple[float, float], delta: tuple[float, float], steps: int = 10) -> None:
    x, y = start
    viewer.on_mouse_press(x, y, button)
    for _ in range(steps):
        dx, dy = delta[0] / steps, delta[1] / steps
        x, y = x + dx, y + dy
        viewer.on_mouse_drag(x, y, dx, dy)
        viewer.step(wait=False)
    viewer.on_mouse_release(x, y, button)


def press(viewer: Viewer, key, ctrl: bool = False) -> None:
    modifiers = viewer.window.modifiers
    modifiers.ctrl = ctrl
    keys = viewer.window.keys
    viewer.on_key(key, keys.ACTION_PRESS, modifiers)
    viewer.on_key(key, keys.ACTION_RELEASE, modifiers)
    modifiers.ctrl = False


def through_transition(viewer: Viewer) -> None:
    deadline = time.perf_counter() + 5
    while viewer.tour.player is not None and viewer.tour.player.transition is not None and time.perf_counter() < deadline:
        viewer.step(wait=False)
    settle(viewer)


def tour_state(viewer: Viewer) -> dict:
    state = viewer.state
    return {"order": state.order.value, "lights": [list(light[0]) for light in state.lights], "panes": state.pane_modes[: state.pane_count],
            "passes_shown": state.passes_shown, "precision": state.precision, "probe": state.probe, "yaw": state.camera.yaw_deg}


def _camera(viewer: Viewer):
    return (round(viewer.state.camera.yaw_deg, 3), round(viewer.state.camera.pitch_deg, 3), viewer.state.camera.target)


def _away_from_presets(viewer: Viewer) -> None:
    viewer.state.reset_view()
    viewer.state.orbit(37, 11)


def _tour_at(index: int, then_next: bool = False):
    def setup(viewer: Viewer) -> None:
        if viewer.tour.player is None:
            viewer.tour.start()
        viewer.tour.go_to(index)
        viewer.tour.player.finish_transition()
        if then_next:
            viewer.tour.next()  # a step whose light turns: a transition runs
    return setup


def _set(attribute: str, value):
    return lambda viewer: setattr(viewer.state, attribute, value)


def _no_setup(viewer: Viewer) -> None:
    pass


# Each action of the key map: (what to set before its key is pressed, what the key must change).
KEY_CHECKS = {
    "reset view": (lambda v: v.state.orbit(40, 12), _camera),
    **{f"{name} view": (_away_from_presets, _camera) for name in ("front", "back", "right", "left", "top", "bottom", "three-quarter")},
    "light sweep": (_set("sweep", False), lambda v: v.state.sweep),
    "previous pass": (_set("passes_shown", None), lambda v: v.state.passes_shown),
    "next pass": (_set("passes_shown", 2), lambda v: v.state.passes_shown),
    "wireframe": (_set("wireframe", False), lambda v: v.state.wireframe),
    "wipe": (_set("wipe", False), lambda v: v.state.wipe),
    "two-sided": (_set("two_sided", False), lambda v: v.state.two_sided),
    "open": (lambda v: setattr(v.file_browser, "is_open", False), lambda v: v.file_browser.is_open),
    "screenshot": (_no_setup, lambda v: sorted(p.name for p in Path.cwd().glob("oim-screenshot-*.png"))),
    "tour": (lambda v: v.tour.stop(), lambda v: v.tour.player is None),
    "tour next": (_tour_at(0), lambda v: v.tour.player.index),
    "tour back": (_tour_at(2), lambda v: v.tour.player.index),
    "skip animation": (_tour_at(3, then_next=True), lambda v: v.tour.player.transition is None),
    "probe": (_set("probing", False), lambda v: v.state.probing),
    "full screen": (_no_setup, lambda v: v.window.fullscreen),
    "larger text": (lambda v: v.set_text_scale(1.0), lambda v: v.text_scale),
    "smaller text": (lambda v: v.set_text_scale(1.5), lambda v: v.text_scale),
    "normal text": (lambda v: v.set_text_scale(2.0), lambda v: v.text_scale),
    "help": (lambda v: setattr(v.ui, "show_help", False), lambda v: v.ui.show_help),
    "close": (lambda v: (setattr(v.file_browser, "is_open", False), setattr(v.ui, "show_help", True)), lambda v: v.ui.show_help),
    "quit": (_no_setup, lambda v: v.window.is_closing),
}


def press_every_key(viewer: Viewer, folder: Path) -> dict:
    """Every key of the key map through the real key handler; what its action changed."""
    import os

    import oim.viewer.app as viewer_module
    from oim.viewer.keymap import KEY_MAP

    os.chdir(folder)  # F12 writes into the current folder
    viewer_module.native_dialog_available = lambda: False  # O opens the in-app browser, never a desktop dialog
    keys, pressed = viewer.window.keys, {}
    for row in KEY_MAP:
        setup, observe = KEY_CHECKS[row.action]
        for name in row.keys:
            setup(viewer)
            before = observe(viewer)
            press(viewer, getattr(keys, name), ctrl="ctrl" in row.modifiers)
            for _ in range(3):
                viewer.step(wait=False)
            after = observe(viewer)
            pressed[f"{row.action}: {row.label} ({name})"] = {"before": repr(before), "after": repr(after), "changed": before != after}
    return pressed


def main(scenario: str, out: str | None) -> dict:
    tour = None
    if scenario == "tour":
        from oim.tour.steps import load_tour

        tour = load_tour()
    viewer = Viewer(None, size=(1280, 720), tour=tour, simplify=500 if scenario == "simplified" else None)
    result: dict = {"scenario": scenario}
    try:
        settle(viewer)
        before = viewer.screenshot_pixels()
        result["pane_std"] = [float(p.std()) for p in panes(viewer, before)]
        result["pane_modes"] = viewer.state.pane_modes[: viewer.state.pane_count]
        shown = panes(viewer, before)
        result["vertex_vs_oim"] = float(np.abs(shown[0].astype(float) - shown[1]).mean())
        result["oim_vs_reference"] = float(np.abs(shown[1].astype(float) - shown[2]).mean())
        result["errors"] = {k: list(v) for k, v in viewer.panes.pane_errors.items()}
        if scenario == "light":
            result["before"] = model_brightness(panes(viewer, before)[1])
            drag(viewer, 2, centre_of(viewer, 1), (80, 0))  # right drag to the right
            settle(viewer)
            result["after"] = model_brightness(panes(viewer, viewer.screenshot_pixels())[1])
            result["light"] = list(viewer.state.light_world)
        elif scenario == "camera":
            yaw = viewer.state.camera.yaw_deg
            drag(viewer, 1, centre_of(viewer, 0), (150, 40))
            settle(viewer)
            after = viewer.screenshot_pixels()
            result["yaw_change"] = viewer.state.camera.yaw_deg - yaw
            result["changed"] = [float(np.abs(a.astype(float) - b).mean()) for a, b in zip(panes(viewer, before), panes(viewer, after))]
        elif scenario == "passes":
            keys = viewer.window.keys
            modifiers = viewer.window.modifiers
            for _ in range(5):  # "[" five times: after pass 1 of 6
                viewer.on_key(keys.LEFT_BRACKET, keys.ACTION_PRESS, modifiers)
                viewer.on_key(keys.LEFT_BRACKET, keys.ACTION_RELEASE, modifiers)
            settle(viewer)
            after = panes(viewer, viewer.screenshot_pixels())
            result["passes_shown"] = viewer.state.passes_shown
            result["oim_change"] = float(np.abs(after[1].astype(float) - panes(viewer, before)[1]).mean())
            result["vertex_change"] = float(np.abs(after[0].astype(float) - panes(viewer, before)[0]).mean())
        elif scenario == "crease":  # the crease slider's effect: smooth everything, the model reloads
            import trimesh

            coarse = Path(out).with_name("icosphere.obj")  # no normals in the file: 42 degrees between faces
            sphere = trimesh.creation.icosphere(subdivisions=0)  # an icosahedron
            coarse.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in sphere.vertices)
                              + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in sphere.faces))
            viewer.open_model(str(coarse))
            settle(viewer)
            result["vertices_before"] = len(viewer.panes.prepared.model.positions)
            viewer.state.crease_deg = 180.0
            viewer.reload_with_crease()
            settle(viewer)
            result["vertices_after"] = len(viewer.panes.prepared.model.positions)
            result["normals_after"] = viewer.panes.prepared.model.normals_source
        elif scenario == "bad_file":
            bad = Path(out).with_suffix(".ply") if out else Path("/tmp/oim-bad.ply")
            bad.write_bytes(b"this is not a ply file")
            name = viewer.panes.prepared.model.name
            viewer.open_model(str(bad))
            settle(viewer)
            with_ui = viewer.screenshot_pixels(include_ui=True)
            result["error_message"] = viewer.messages.error
            result["model_after"] = viewer.panes.prepared.model.name
            result["model_before"] = name
            result["pane_std_after"] = [float(p.std()) for p in panes(viewer, viewer.screenshot_pixels())]
            top = with_ui[: int(60 * viewer.ui_scale)]
            red = (top[..., 0] > 120) & (top[..., 1] < 60) & (top[..., 2] < 60)
            result["red_error_pixels"] = int(red.sum())
        elif scenario == "browser":
            import oim.viewer.app as viewer_module

            folder = Path(out).parent / "models"
            (folder / "sub").mkdir(parents=True)
            (folder / "notes.txt").write_text("not a model")
            tetra = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"
            (folder / "tetra.obj").write_text(tetra)
            viewer_module.native_dialog_available = lambda: False  # as on a machine without zenity or kdialog
            closed = viewer.screenshot_pixels(include_ui=True)
            viewer.file_browser.enter(folder)
            viewer.open_file_dialog()
            settle(viewer)
            opened = viewer.screenshot_pixels(include_ui=True)
            folders, files = viewer.file_browser.listing()
            result["is_open"] = viewer.file_browser.is_open
            result["listed"] = [f.name for f in folders] + [f.name for f in files]
            result["window_change"] = float(np.abs(opened.astype(float) - closed).mean())
            viewer.open_model(viewer.file_browser.choose(files[0]))  # what Open (or a double click) does
            settle(viewer)
            result["model_after"] = viewer.panes.prepared.model.name
            result["recent"] = viewer.jobs.recent[:1]
            result["remembered"] = str(type(viewer.file_browser).remembered(viewer.file_browser.state_file).folder)
        elif scenario == "fallback":
            import trimesh

            import oim.core.unwrap.atlas as atlas

            crash = [sys.executable, "-c", "import os, signal; os.kill(os.getpid(), signal.SIGSEGV)"]
            atlas._worker_command = lambda *arguments: crash
            dense = Path(out).with_suffix(".ply")
            dense.write_bytes(trimesh.exchange.ply.export_ply(trimesh.creation.icosphere(subdivisions=4)))
            viewer.open_model(str(dense))
            settle(viewer)
            with_ui = viewer.screenshot_pixels(include_ui=True)
            result["notice_message"] = viewer.messages.notice
            result["model_after"] = viewer.panes.prepared.model.name
            result["errors"] = {k: list(v) for k, v in viewer.panes.pane_errors.items()}
            top = with_ui[: int(90 * viewer.ui_scale)]
            amber = (top[..., 0] > 120) & (top[..., 1] > 70) & (top[..., 1] < 120) & (top[..., 2] < 40)
            result["amber_notice_pixels"] = int(amber.sum())
        elif scenario == "repairs":
            from viewer_repairs import repairs

            result.update(repairs(viewer, Path(out).parent))
        elif scenario == "simplified":  # the live figures against oim shot's, on the same frame
            from oim.core.metrics import error_metrics
            from oim.gl.modes import ModeName
            from oim.gl.scene import reference_and_mask

            frame, _ = viewer.panes.current_frame()
            reference, mask = reference_and_mask(viewer.panes.scene, viewer.panes.reference_scene, frame)
            shot = error_metrics(viewer.panes.scene.image(ModeName.OIM, frame), reference, mask)
            result["shot_oim"] = [shot.max_lsb, shot.rmse_lsb]
            result["faces"] = len(viewer.panes.prepared.model.faces)
        elif scenario == "screenshot":
            from oim.compose import save_png

            viewer.state.pane_count = 4
            viewer.state.changed()
            settle(viewer)
            save_png(Path(out), viewer.screenshot_pixels(include_ui=True))
            result["saved"] = out
        elif scenario == "tour":
            keys = viewer.window.keys
            result["counter"] = [viewer.tour.player.counter]
            result["states"] = [tour_state(viewer)]
            scale = viewer.window.buffer_size[0] / viewer.window.size[0]
            result["panel_left"] = viewer.window.buffer_size[0] - round(viewer.panes.panel_width() * scale)
            result["panes_right"] = max(x + w for x, _, w, _ in viewer.pane_rects())
            images = [viewer.screenshot_pixels()]
            for key in (keys.RIGHT, keys.PAGE_DOWN, keys.SPACE):  # steps 2, 3, 4: the clicker's keys too
                press(viewer, key)
                through_transition(viewer)
            result["counter"].append(viewer.tour.player.counter)
            press(viewer, keys.RIGHT)  # step 5: the light turns and the order flips; look half-way
            start = time.perf_counter()
            while time.perf_counter() - start < 0.2:
                viewer.step(wait=False)
            result["midway"] = tour_state(viewer)
            through_transition(viewer)
            result["states"].append(tour_state(viewer))
            result["counter"].append(viewer.tour.player.counter)
            images.append(viewer.screenshot_pixels())
            if out:
                from oim.compose import save_png

                save_png(Path(out), viewer.screenshot_pixels(include_ui=True))
            for key in (keys.LEFT, keys.PAGE_UP, keys.LEFT, keys.LEFT):
                press(viewer, key)
                through_transition(viewer)
            result["counter"].append(viewer.tour.player.counter)
            result["states"].append(tour_state(viewer))
            images.append(viewer.screenshot_pixels())
            result["changed_forward"] = float(np.abs(images[1].astype(float) - images[0]).mean())
            result["changed_back"] = float(np.abs(images[2].astype(float) - images[0]).max())
            bad = Path(out).with_name("bad-tour.toml")
            bad.write_text('[[step]]\ntitle = "x"\ntext = "y"\n[step.set]\nprecision = "12bit"\n')
            viewer.on_files_dropped([str(bad)])  # a teacher's broken tour, dropped on the window
            settle(viewer)
            result["bad_tour_message"] = viewer.messages.error
            result["counter_after_bad_tour"] = viewer.tour.player.counter
            before_tour = viewer.tour.player.before_tour  # the user's view when the tour started
            result["before_tour"] = {"order": before_tour.order.value, "lights": [list(light[0]) for light in before_tour.lights],
                                     "panes": before_tour.pane_modes[: before_tour.pane_count], "passes_shown": before_tour.passes_shown,
                                     "precision": before_tour.precision, "probe": before_tour.probe, "yaw": before_tour.camera.yaw_deg}
            press(viewer, keys.T)  # leave: the user's view comes back
            result["after_leaving"] = tour_state(viewer)
            result["tour_off"] = viewer.tour.player is None
        elif scenario == "probe":
            keys = viewer.window.keys
            press(viewer, keys.P)
            x, y = centre_of(viewer, 1)
            viewer.on_mouse_press(x + 20, y + 40, 1)  # on the bunny's back
            viewer.on_mouse_release(x + 20, y + 40, 1)
            settle(viewer)
            probe = viewer.panes.probe
            result["probing"] = viewer.state.probing
            result["covered"] = probe.covered
            result["passes"] = len(probe.passes)
            result["drawn"] = len([s for s in viewer.panes.current_frame()[0].plan if s.drawn])
            result["oim"], result["gpu"] = list(probe.oim), list(viewer.panes.probe_gpu)
            result["reference"] = list(probe.reference)
            result["camera_yaw_change"] = viewer.state.camera.yaw_deg - 30.0  # a probe click does not orbit
            with_ui = viewer.screenshot_pixels(include_ui=True)
            marker = (with_ui[..., 0] > 240) & (with_ui[..., 1] > 200) & (with_ui[..., 1] < 225) & (with_ui[..., 2] < 90)
            result["marker_pixels_per_pane"] = [int(marker[with_ui.shape[0] - (ry + rh): with_ui.shape[0] - ry, rx: rx + rw].sum())
                                                for rx, ry, rw, rh in viewer.pane_rects()]
            viewer.state.set_light((-0.2, 0.9, 0.4))  # the numbers follow the light
            settle(viewer)
            result["oim_after_light"], result["gpu_after_light"] = list(viewer.panes.probe.oim), list(viewer.panes.probe_gpu)
        elif scenario == "text_scale":
            keys = viewer.window.keys
            before = viewer.pane_rects()[0][2]
            press(viewer, keys.EQUAL, ctrl=True)
            press(viewer, keys.EQUAL, ctrl=True)
            settle(viewer)
            result["scale"] = viewer.text_scale
            result["pane_width"] = [before, viewer.pane_rects()[0][2]]
            viewer.imgui.new_frame()  # the font size of a frame is set when the frame starts
            result["font_size"] = viewer.imgui.get_font_size()
            viewer.imgui.end_frame()
            press(viewer, keys.NUMBER_0, ctrl=True)
            settle(viewer)
            result["scale_reset"] = viewer.text_scale
            result["yaw_after_reset"] = viewer.state.camera.yaw_deg  # Ctrl+0 is not the three-quarter view key
            viewer.window.fullscreen = True  # what F11 toggles (moderngl-window's own key)
            for _ in range(20):
                viewer.step(wait=False)
                time.sleep(0.02)
            result["fullscreen_size"] = list(viewer.window.buffer_size)
        elif scenario == "pixels":
            # The GPU paths (pane programs, heatmap, error reduction) against the straightforward
            # CPU ones on the same frame: the panes as rendered, error_heatmap, error_metrics.
            from oim.core.metrics import error_heatmap, error_metrics
            from oim.gl.modes import ModeName

            strip_before = viewer.panes.thumbnail_renders
            viewer.state.pane_count = 4  # the layout changes, not what the thumbnails show
            viewer.state.heat_full_scale_lsb = 4.0
            viewer.state.changed()
            settle(viewer)
            result["strip_renders_for_layout"] = viewer.panes.thumbnail_renders - strip_before
            shown = panes(viewer, viewer.screenshot_pixels())
            scene = viewer.panes.scene
            reference_target = scene.modes[ModeName.REFERENCE].float_target
            reference = np.clip(reference_target.read()[..., :3], 0, 1)
            mask = reference_target.read_coverage()
            renders = {mode: scene.targets[ModeName(mode)].read()[..., :3] for mode in ("vertex", "oim", "reference")}
            result["pane_differs"] = [int(np.count_nonzero(shown[i] != np.round(renders[m] * 255).astype(np.uint8)))
                                      for i, m in enumerate(("vertex", "oim", "reference"))]
            heat = error_heatmap(renders["oim"], reference, mask, viewer.state.heat_full_scale_lsb)
            result["heatmap_worst_difference"] = int(np.abs(shown[3].astype(int) - heat).max())
            result["heatmap_pixels"] = int(mask.sum())
            result["errors"] = {k: list(v) for k, v in viewer.panes.pane_errors.items()}  # for this layout
            strip_before = viewer.panes.thumbnail_renders
            viewer.state.set_light((-0.5, 0.4, 0.7))
            settle(viewer)
            result["strip_renders_for_light"] = viewer.panes.thumbnail_renders - strip_before
            result["cpu_errors"] = {m: [error_metrics(renders[m], reference, mask).max_lsb, error_metrics(renders[m], reference, mask).rmse_lsb]
                                    for m in ("vertex", "oim")}
        elif scenario == "keys":
            from oim.compose import save_png
            from oim.viewer.keymap import KEY_MAP

            result["title"] = viewer.window.title
            result["unchecked_actions"] = sorted({row.action for row in KEY_MAP} - set(KEY_CHECKS))
            result["pressed"] = press_every_key(viewer, Path(out).parent)
            shots = sorted(Path(out).parent.glob("oim-screenshot-*.png"))
            if shots:
                from PIL import Image

                result["screenshot_size"] = list(Image.open(shots[0]).size)
                result["window_size"] = list(viewer.window.buffer_size)
            save_png(Path(out), viewer.screenshot_pixels(include_ui=True))
        elif scenario == "escape":  # Esc with a menu open closes the menu, not the viewer
            from oim.compose import save_png

            imgui = viewer.imgui
            any_popup = imgui.PopupFlags_.any_popup_id | imgui.PopupFlags_.any_popup_level
            viewer.on_mouse_move(18, 10, 0, 0)
            viewer.on_mouse_press(18, 10, 1)  # on "File" in the menu bar
            for _ in range(3):
                viewer.step(wait=False)
            viewer.on_mouse_release(18, 10, 1)
            for _ in range(3):
                viewer.request_redraw()
                viewer.step(wait=False)
            result["menu_open"] = imgui.is_popup_open("", any_popup)
            save_png(Path(out), viewer.screenshot_pixels(include_ui=True))
            press(viewer, viewer.window.keys.ESCAPE)
            for _ in range(3):
                viewer.request_redraw()
                viewer.step(wait=False)
            result["menu_open_after_esc"] = imgui.is_popup_open("", any_popup)
            result["closing_after_menu_esc"] = viewer.window.is_closing
            import oim.viewer.app as viewer_module

            viewer_module.native_dialog_available = lambda: False
            viewer.open_file_dialog()
            viewer.step(wait=False)
            result["browser_open"] = viewer.file_browser.is_open
            press(viewer, viewer.window.keys.ESCAPE)
            viewer.step(wait=False)
            result["browser_open_after_esc"] = viewer.file_browser.is_open
            press(viewer, viewer.window.keys.ESCAPE)  # nothing open: Esc does nothing
            viewer.step(wait=False)
            result["closing_after_idle_esc"] = viewer.window.is_closing
            press(viewer, viewer.window.keys.Q, ctrl=True)
            result["closing_after_ctrl_q"] = viewer.window.is_closing
        elif scenario == "strategy":  # the Strategy menu's state: the OIM pane, its strip and its probe follow it
            from oim.gl.modes import ModeName
            from oim.gl.probe import probe_frame

            result["strategies"] = {}
            for name in ("accum", "shader"):
                viewer.state.strategy = name
                viewer.state.changed()
                settle(viewer)
                frame, _ = viewer.panes.current_frame()
                pane = panes(viewer, viewer.screenshot_pixels())[1]
                headless = viewer.panes.scene.image_uint8(ModeName.OIM, frame)  # the pane's scene and frame, drawn again
                x, y = headless.shape[1] // 2, headless.shape[0] // 2
                result["strategies"][name] = {
                    "frame_strategy": frame.strategy, "labels": viewer.panes.strip_labels,
                    "pane_vs_headless": float(np.abs(pane.astype(float) - headless[: pane.shape[0], : pane.shape[1]]).max()),
                    "probe_kinds": [step.blend for step in probe_frame(viewer.panes.scene, frame, x, y).passes],
                    "oim_error": list(viewer.panes.pane_errors.get("oim", ()))}
        elif scenario == "menu_click":  # a menu item chosen: the menu closes and the window redraws on that click
            imgui = viewer.imgui
            any_popup = imgui.PopupFlags_.any_popup_id | imgui.PopupFlags_.any_popup_level
            settle(viewer)
            view_x = 18 + imgui.calc_text_size("File")[0] + 2 * imgui.get_style().item_spacing[0]  # "View" in the menu bar
            viewer.on_mouse_move(view_x, 10, 0, 0)
            viewer.on_mouse_press(view_x, 10, 1)
            viewer.step(wait=False)
            viewer.on_mouse_release(view_x, 10, 1)
            while viewer.step(wait=False):  # drawn until the loop has nothing left to draw
                pass
            result["menu_open"] = imgui.is_popup_open("", any_popup)
            # The first item, "1 pane", under the bar: pressed and released between two frames, as a quick click is.
            style = imgui.get_style()
            item_y = imgui.get_frame_height() + style.window_padding[1] + imgui.get_font_size() / 2
            viewer.on_mouse_move(view_x + 10, item_y, 0, 0)
            viewer.step(wait=False)
            viewer.on_mouse_press(view_x + 10, item_y, 1)
            viewer.on_mouse_release(view_x + 10, item_y, 1)
            frames = 0
            while viewer.step(wait=False) and frames < 50:
                frames += 1
            result["frames_after_click"] = frames
            result["pane_count"] = viewer.state.pane_count
            result["menu_open_after_click"] = imgui.is_popup_open("", any_popup)
            # What the last frame drawn put on screen (its draw lists: a menu is a window of its own), against a
            # frame drawn now: the same when nothing stale was left on screen.
            result["lists_on_screen"] = len(imgui.get_draw_data().cmd_lists)
            viewer.request_redraw(1)
            viewer.step(wait=False)
            result["lists_drawn_now"] = len(imgui.get_draw_data().cmd_lists)
        elif scenario == "fit":  # every text of the interface against where it is drawn, at each text size offered
            from oim.compose import save_png
            from oim.viewer.fit import FitCheck
            from oim.viewer.parts import largest_text_scale

            folder = Path(out)
            folder.mkdir(parents=True, exist_ok=True)
            largest = largest_text_scale(viewer.window.size)
            scales = [1.0 + 0.25 * k for k in range(int((largest - 1.0) / 0.25) + 1)]
            result["scales"], result["misfits"] = scales, {}
            settle(viewer)
            for scale in scales:
                for view in ("probe", "tour and help"):
                    if view == "probe":
                        viewer.tour.stop()
                        viewer.ui.show_help = False
                        viewer.state.probe = (0.45, 0.5)
                        viewer.state.passes_shown = 3  # "(a partial sum)" in the OIM pane's caption
                    else:
                        viewer.tour.start()
                        viewer.tour.go_to(4)  # "Why the additive passes come first": text, equation, try-it
                        viewer.tour.player.finish_transition()
                        viewer.ui.show_help = True
                    viewer.set_text_scale(scale)
                    viewer.state.changed()
                    settle(viewer)
                    viewer.ui.fit = FitCheck()
                    pixels = viewer.screenshot_pixels(include_ui=True)
                    pixels = viewer.screenshot_pixels(include_ui=True)  # the second frame: the sizes of the first settled
                    save_png(folder / f"fit-{scale:.2f}-{view.split()[0]}.png", pixels)
                    result["misfits"][f"{scale:g} {view}"] = [str(misfit) for misfit in viewer.ui.fit.misfits]
                    viewer.ui.fit = None
            result["largest_text_scale"] = largest
            press(viewer, viewer.window.keys.EQUAL, ctrl=True)  # Ctrl + = at the largest size stays there
            result["after_one_more_step"] = viewer.text_scale
        elif scenario == "idle":
            import resource

            settle(viewer)
            start_cpu = resource.getrusage(resource.RUSAGE_SELF)
            start = time.perf_counter()
            drawn = 0
            while time.perf_counter() - start < float(out or 10):
                drawn += viewer.step(wait=True)
            end_cpu = resource.getrusage(resource.RUSAGE_SELF)
            used = (end_cpu.ru_utime - start_cpu.ru_utime) + (end_cpu.ru_stime - start_cpu.ru_stime)
            result["cpu_fraction"] = used / (time.perf_counter() - start)
            result["frames_drawn"] = drawn
    finally:
        viewer.close()
    return result


if __name__ == "__main__":
    print(json.dumps(main(sys.argv[1], sys.argv[2] if len(sys.argv) > 2 else None)))
