"""`oim tour --out DIR`: every step of a tour rendered headless, as one static page (DIR/index.html).

Each step's state is made the way the viewer makes it (`apply_settings` on a ViewerState, steps
applied in order), then drawn with one GL context: per-vertex | OIM | reference, plus the heatmap,
the pass strip or the maps where the step is about them, and its equation with the frame's
numbers. The page needs no network; without JavaScript it is static, with it each step also has
a live WebGL2 canvas (live_page.py, oim.web).
"""

from __future__ import annotations

import html
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from oim.commands.live_page import LivePage
from oim.compose import labelled_row, save_png, to_uint8
from oim.core.lighting.passes import MAP_NAMES, apply_user_choices
from oim.core.lighting.precision import PRECISIONS
from oim.core.metrics import error_heatmap, error_metrics
from oim.files import write_text
from oim.session import HEATMAP_OF, PANE_LABELS, ViewerState
from oim.tour.extras import measured_values, pass_strip, step_extras
from oim.tour.player import apply_settings
from oim.tour.steps import Tour, TourStep, equation_values, fill_equation

TILE = 360  # pixels a side of each picture on the page


@dataclass
class RenderedStep:
    step: TourStep
    image: str  # file name beside index.html
    equation: str
    probe: list[str]  # the probe's lines, when the step probes a pixel
    seconds: float


class _Scenes:
    """Prepared models, bakes and renderers, each made once for the whole export."""

    def __init__(self, ctx, size):
        self.ctx, self.size, self.bakes, self.renderers = ctx, size, {}, {}

    def renderers_for(self, state: ViewerState):
        from oim.gl.bake import bake_oim_maps
        from oim.gl.scene import SceneRenderer
        from oim.pipeline import prepare_model, prepare_scene

        key = (state.model_path, state.scene, state.simplify, state.crease_deg, state.map_size)
        if key not in self.bakes:
            prepared = prepare_scene(state.scene) if state.scene else prepare_model(state.model_path, state.model_options(unwrap_timeout_s=None))
            maps = bake_oim_maps(self.ctx, prepared.model, state.map_size, prepared.atlas.gutter_uv, source=prepared.source)
            self.bakes[key] = prepared, maps
        prepared, maps = self.bakes[key]
        full = key + (state.precision, state.filtering)
        if full not in self.renderers:
            scene = SceneRenderer(self.ctx, prepared.model, maps, PRECISIONS[state.precision], state.filtering, self.size,
                                  prepared.model_matrix)
            reference = scene if prepared.source is None else scene.drawing(prepared.source)
            self.renderers[full] = (scene, reference, prepared, maps)
        return self.renderers[full]

    def release(self):
        for scene, reference, _, _ in self.renderers.values():
            scene.release()
            if reference is not scene:
                reference.release()


def export_tour(tour: Tour, out_dir: Path, size: int = TILE, progress=lambda number, title: None, keep=None) -> list[RenderedStep]:
    """Render every step into out_dir (images/step-NN.png) and write out_dir/index.html.

    keep(number, measured): called with what each step's numbers were taken from (its images, the
    reference and mask, the frame, the model), so a test can work them out again.
    """
    from oim.gl.context import create_headless_context

    ctx = create_headless_context()
    scenes = _Scenes(ctx, (size, size))
    live = LivePage(scenes, ctx, size)
    state = ViewerState()
    rendered = []
    (out_dir / "images").mkdir(parents=True, exist_ok=True)
    try:
        for number, step in enumerate(tour.steps, start=1):
            progress(number, step.title)
            start = time.perf_counter()
            apply_settings(state, step, tour)
            picture, equation, probe, values = _render_step(scenes, state, step, None if keep is None else lambda m, n=number: keep(n, m))
            name = f"images/step-{number:02d}.png"
            save_png(out_dir / name, picture)
            live.add_step(state, number, step.title, step.text, step.equation, values, step.figures())
            rendered.append(RenderedStep(step, name, equation, probe, time.perf_counter() - start))
        scripts = live.write(out_dir)
    finally:
        live.release()
        scenes.release()
        ctx.release()
    write_text(out_dir / "index.html", tour_page(tour, rendered, scripts))  # whole or not at all, even on Ctrl+C
    return rendered


def _render_step(scenes: _Scenes, state: ViewerState, step: TourStep, keep=None):
    from oim.gl.bake import atlas_preview
    from oim.gl.modes import ModeName
    from oim.gl.scene import reference_and_mask

    scene, reference_scene, prepared, maps = scenes.renderers_for(state)
    frame = scene.frame(state.camera, state.lighting())
    frame = replace(frame, plan=tuple(apply_user_choices(frame.plan, state.passes_off, state.passes_shown)))
    reference, mask = reference_and_mask(scene, reference_scene, frame)
    images = {name: (reference_scene if name is ModeName.REFERENCE else scene).image(name, frame) for name in ModeName}
    errors = {name.value: error_metrics(images[name], reference, mask) for name in (ModeName.VERTEX, ModeName.OIM)}
    values = equation_values(light_world=state.lights[0][0], light_object=frame.light_object, plan=frame.plan,
                             errors={mode: (e.max_lsb, e.rmse_lsb) for mode, e in errors.items()}, precision=state.precision,
                             map_size=state.map_size, faces=len(prepared.model.faces), intensity=state.intensity,
                             ambient=state.ambient, lights=len(state.lights), strategy=state.strategy)
    values.update(measured_values(images, reference, mask, state, errors))
    tiles = []
    partial = state.passes_shown is not None and values["shown"].split(" of ")[0] != values["passes"]
    for name in ModeName:
        caption = [name.label]
        if name is ModeName.OIM and partial:
            caption.append(f"after pass {values['shown']} (a partial sum)")
        elif name.value in errors:
            caption.append(f"max {errors[name.value].max_lsb:.1f}  RMSE {errors[name.value].rmse_lsb:.2f} LSB")
        else:  # the reference is float and drawn from the full mesh where the maps came from it
            drawn = prepared.source if prepared.source is not None else prepared.model
            caption.append(f"float, {len(drawn.faces):,} triangles" + (" (full mesh)" if prepared.source is not None else ""))
        tiles.append((to_uint8(images[name]), caption))
    probe_lines, probe_xy = [], None
    if state.probe is not None:
        from oim.core.lighting.probe import probe_lines as describe
        from oim.core.lighting.probe import probe_pixel_in
        from oim.gl.probe import probe_frame

        width, height = scene.size
        x, y = probe_xy = probe_pixel_in((0, 0, width, height), state.probe)
        probe = probe_frame(scene, frame, x, y, vertex=images[ModeName.VERTEX][y, x] * 255, reference=reference[y, x] * 255)
        probe_lines = describe(probe.as_json(), state.precision)
        for pixels, _ in tiles:
            _mark(pixels, x, y)
    figures = step.figures()
    heatmaps = [mode for mode in state.pane_modes[: state.pane_count] if mode in HEATMAP_OF]
    if "heatmap" in figures and not heatmaps:
        heatmaps = ["heatmap"]
    for heat in heatmaps:
        heatmap = error_heatmap(images[ModeName(HEATMAP_OF[heat])], reference, mask, state.heat_full_scale_lsb)
        tiles.append((heatmap, [PANE_LABELS[heat], f"black 0, white >= {state.heat_full_scale_lsb:g} LSB on this step"]))
    rows = [labelled_row(tiles)]
    if "passes" in figures:
        rows.append(pass_strip(scene, frame))
    extra_values, extra_rows, extra_lines, evidence = step_extras(scenes, state, step, frame, images, reference, mask, probe_xy)
    values.update(extra_values)
    rows += extra_rows
    if extra_lines:
        probe_lines = extra_lines
    if "maps" in figures:
        preview = atlas_preview(maps)
        side = rows[0].shape[1] // 7 - 4
        map_tiles = [(_fit(preview, side), ["atlas (normals)"])]
        for index, map_name in enumerate(MAP_NAMES):
            stored = maps.stored("f1")[index][::-1]  # top row at v = 1, as the atlas preview
            map_tiles.append((_fit(np.repeat(stored[..., None], 3, axis=-1), side), [map_name]))
        rows.append(labelled_row(map_tiles, columns=7))
    if keep is not None:
        keep({"images": images, "reference": reference, "mask": mask, "frame": frame, "model": prepared.model,
              "source": prepared.source, "values": values, "heat_scale": state.heat_full_scale_lsb, "evidence": evidence,
              "lights": [tuple(light[0]) for light in state.lights], "intensity": state.intensity, "precision": state.precision,
              "map_size": state.map_size, "strategy": state.strategy})
    return _stack(rows), fill_equation(step.equation, values), probe_lines, values


def _fit(image: np.ndarray, side: int) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.fromarray(image).resize((side, side), Image.Resampling.BOX))


def _mark(pixels: np.ndarray, x: int, y: int) -> None:
    """A yellow cross with a gap at the probed pixel, so the pixel itself stays visible."""
    height, width = pixels.shape[:2]
    for offset in range(3, 9):
        for px, py in ((x + offset, y), (x - offset, y), (x, y + offset), (x, y - offset)):
            if 0 <= px < width and 0 <= py < height:
                pixels[py, px] = (255, 214, 64)


def _stack(rows: list[np.ndarray]) -> np.ndarray:
    width = max(row.shape[1] for row in rows)
    padded = [np.pad(row, ((0, 6), (0, width - row.shape[1]), (0, 0)), constant_values=24) for row in rows]
    return np.concatenate(padded)


PAGE_STYLE = """
body { font: 17px/1.55 system-ui, sans-serif; max-width: 1480px; margin: 2em auto; padding: 0 1.5em; color: #e8e6e3; background: #18181a; }
h1 { font-size: 1.9em; margin-bottom: 0.2em; } h2 { margin-top: 2.2em; border-top: 1px solid #444; padding-top: 1em; }
a { color: #ffd640; } nav ol { columns: 2; }
.equation { font: 15px/1.5 ui-monospace, monospace; background: #26262a; border-left: 4px solid #ffd640; padding: 0.6em 1em; white-space: pre-wrap; }
.try { background: #1f2a22; border-left: 4px solid #5ad872; padding: 0.5em 1em; }
img { max-width: 100%; height: auto; display: block; margin: 1em 0; border: 1px solid #333; }
pre.probe { font: 13px/1.4 ui-monospace, monospace; background: #202024; padding: 0.6em 1em; overflow-x: auto; }
footer { margin-top: 3em; color: #999; font-size: 0.9em; }
p.sources { font-size: 0.88em; color: #aaa; } ol.sources li { margin: 0.3em 0; overflow-wrap: anywhere; }
"""


def course_parts(number: int, step: TourStep, live: bool) -> str:
    """The step's course parts (app/oim/web/course.js fills them): the controls beside its canvas, its
    exercise, its question. Without scripts the question and its hint are text, the rest hidden."""
    escape, parts = html.escape, []
    if live and step.controls:
        parts.append(f'<div hidden class="course-controls" id="controls-{number}" data-step="{number}" '
                     f'data-controls="{" ".join(step.controls)}"></div>')  # shown by course.js once the canvas draws
    if step.widget:
        parts.append(f'<div class="course-{step.widget}" id="{step.widget}-{number}" data-step="{number}">'
                     f'<p class="course-note">With scripts on, this is an exercise with sliders; the picture above shows the '
                     f'same six terms for the pixel at the cross.</p></div>')
    if step.quiz:
        quiz = step.quiz
        data = {"kind": quiz["kind"], "step": number}
        if quiz["kind"] == "choice":
            data["answer"] = quiz["answer"]
        if quiz["kind"] == "pixel-after-pass":
            data |= {"pass": quiz["pass"], "order": quiz["order"]}
        attributes = " ".join(f'data-{key}="{escape(str(value))}"' for key, value in data.items())
        choices = "".join(f"<li>{escape(choice)}</li>" for choice in quiz.get("choices", ()))
        parts.append(f'<div class="quiz" id="quiz-{number}" {attributes}>\n<p class="quiz-question"><b>Question:</b> '
                     f'{escape(quiz["question"])}</p>\n' + (f'<ol class="quiz-choices">{choices}</ol>\n' if choices else "")
                     + f'<details class="quiz-hint"><summary>Hint</summary><p>{escape(quiz["hint"])}</p></details>\n</div>')
    return "".join(part + "\n" for part in parts)


def _step_text(step: TourStep) -> str:
    return " ".join((step.title, step.text, step.equation, step.try_page or step.try_this))


def cited_sources(step: TourStep) -> str:
    from oim.tour.sources import cited_by

    cited = cited_by(_step_text(step))
    if not cited:
        return ""
    links = ", ".join(f'<a href="#source-{source.key}">{html.escape(source.text.split(":")[0])}</a>' for source in cited)
    return f'<p class="sources">Sources: {links}.</p>\n'


def sources_section() -> str:
    from oim.tour.sources import SOURCES

    items = "".join(f'<li id="source-{source.key}">{html.escape(source.text)}: <a href="{html.escape(source.url)}">'
                    f'{html.escape(source.url)}</a></li>' for source in SOURCES)
    return (f'\n<aside id="sources">\n<h2>Sources</h2>\n<p>Every extension, date and attribution the steps state, with '
            f'where it is written: the OpenGL registry\'s specifications and the papers.</p>\n<ol class="sources">{items}</ol>\n</aside>')


def tour_page(tour: Tour, rendered: list[RenderedStep], scripts: tuple[str, ...] | list[str] = ()) -> str:
    """One static HTML page: a contents list, then a section per step; with `scripts` (the live
    page's, beside it) each step also gets a live canvas, hidden until the scripts show it."""
    escape = html.escape
    contents = "".join(f'<li><a href="#step-{n}">{escape(r.step.title)}</a></li>' for n, r in enumerate(rendered, start=1))
    sections = []
    for number, item in enumerate(rendered, start=1):
        paragraphs = "".join(f"<p>{escape(' '.join(p.split()))}</p>" for p in item.step.text.split("\n\n") if p.strip())
        probe = f'<pre class="probe">{escape(chr(10).join(item.probe))}</pre>' if item.probe else ""
        try_text = item.step.try_page or item.step.try_this  # the page's own controls; the viewer's where a tour has no other
        try_this = f'<p class="try"><b>Try it:</b> {escape(try_text)}</p>' if try_text else ""
        equation = f'<div class="equation">{escape(item.equation)}</div>' if item.equation else ""
        sections.append(
            f'<section id="step-{number}">\n<h2>Step {number} of {len(rendered)}: {escape(item.step.title)}</h2>\n{paragraphs}\n'
            f'{equation}\n<img src="{item.image}" alt="step {number}: {escape(item.step.title)}">\n{probe}{try_this}\n'
            + (f'<div class="live" id="live-{number}" hidden></div>\n' if scripts else "") + course_parts(number, item.step, bool(scripts))
            + cited_sources(item.step) + '</section>')
    return (f'<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n<meta name="viewport" content="width=device-width">\n'
            f"<title>{escape(tour.title)}</title>\n<style>{PAGE_STYLE}</style>\n"
            + ('<link rel="stylesheet" href="live/live.css">\n<link rel="stylesheet" href="live/course.css">\n' if scripts else "")
            + f"</head>\n<body>\n<h1>{escape(tour.title)}</h1>\n"
            f"<p>Each picture: per-vertex | OIM multipass | per-pixel reference, lit and measured the same way; errors in 8-bit "
            f"LSB (1/255) against the reference. Open the same steps live with <code>oim view --tour</code>.</p>\n"
            f"<nav><ol>{contents}</ol></nav>\n" + "\n".join(sections) + sources_section() +
            f"\n<footer>Made by <code>oim tour</code> on {time.strftime('%Y-%m-%d')}.</footer>\n"
            + "".join(f'<script src="{script}"></script>\n' for script in scripts) + "</body>\n</html>\n")
