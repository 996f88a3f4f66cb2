"""`oim shot`: render the three modes headless, measure their error, write PNGs and metrics.json."""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from app import defaults
from app.compose import labelled_row, save_png, to_uint8
from app.core.camera import OrbitCamera
from app.core.passes import Blend, apply_user_choices, drawn_passes
from app.core.metrics import ErrorMetrics, error_heatmap, error_metrics
from app.core.precision import PRECISIONS
from app.gl.bake import bake_oim_maps
from app.gl.context import create_headless_context, renderer_name
from app.gl.modes import Frame, ModeName
from app.gl.scene import Lighting, SceneRenderer, reference_and_mask
from app.pipeline import prepare_model, prepare_scene

HEAT_FULL_SCALE_LSB = 8.0  # white in every heatmap, so heatmaps of different modes compare by eye


@dataclass(frozen=True)
class ShotOptions:
    model: str | None
    lighting: Lighting
    mode: str = "all"  # a ModeName value or "all"
    size: tuple[int, int] = (800, 800)
    out: Path | None = None
    out_dir: Path | None = None
    passes: bool = False
    map_size: int = defaults.MAP_SIZE
    precision: str = "8bit"
    filtering: str = "bilinear"
    camera: OrbitCamera = OrbitCamera()
    max_faces: int = defaults.MAX_FACES
    unwrap_timeout_s: float = defaults.UNWRAP_TIMEOUT_S
    simplify: int | None = None  # decimate to about this many faces; bake the maps from the original
    scene: str | None = None  # a built-in scene instead of a model file ("terrain")
    supersample: bool = False


def analysis_wanted(options: ShotOptions) -> bool:
    """A single mode to a single PNG is a screenshot: no reference, metrics or timing runs."""
    return options.mode == "all" or options.out_dir is not None or options.passes


def run_shot(options: ShotOptions, status=lambda message: None) -> dict:
    """Do the whole shot; returns the metrics that metrics.json holds. `status` hears each step."""
    status("loading and unwrapping")
    if options.scene:
        prepared = prepare_scene(options.scene)
    else:
        prepared = prepare_model(options.model, max_faces=options.max_faces, unwrap_timeout_s=options.unwrap_timeout_s,
                                 simplify=options.simplify)
    ctx = create_headless_context()
    try:
        status("baking the six maps")
        start = time.perf_counter()
        maps = bake_oim_maps(ctx, prepared.model, options.map_size, prepared.atlas.gutter_uv, source=prepared.source,
                             supersample=options.supersample)
        bake_s = time.perf_counter() - start
        status("rendering")
        precision = PRECISIONS[options.precision]
        scene = SceneRenderer(ctx, prepared.model, maps, precision, options.filtering, options.size, prepared.model_matrix)
        # High-to-low: the reference is the original surface, lit per pixel; the other modes draw the low-poly.
        reference_scene = scene if prepared.source is None else scene.drawing(prepared.source)
        scenes = {ModeName.VERTEX: scene, ModeName.OIM: scene, ModeName.REFERENCE: reference_scene}
        try:
            frame = scene.frame(options.camera, options.lighting)
            if not analysis_wanted(options):
                out = options.out or Path("oim-shot.png")
                save_png(out, scenes[ModeName(options.mode)].image_uint8(ModeName(options.mode), frame))
                return _metrics(options, prepared, frame, bake_s, renderer_name(ctx), maps)
            reference, mask = reference_and_mask(scene, reference_scene, frame)
            images = {name: scenes[name].image(name, frame) for name in ModeName}
            errors = {name: error_metrics(images[name], reference, mask) for name in ModeName}
            times = {name: scenes[name].frame_ms(name, frame) for name in ModeName}
            clamp_first = None
            if frame.base_colour and precision.target.clamps:
                # The fixed-point framebuffer holds min(1, A + L.N) when the texture multiplies it, as
                # 1999 hardware did: measure OIM against a reference with that clamp too.
                clamped, _ = reference_scene.reference_float(replace(frame, clamp_before_base_colour=True))
                clamp_first = error_metrics(images[ModeName.OIM], clamped, mask)
            drawn = drawn_passes(frame.plan)
            pass_images = [scene.image(ModeName.OIM, _prefix(frame, k)) for k in range(1, len(drawn) + 1)] if options.passes else []
        finally:
            scene.release()
            if reference_scene is not scene:
                reference_scene.release()
        gl_renderer = renderer_name(ctx)
    finally:
        ctx.release()

    metrics = _metrics(options, prepared, frame, bake_s, gl_renderer, maps)
    metrics["modes"] = {name.value: {**errors[name].as_json(), "frame_ms": times[name].median_ms, "frame_ms_spread": times[name].spread_ms,
                                     "gl_timer_ms": times[name].gl_timer_ms} for name in ModeName}
    if clamp_first is not None:
        metrics["modes"]["oim"]["against_clamp_first_reference"] = clamp_first.as_json()
    metrics["image"]["covered_pixels"] = int(mask.sum())
    _write_outputs(options, frame, images, reference, mask, errors, times, pass_images, metrics, clamp_first)
    return metrics


def _metrics(options: ShotOptions, prepared, frame: Frame, bake_s: float, gl_renderer: str, maps) -> dict:
    model, atlas = prepared.model, prepared.atlas
    high = prepared.source
    source = {} if high is None else {"source_faces": int(len(high.faces)), "source_vertices": int(len(high.positions)),
                                      "transfer_misses": maps.notes.get("transfer_misses")}
    return {
        "modes": {},
        "oim": {"passes": [{"map": s.map_name, "colour": list(s.colour), "blend": s.blend.value, "reason": s.reason} for s in drawn_passes(frame.plan)],
                "skipped": [{"map": s.map_name, "why": s.skipped} for s in frame.plan if not s.drawn],
                "precision": options.precision, "filtering": options.filtering, "map_size": options.map_size},
        "light": {"world": list(options.lighting.direction_world), "object": list(frame.light_object),
                  "colour": list(options.lighting.colour), "material": list(options.lighting.material),
                  "ambient": list(options.lighting.ambient),
                  "all": [{"world": list(d), "object": list(o), "colour": list(c)}
                          for (d, c), (o, _) in zip(options.lighting.lights, frame.all_lights)]},
        "timings": {"load_s": prepared.load_s, "unwrap_s": prepared.unwrap_s, "bake_s": bake_s},
        "model": {"path": model.path, "faces": int(len(model.faces)), "vertices": int(len(model.positions)),
                  "uv_source": atlas.source, "uv_note": atlas.note, "uv_cached": atlas.cached, "normals": model.normals_source,
                  "degenerate_faces_removed": model.degenerate_faces_removed, "duplicate_faces_removed": model.duplicate_faces_removed,
                  **source},
        "image": {"width": options.size[0], "height": options.size[1]},
        "gl_renderer": gl_renderer,
    }


def _prefix(frame: Frame, passes: int) -> Frame:
    """The frame with only the first `passes` drawn passes (skipped ones do not count)."""
    return replace(frame, plan=tuple(apply_user_choices(frame.plan, shown=passes)))


def _caption(name: ModeName, error: ErrorMetrics, frame_ms: float, frame: Frame, options: ShotOptions,
             clamp_first: ErrorMetrics | None = None) -> list[str]:
    lines = [name.label, f"max {error.max_lsb:.2f}  RMSE {error.rmse_lsb:.2f}  p99 {error.p99_lsb:.2f} LSB", f"{frame_ms:.2f} ms/frame"]
    if name is ModeName.OIM and clamp_first is not None:
        lines += ["8-bit clamps A + L.N at 1 before the texture;",
                  f"against a reference that does: max {clamp_first.max_lsb:.2f}  RMSE {clamp_first.rmse_lsb:.2f}"]
    if name is ModeName.OIM:
        drawn = drawn_passes(frame.plan)
        skipped = f" ({len(frame.plan) - len(drawn)} skipped)" if len(drawn) < len(frame.plan) else ""
        lines.append(f"{len(drawn)} passes{skipped}, {options.precision}, {options.filtering}, {options.map_size}x{options.map_size} maps")
    return lines


def _write_outputs(options, frame, images, reference, mask, errors, times, pass_images, metrics, clamp_first=None) -> None:
    heat = {name: error_heatmap(images[name], reference, mask, HEAT_FULL_SCALE_LSB) for name in ModeName}
    if options.out_dir is not None:
        out_dir = options.out_dir
        for name in ModeName:
            save_png(out_dir / f"{name.value}.png", images[name])
        save_png(out_dir / "heatmap.png", heat[ModeName.OIM])
        save_png(out_dir / "heatmap_vertex.png", heat[ModeName.VERTEX])
        save_png(out_dir / "mask.png", np.where(mask[..., None], 255, 0).astype(np.uint8).repeat(3, axis=-1))
        save_png(out_dir / "all.png", _side_by_side(frame, images, heat, errors, times, options, clamp_first))
        (out_dir / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
        if pass_images:
            save_png(out_dir / "passes.png", _contact_sheet(frame, pass_images))
    if options.out is not None or options.out_dir is None:
        out = options.out or Path("oim-shot.png")
        if options.mode == "all":
            save_png(out, _side_by_side(frame, images, heat, errors, times, options, clamp_first))
        else:
            save_png(out, images[ModeName(options.mode)])
        if pass_images:
            save_png(out.with_name(out.stem + "-passes.png"), _contact_sheet(frame, pass_images))


def _side_by_side(frame, images, heat, errors, times, options, clamp_first=None) -> np.ndarray:
    tiles = [(to_uint8(images[name]), _caption(name, errors[name], times[name].median_ms, frame, options, clamp_first))
             for name in ModeName]
    for name in (ModeName.VERTEX, ModeName.OIM):
        tiles.append((heat[name], [f"error of {name.label}", f"black 0, white >= {HEAT_FULL_SCALE_LSB:g} LSB"]))
    legend = [f"error scale: 0 (left) to {HEAT_FULL_SCALE_LSB:g} LSB (right)", "LSB = 1/255; grey: background"]
    tiles.append((_heat_legend(images[ModeName.VERTEX].shape[:2]), legend))
    return labelled_row(tiles, columns=3)


def _heat_legend(shape: tuple[int, int]) -> np.ndarray:
    height, width = shape
    ramp = np.linspace(0, 1, width)[None, :, None].repeat(3, axis=-1)
    band = error_heatmap(ramp * HEAT_FULL_SCALE_LSB / 255.0, np.zeros_like(ramp), np.ones((1, width), bool), HEAT_FULL_SCALE_LSB)
    legend = np.full((height, width, 3), 24, np.uint8)
    legend[height // 3: 2 * height // 3] = band
    return legend


def _contact_sheet(frame: Frame, pass_images: list[np.ndarray]) -> np.ndarray:
    tiles = []
    drawn = drawn_passes(frame.plan)
    for index, (step, image) in enumerate(zip(drawn, pass_images), start=1):
        sign = {Blend.ADD: "+", Blend.REVERSE_SUBTRACT: "-", Blend.SCALE_UP: "x", Blend.CLAMP: "max 0,", Blend.MODULATE: "x"}[step.blend]
        colour = ", ".join(f"{c:.3f}" for c in step.colour)
        tiles.append((to_uint8(image), [f"after pass {index} of {len(drawn)}: {sign} {step.map_name}",
                                        f"colour ({colour})", f"blend {step.blend.value}"]))
    return labelled_row(tiles, columns=min(3, len(tiles)))
