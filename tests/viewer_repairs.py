"""The viewer driver's scenario for what the loader repaired and the facing-away warning: the
notes `oim shot` prints, shown in the viewer's amber notice (run by tests/viewer_driver.py)."""

from __future__ import annotations

from pathlib import Path

import faulty_models


def amber_pixels(viewer) -> int:
    """The notice bar's pixels under the menu (its amber, not the model's colours)."""
    top = viewer.screenshot_pixels(include_ui=True)[: int(120 * viewer.ui_scale)]
    return int(((top[..., 0] > 120) & (top[..., 1] > 70) & (top[..., 1] < 120) & (top[..., 2] < 40)).sum())


def oim_pane_lit(viewer) -> float:
    """The fraction of the OIM pane's pixels that are lit (the background and a surface lit black are not)."""
    from viewer_driver import panes

    oim = panes(viewer, viewer.screenshot_pixels())[viewer.state.pane_modes.index("oim")]
    return float((oim.astype(float).mean(axis=-1) > 8).mean())


def repairs(viewer, folder: Path) -> dict:
    from viewer_driver import press, settle

    from oim.compose import save_png

    result = {}
    viewer.open_model(str(faulty_models.inward_sphere(folder)))
    settle(viewer)
    result["sphere_notice"] = viewer.messages.notice
    result["sphere_amber_pixels"] = amber_pixels(viewer)
    save_png(folder / "inward-sphere.png", viewer.screenshot_pixels(include_ui=True))
    viewer.open_model(str(faulty_models.open_sheet(folder, flipped=True)))  # faces down, seen and lit from above
    settle(viewer)
    result["sheet_notice"], result["sheet_facing_note"] = viewer.messages.notice, viewer.messages.facing_note
    result["sheet_amber_pixels"] = amber_pixels(viewer)
    save_png(folder / "facing-away.png", viewer.screenshot_pixels(include_ui=True))
    result["lit_one_sided"] = oim_pane_lit(viewer)
    viewer.messages.notice = ""  # what a click on the bar does
    viewer.state.orbit(20, 0)  # a new view, still from the sheet's back: measured again, the closed notice stays closed
    settle(viewer)
    result["dismissed_notice_after_orbit"], result["facing_note_after_orbit"] = viewer.messages.notice, viewer.messages.facing_note
    viewer.state.orbit(-20, 0)
    press(viewer, viewer.window.keys.B)
    settle(viewer)
    result["two_sided"] = viewer.state.two_sided
    result["two_sided_notice"], result["two_sided_facing_note"] = viewer.messages.notice, viewer.messages.facing_note
    result["lit_two_sided"] = oim_pane_lit(viewer)
    result["two_sided_amber_pixels"] = amber_pixels(viewer)
    save_png(folder / "two-sided.png", viewer.screenshot_pixels(include_ui=True))
    return result
