"""The tour's figures beyond the pane errors (p99, the heatmap's scale, the pixels measured, the
interior, what the subtractive passes change, the worked pixel, the source's triangles, the
gutter), measured on the viewer's live frame by the functions `oim tour` calls (oim.tour.extras):
the panel and the exported page compute each number one way. Only PAGE_VALUES, measured on other
frames (other lights, other filterings), stay the page's.

GL-free apart from `frame_values`, which reads the frame the viewer drew.
"""

from __future__ import annotations

from oim.tour.steps import EQUATION_VALUES, PAGE_VALUES, equation_fields

# What equation_values gives from the state, the frame's plan and the pane errors.
STATE_VALUES = ("light", "light_object", "Lx", "Ly", "Lz", "sum", "passes", "skipped", "shown", "pass_k", "vertex_max",
                "vertex_rmse", "oim_max", "oim_rmse", "precision", "map_size", "faces", "intensity", "ambient", "lights", "strategy",
                "light_draws", "half", "nh_sum", "shininess", "squarings", "band")  # the last five: a highlight's, from its plan
# What frame_values measures: every other placeholder but the page's.
FRAME_VALUES = frozenset(EQUATION_VALUES) - set(STATE_VALUES) - set(PAGE_VALUES)
WITHOUT_IMAGES = frozenset({"source_faces", "gutter_share", "heat_scale"})
CHANGED = frozenset({"changed_pixels", "changed_max"})
WORKED = frozenset({"worked_result", "naive_result", "worked_reference"})
PAGE_MARK = "[page]"  # in the panel's equation, where the number is the exported page's


def needed_values(step) -> frozenset[str]:
    """The placeholders of the step's equation that frame_values measures."""
    if step is None or not step.equation:
        return frozenset()
    return frozenset(equation_fields(step.equation)) & FRAME_VALUES


def page_marks(step) -> dict[str, str]:
    """PAGE_MARK for each placeholder of the step's equation that only the exported page measures."""
    if step is None or not step.equation:
        return {}
    return {name: PAGE_MARK for name in equation_fields(step.equation) if name in PAGE_VALUES}


def frame_values(panes, frame, rendered: dict, needed: frozenset[str]) -> dict[str, str]:
    """The `needed` figures of the frame the panes just drew (`rendered`: mode -> its target);
    modes that no pane shows are drawn for it. The OIM target is drawn again without the
    subtractive passes when 'changed' is asked for: call this after everything else read it."""
    from oim.core.metrics import error_metrics
    from oim.gl.modes import ModeName
    from oim.gl.scene import reference_and_mask
    from oim.tour import extras

    values = {}
    if "source_faces" in needed:
        values["source_faces"] = extras.source_faces(panes.prepared)
    if "gutter_share" in needed:
        values["gutter_share"] = extras.gutter_share(panes.maps)
    if "heat_scale" in needed:
        values["heat_scale"] = f"{panes.state.heat_full_scale_lsb:g}"
    if not needed - WITHOUT_IMAGES:
        return values
    scene = panes.scene
    reference_scene = panes.reference_scene or scene
    drawn = dict(rendered)
    for mode in ("vertex", "oim", "reference"):
        if mode not in drawn:
            drawn[mode] = (reference_scene if mode == "reference" else scene).render(ModeName(mode), frame)
    reference, mask = reference_and_mask(scene, reference_scene, frame, reference_drawn=True)
    if not mask.any():
        return values
    images = {ModeName(mode): drawn[mode].read_rgb() for mode in ("vertex", "oim")}
    errors = {name.value: error_metrics(image, reference, mask) for name, image in images.items()}
    values.update(extras.measured_values(images, reference, mask, panes.state, errors))
    if needed & WORKED and panes.state.probe is not None:
        from oim.core.lighting.probe import probe_pixel_in

        x, y = probe_pixel_in(panes.pane_rects()[0], panes.state.probe)
        x, y = min(x, scene.size[0] - 1), min(y, scene.size[1] - 1)
        values.update(extras.worked_pixel(scene, frame, x, y, reference)[0])
    if needed & CHANGED:
        values.update(extras.without_opposite_passes(scene, frame, images[ModeName.OIM], mask)[0])
    panes.display.to_screen()
    return values
