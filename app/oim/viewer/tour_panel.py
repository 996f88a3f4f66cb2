"""The tour in the viewer's panel: counter, title, text, the equation with live numbers, what to try.

It sits at the top of the side panel, which the panes never go under, so the text never covers
the picture; the usual controls stay below it.
"""

from __future__ import annotations

from imgui_bundle import imgui

from oim.tour.steps import PAGE_VALUES, equation_values, fill_equation
from oim.viewer.tour_values import PAGE_MARK, WORKED, needed_values, page_marks

TITLE_COLOUR = (1.0, 0.84, 0.25, 1.0)
EQUATION_COLOUR = (0.75, 0.88, 1.0, 1.0)
TRY_COLOUR = (0.55, 0.9, 0.6, 1.0)


def draw_tour(viewer, frame) -> None:
    player = viewer.tour.player
    if player is None or player.step is None:
        return
    step = player.step
    imgui.push_style_color(imgui.Col_.text, imgui.get_style().color_(imgui.Col_.text_disabled))
    imgui.text_wrapped(f"{player.tour.title}  -  {player.counter}")  # wrapped: "step N of 13" is never cut off
    imgui.pop_style_color()
    if imgui.button("< Back") and player.index > 0:
        viewer.tour.back()
    imgui.same_line()
    if imgui.button("Next >") and player.index < len(player.tour.steps) - 1:
        viewer.tour.next()
    imgui.same_line()
    if imgui.button("Leave the tour"):
        viewer.tour.stop()
        return
    imgui.same_line()
    if imgui.begin_combo("##steps", f"{player.index + 1}", imgui.ComboFlags_.width_fit_preview):
        for index, other in enumerate(player.tour.steps):
            if imgui.selectable(f"{index + 1}. {other.title}", index == player.index)[0]:
                viewer.tour.go_to(index)
        imgui.end_combo()
    imgui.separator()
    imgui.push_style_color(imgui.Col_.text, TITLE_COLOUR)
    imgui.text_wrapped(step.title)
    imgui.pop_style_color()
    for paragraph in step.text.split("\n\n"):
        imgui.text_wrapped(" ".join(paragraph.split()))
        imgui.spacing()
    if step.equation:
        text, notes = panel_equation(viewer, frame)
        waiting = measuring(viewer) is not None
        imgui.push_style_color(imgui.Col_.text, imgui.get_style().color_(imgui.Col_.text_disabled) if waiting else EQUATION_COLOUR)
        imgui.text_wrapped(text)
        imgui.pop_style_color()
        for note in notes:
            imgui.push_style_color(imgui.Col_.text, imgui.get_style().color_(imgui.Col_.text_disabled))
            imgui.text_wrapped(note)
            imgui.pop_style_color()
        imgui.spacing()
    if step.try_this:
        imgui.push_style_color(imgui.Col_.text, TRY_COLOUR)
        imgui.text_wrapped(f"Try it: {step.try_this}")
        imgui.pop_style_color()
    if (viewer.jobs.loading is not None or viewer.jobs.baking is not None) and not step.equation:  # else the equation's note says it
        imgui.text_disabled(viewer.messages.status)
    imgui.separator()


def measuring(viewer) -> str | None:
    """What the step's figures wait for, in a line: a model loading or baking, or its first frame
    not measured yet (until then the numbers would be the previous model's); None once they are measured."""
    player = viewer.tour.player
    if viewer.jobs.loading is not None:
        return f"measuring once {viewer.jobs.loading_path} is loaded..."
    if viewer.jobs.baking is not None:
        return f"measuring once the maps of {viewer.jobs.baking_model.model.name} are baked..."
    if viewer.panes.maps is None:
        return "measuring once a model is loaded..."
    name = viewer.panes.prepared.model.name
    if viewer.panes.errors_of is not viewer.panes.maps:
        return f"measuring {name}'s first frame..."
    if player is not None and needed_values(player.step) and viewer.tour.measured_for[0] is not viewer.panes.maps:
        return f"measuring {name}'s first frame..."
    return None


def panel_equation(viewer, frame) -> tuple[str, list[str]]:
    """The step's equation as the panel shows it, and the notes in grey under it: while the figures
    are being measured every number reads '...' (not the previous model's); the placeholders only
    the exported page measures read PAGE_MARK, and a note says so."""
    step = viewer.tour.player.step
    waiting = measuring(viewer)
    if waiting is not None:
        return fill_equation(step.equation, {}), [waiting]
    marks = page_marks(step)
    values = live_values(viewer, frame)
    text = fill_equation(step.equation, {**marks, **values})
    redrawn = " and ".join(sorted({PAGE_VALUES[name] for name in marks}))
    notes = [f"{PAGE_MARK}: the exported page's figures (oim tour), which draws this step again {redrawn}"] if marks else []
    off_the_model = viewer.state.probe is None or (viewer.panes.probe is not None and not viewer.panes.probe.covered)
    if needed_values(step) & WORKED and off_the_model:
        notes.append("The worked pixel's figures need the probe on the model: press P and click a pixel of it.")
    return text, notes


def live_values(viewer, frame) -> dict[str, str]:
    """This frame's numbers for the equation: the state's, the errors as the pane labels show them,
    and what the tour measured on this frame (tour_values.py)."""
    if frame is None or viewer.panes.prepared is None:
        return {}
    state = viewer.state
    values = equation_values(light_world=state.lights[0][0], light_object=frame.light_object, plan=frame.plan,
                             errors=viewer.panes.pane_errors, precision=state.precision, map_size=state.map_size,
                             faces=len(viewer.panes.prepared.model.faces), intensity=state.intensity, ambient=state.ambient,
                             lights=len(state.lights), strategy=state.strategy)
    if viewer.tour.measured_for[0] is viewer.panes.maps:
        values.update(viewer.tour.measured)
    return values
