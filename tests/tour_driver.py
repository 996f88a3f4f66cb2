"""Drives the viewer's tour in a real window (under Xvfb); prints what the panel said as JSON.

Run by tests/test_viewer_tour.py in a child process with a time limit, one scenario per process:
    python tests/tour_driver.py SCENARIO [OUT_DIR]
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from viewer_driver import settle, through_transition  # noqa: E402

from oim.tour.steps import equation_fields, load_tour  # noqa: E402
from oim.viewer.app import Viewer  # noqa: E402
from oim.viewer.tour_panel import live_values, measuring, panel_equation  # noqa: E402

LOOK = {"lights": [((0.3, 0.5, 0.8), (1.0, 1.0, 1.0))], "intensity": 1.0, "ambient": (0.0, 0.0, 0.0), "yaw_deg": 30.0,
        "precision": "8bit", "filtering": "bilinear", "wireframe": False}


def until_measured(viewer: Viewer, seconds: float = 120) -> None:
    """Frames until the panel's figures are this model's (loads, bakes and the first measurement done)."""
    settle(viewer)
    deadline = time.perf_counter() + seconds
    while measuring(viewer) is not None and time.perf_counter() < deadline:
        viewer.request_redraw()
        viewer.step(wait=False)
        time.sleep(0.02)


def panel(viewer: Viewer) -> dict:
    frame = viewer.panes.current_frame()[0] if viewer.panes.scene is not None else None
    text, notes = panel_equation(viewer, frame)
    step = viewer.tour.player.step
    values = live_values(viewer, frame) if measuring(viewer) is None else {}
    return {"title": step.title, "text": text, "notes": notes, "measuring": measuring(viewer),
            "missing": [name for name in equation_fields(step.equation) if name not in values], "values": values,
            "probe_gpu": None if viewer.panes.probe_gpu is None else [float(c) for c in viewer.panes.probe_gpu]}


def shot(viewer: Viewer, path: Path) -> None:
    from oim.compose import save_png

    save_png(path, viewer.screenshot_pixels(include_ui=True))


def main(scenario: str, out: str | None) -> dict:
    folder = Path(out) if out else None
    result: dict = {"scenario": scenario}
    if scenario == "pitch":  # `oim view --scene terrain --pitch 55`, and without --pitch
        for name, look in (("given", {**LOOK, "pitch_deg": 55.0}), ("default", None)):
            viewer = Viewer(None, size=(640, 360), scene="terrain", look=look)
            try:
                settle(viewer)
                result[name] = viewer.state.camera.pitch_deg
            finally:
                viewer.close()
        return result
    viewer = Viewer(None, size=(1280, 720), tour=load_tour())
    player = viewer.tour.player
    try:
        until_measured(viewer)
        if scenario == "every step":
            result["steps"] = []
            for index in range(len(player.tour.steps)):
                viewer.tour.go_to(index)
                through_transition(viewer)
                until_measured(viewer)
                result["steps"].append(panel(viewer))
        elif scenario == "terrain loading":
            terrain = next(index for index, step in enumerate(player.tour.steps) if step.title.startswith("The terrain never needs"))
            viewer.tour.go_to(terrain - 1)
            until_measured(viewer)
            result["before"] = panel(viewer)
            viewer.tour.go_to(terrain)
            viewer.request_redraw()
            viewer.step(wait=False)
            result["loading"] = panel(viewer)
            result["loading_pane_errors"] = {k: list(v) for k, v in viewer.panes.pane_errors.items()}
            if folder is not None:
                shot(viewer, folder / "followup-terrain-loading.png")
            until_measured(viewer)
            result["loaded"] = panel(viewer)
            result["faces"] = len(viewer.panes.prepared.model.faces)
            if folder is not None:
                shot(viewer, folder / "followup-terrain-loaded.png")
            for title, name in (("A worked pixel", "worked-pixel"), ("Object space", "object-space"), ("Precision", "precision")):
                index = next(i for i, step in enumerate(player.tour.steps) if step.title.startswith(title))
                viewer.tour.go_to(index)
                through_transition(viewer)
                until_measured(viewer)
                result[name] = panel(viewer)
                if folder is not None:
                    shot(viewer, folder / f"followup-{name}.png")
    finally:
        viewer.close()
    return result


if __name__ == "__main__":
    print(json.dumps(main(sys.argv[1], sys.argv[2] if len(sys.argv) > 2 else None)))
