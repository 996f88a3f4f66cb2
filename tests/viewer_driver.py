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

from app.viewer.app import Viewer  # noqa: E402


def settle(viewer: Viewer, frames: int = 4) -> None:
    deadline = time.perf_counter() + 90
    while (viewer.scene is None or viewer.loading is not None or viewer.baking is not None) and time.perf_counter() < deadline:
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


def main(scenario: str, out: str | None) -> dict:
    viewer = Viewer(None, size=(1280, 720), simplify=500 if scenario == "simplified" else None)
    result: dict = {"scenario": scenario}
    try:
        settle(viewer)
        before = viewer.screenshot_pixels()
        result["pane_std"] = [float(p.std()) for p in panes(viewer, before)]
        result["pane_modes"] = viewer.state.pane_modes[: viewer.state.pane_count]
        shown = panes(viewer, before)
        result["vertex_vs_oim"] = float(np.abs(shown[0].astype(float) - shown[1]).mean())
        result["oim_vs_reference"] = float(np.abs(shown[1].astype(float) - shown[2]).mean())
        result["errors"] = {k: list(v) for k, v in viewer.pane_errors.items()}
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
        elif scenario == "bad_file":
            bad = Path(out).with_suffix(".ply") if out else Path("/tmp/oim-bad.ply")
            bad.write_bytes(b"this is not a ply file")
            name = viewer.prepared.model.name
            viewer.open_model(str(bad))
            settle(viewer)
            with_ui = viewer.screenshot_pixels(include_ui=True)
            result["error_message"] = viewer.error_message
            result["model_after"] = viewer.prepared.model.name
            result["model_before"] = name
            result["pane_std_after"] = [float(p.std()) for p in panes(viewer, viewer.screenshot_pixels())]
            top = with_ui[: int(60 * viewer.ui_scale)]
            red = (top[..., 0] > 120) & (top[..., 1] < 60) & (top[..., 2] < 60)
            result["red_error_pixels"] = int(red.sum())
        elif scenario == "simplified":  # the live figures against oim shot's, on the same frame
            from app.core.metrics import error_metrics
            from app.gl.modes import ModeName
            from app.gl.scene import reference_and_mask

            frame, _ = viewer.current_frame()
            reference, mask = reference_and_mask(viewer.scene, viewer.reference_scene, frame)
            shot = error_metrics(viewer.scene.image(ModeName.OIM, frame), reference, mask)
            result["shot_oim"] = [shot.max_lsb, shot.rmse_lsb]
            result["faces"] = len(viewer.prepared.model.faces)
        elif scenario == "screenshot":
            from app.compose import save_png

            viewer.state.pane_count = 4
            viewer.state.changed()
            settle(viewer)
            save_png(Path(out), viewer.screenshot_pixels(include_ui=True))
            result["saved"] = out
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
