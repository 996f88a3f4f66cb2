"""The viewer's pane renderer: each mode rendered at pane size and shown in its pane (one image,
the wipe, a heatmap), the wireframe over them, the live error figures reduced on the GPU, the
probe, the pass strip's thumbnails, the maps as UI images, and screenshots.

A mixin of the Viewer (app.py): it draws with the viewer's scene, state and GL context.
"""

from __future__ import annotations

import textwrap
import time
from dataclasses import replace
from pathlib import Path

import numpy as np


class PaneRenderer:
    def _part_done(self, name: str, start: float) -> float:
        """--benchmark's breakdown of a frame: with `profile_parts` on, finish this part's GL work and
        record its wall time (llvmpipe rasterises at a flush: without the finish, a part's cost would
        land on whichever part flushes next). Returns when the next part starts."""
        if not self.profile_parts:
            return start
        self.ctx.finish()
        now = time.perf_counter()
        self.part_samples.setdefault(name, []).append((now - start) * 1e3)
        return now

    PANEL_WIDTH = 380  # logical pixels, times the UI scale
    STRIP_HEIGHT = 200

    def _pane_size(self) -> tuple[int, int]:
        rects = self.pane_rects()
        return rects[0][2], rects[0][3]

    def _pixels(self, logical: float) -> int:
        return int(round(logical * self.ui_scale * self.window.buffer_size[1] / max(self.window.size[1], 1)))

    def pane_rects(self):
        """The panes, beside the panel and above the pass strip (neither covers a pane)."""
        from oim.session import pane_rects

        state = self.state
        return pane_rects(self.window.buffer_size, state.pane_count, self._pixels(22),
                          self._pixels(self.PANEL_WIDTH) if state.show_panel else 0,
                          self._pixels(self.STRIP_HEIGHT) if state.show_pass_strip and self.scene is not None else 0)

    def current_frame(self):
        """The Frame every pane draws this time: the camera, the light, the user's pass choices."""
        from oim.core.lighting.passes import apply_user_choices

        state = self.state
        frame = self.scene.frame(state.camera, state.lighting())
        plan = apply_user_choices(frame.plan, state.passes_off, state.passes_shown)
        return replace(frame, plan=tuple(plan)), frame.plan

    def _render_panes(self):
        from oim.gl.modes import ModeName
        from oim.session import HEATMAP_OF

        moderngl = self.moderngl
        self.scene.resize(self._pane_size())
        reference_scene = self.reference_scene or self.scene  # high-to-low: the original surface is the reference
        reference_scene.resize(self._pane_size())
        frame, self.full_plan = self.current_frame()  # the UI's pass table reads the plan from here
        needed = self.state.rendered_modes()
        if self.state.probe is not None:  # the probe shows every mode's value at its pixel
            needed |= {"vertex", "oim", "reference"}
        rendered = {}
        query = self._timer_query
        part = time.perf_counter()
        for mode in ("vertex", "oim", "reference"):
            if mode in needed:  # hidden panes are not rendered
                with query:
                    target = (reference_scene if mode == "reference" else self.scene).render(ModeName(mode), frame)
                self.pane_times[mode] = query.elapsed / 1e6
                rendered[mode] = target
                part = self._part_done(f"pane {mode}", part)
        shown = self._with_wireframe(frame, rendered)
        part = self._part_done("wireframe", part)
        self.ctx.screen.use()
        reference_float = reference_scene.modes[ModeName.REFERENCE].float_target if "reference" in rendered else None
        for index, (x, y, w, h) in enumerate(self.pane_rects()):
            self.ctx.viewport = (x, y, w, h)
            self.ctx.enable_only(moderngl.NOTHING)
            mode = self.state.pane_modes[index]
            if index == 0 and self.state.wipe:
                show, (left, right) = 1, self.state.wipe_modes
                shown[left].colour[0].use(0)
                shown[right].colour[0].use(1)
                self.pane_programs[show]["divider"].value = self.state.wipe_position
            elif mode in HEATMAP_OF:
                show = 2
                rendered[HEATMAP_OF[mode]].colour[0].use(0)
                reference_float.colour[0].use(1)
                self.pane_programs[show]["full_scale_lsb"].value = self.state.heat_full_scale_lsb
            else:
                show = 0
                shown[mode].colour[0].use(0)
            self.pane_vaos[show].render(moderngl.TRIANGLES, vertices=3)
        part = self._part_done("panes shown", part)
        self._measure_errors(frame, rendered, reference_float)
        part = self._part_done("error figures", part)
        self._render_thumbnails(frame)
        part = self._part_done("pass strip", part)
        self._measure_probe(frame, rendered, reference_float)
        part = self._part_done("probe", part)
        self._check_facing(frame)
        part = self._part_done("facing away", part)
        self.tour.measure(frame, rendered)  # last: it may draw the OIM target again
        self._part_done("tour figures", part)
        return frame

    def _check_facing(self, frame) -> None:
        """`oim shot`'s facing-away warning, for the view on screen: measured when the picture settles
        after the model, the camera or the lighting changed. It joins the notice when it comes, leaves
        when it goes, and a notice the user closed stays closed while it holds."""
        from oim.core.lighting.light import FACING_AWAY_WARNING, facing_away_warning

        looks = (self.scene, self.state.camera, self.state.lighting())
        if looks == self._facing_looks:
            return
        if time.perf_counter() - self._last_change < 0.15:
            self.request_redraw(1)  # come back once the picture settles: no extra draw per frame of a drag
            return
        self._facing_looks = looks
        fraction = (self.reference_scene or self.scene).facing_away_fraction(frame)
        self.ctx.screen.use()
        note = facing_away_warning(fraction, frame.two_sided, "B (two-sided lighting)") if fraction > FACING_AWAY_WARNING else ""
        lines = [line for line in self.notice_message.split("\n") if line]
        shown = self.facing_note in lines
        lines = [line for line in lines if line != self.facing_note]
        if note and (shown or not self.facing_note):  # a new warning, or the shown one with its new figure
            lines.append(note)
        self.facing_note = note
        self.notice_message = "\n".join(lines)

    def _with_wireframe(self, frame, rendered: dict) -> dict:
        """What the panes show: with the wireframe on, copies of the per-vertex and OIM renders with
        the tessellation over them. The renders themselves stay as drawn: the error figures, the
        heatmaps and the probe measure them."""
        if not self.state.wireframe:
            return rendered
        from oim.gl.wireframe import WIREFRAME_MODES, WireframeOverlay

        if self.wireframe_overlay is None:
            self.wireframe_overlay = WireframeOverlay(self.ctx)
        shown = dict(rendered)
        for mode in WIREFRAME_MODES:
            if mode.value in rendered:
                shown[mode.value] = self.wireframe_overlay.over(self.scene, frame, rendered[mode.value], key=mode)
        return shown

    def _measure_probe(self, frame, rendered, reference_float) -> None:
        """The probe's numbers for this frame: they follow the light while it moves."""
        from oim.gl.probe import LiveProbe
        from oim.viewer.probe_panel import probe_pixel_in

        if self.state.probe is None:
            self.probe = self.probe_gpu = None
            return
        if self._live_probe is None:
            self._live_probe = LiveProbe(self.scene)
        x, y = probe_pixel_in(self.pane_rects()[0], self.state.probe)
        x, y = min(x, self.scene.size[0] - 1), min(y, self.scene.size[1] - 1)
        self.probe, self.probe_gpu = self._live_probe.measure(frame, x, y, rendered, reference_float)
        self.ctx.screen.use()

    def _release_probe(self) -> None:
        if self._live_probe is not None:
            self._live_probe.release()
            self._live_probe = None

    def _measure_errors(self, frame, rendered, reference_float) -> None:
        """Max and RMSE of each shown mode against the reference, reduced on the GPU (16 bytes read
        back a mode): when the picture settles, and at most twice a second while it keeps changing."""
        now = time.perf_counter()
        if self.state.version == self._errors_version:
            return
        if reference_float is None:  # no pane shows the reference: nothing to measure against
            self.errors_of = self.maps
            return
        if now - self._last_change < 0.15 and now - self._errors_time < 0.5:
            self.request_redraw(1)  # come back to measure once the picture settles
            return
        if self.reference_scene is None:  # one surface: the reference's coverage is the measured pixels
            errors = {mode: self.error_reduction.measure(target.colour[0], reference_float.colour[0]) for mode, target in rendered.items()}
            if all(errors.values()):  # None: the reference covers no pixel
                self.pane_errors = {mode: (error.max_lsb, error.rmse_lsb) for mode, error in errors.items()}
            self.ctx.screen.use()
        else:
            from oim.core.metrics import error_metrics
            from oim.gl.scene import reference_and_mask

            # High-to-low: the pixels both surfaces cover, as `oim shot` measures them (read back on the CPU).
            reference, mask = reference_and_mask(self.scene, self.reference_scene, frame, reference_drawn=True)
            if mask.any():
                self.pane_errors = {}
                for mode, target in rendered.items():
                    metrics = error_metrics(target.read_uint8(), reference, mask)  # uint8 k counts as the float read's k/255
                    self.pane_errors[mode] = (metrics.max_lsb, metrics.rmse_lsb)
            self.ctx.screen.use()
        self._errors_version, self._errors_time = self.state.version, now
        self.errors_of = self.maps

    def _render_thumbnails(self, frame) -> None:
        """The pass strip: each pass's own contribution and the framebuffer after it."""
        # What the thumbnails show: not the panes' layout, the wipe or the heatmap scale, which
        # also bump the state's version.
        shows = (self.state.camera, self.state.lighting(), frame.plan, self.thumbnails.textures, self.thumbnails.precision)
        if self._thumb_shows == shows or not self.state.show_pass_strip:
            return
        now = time.perf_counter()
        enough = len(self._thumb_targets) >= 2 * self._strip_length(frame.plan)  # a plan grown by a light needs its thumbnails now
        if enough and now - self._last_change < 0.15 and now - self._thumb_time < 0.25:
            self.request_redraw(1)  # during a drag or a sweep, four times a second is enough
            return
        self._thumb_shows, self._thumb_time = shows, now
        self._draw_thumbnails(frame.plan)

    def _draw_thumbnails(self, plan) -> None:
        from oim.core.lighting.passes import Blend
        from oim.core.lighting.precision import TargetFormat
        from oim.gl.modes import ModeName
        from oim.gl.resources import RenderTarget

        thumbs = self.thumbnails
        self.thumbnail_renders += 1
        while len(self._thumb_targets) < 2 * self._strip_length(plan):
            target = RenderTarget(self.ctx, thumbs.size, TargetFormat.RGBA8)
            target.colour[0].swizzle = "RGB1"  # OIM writes alpha 0; ImGui would draw it transparent
            self._thumb_targets.append(target)
        base = thumbs.frame(self.state.camera, self.state.lighting())  # its own (square) projection
        oim = thumbs.modes[ModeName.OIM]
        self.strip_labels = None
        if base.strategy != "blend":  # the strategy's draws, from one frame drawn with a recorder
            self.strip_labels = oim.render_strategy_strip(replace(base, plan=tuple(plan)), self._thumb_targets)
            self.ctx.screen.use()
            return
        for index, step in enumerate(plan):
            alone = replace(step, blend=Blend.ADD, skipped="") if step.map_index is not None else step
            oim.render(replace(base, plan=(alone,)), self._thumb_targets[2 * index])
        after = self._thumb_targets[1: 2 * len(plan): 2]
        if not oim.render_after_each_pass(replace(base, plan=tuple(plan)), after):  # several lights: each prefix drawn
            for index in range(len(plan)):
                oim.render(replace(base, plan=tuple(plan[: index + 1])), after[index])
        self.ctx.screen.use()

    def _strip_length(self, plan) -> int:
        """Thumbnail pairs the strip needs: a plan step each, or for a strategy a draw each and an
        addition a light when lights are summed."""
        from oim.core.lighting.strategies import STRATEGIES

        if self.state.strategy == "blend":
            return len(plan)
        return STRATEGIES[self.state.strategy].strip_length(plan)

    def map_images(self) -> list[int]:
        """ImTextureIDs of the six maps and the atlas preview (made once per bake and storage)."""
        if not self._map_images and self.scene is not None:
            from oim.gl.bake import atlas_preview

            self._map_textures = list(self.scene.textures.textures)  # to unregister: the scene may be gone by then
            ids = [self.ui_renderer.register(texture) for texture in self._map_textures]
            preview = atlas_preview(self.maps)[::-1]  # GL rows go bottom up
            atlas = self.ctx.texture((preview.shape[1], preview.shape[0]), 3, np.ascontiguousarray(preview).tobytes())
            self._atlas_texture = atlas
            self._map_images = ids + [self.ui_renderer.register(atlas)]
        return self._map_images

    def _release_map_images(self) -> None:
        if self._map_images:
            # The maps too: GL names are not always reused, so the renderer's table would keep
            # growing with the wrappers of released textures.
            for texture in self._map_textures:
                self.ui_renderer.unregister(texture)
            self.ui_renderer.unregister(self._atlas_texture)
            self._atlas_texture.release()
        self._map_images = []

    # --- screenshots -------------------------------------------------------------------------

    def screenshot_pixels(self, include_ui: bool = False) -> np.ndarray:
        """(H, W, 3) uint8 of the window, top row first: the panes, with or without the UI."""
        self.draw_frame(include_ui=include_ui)
        width, height = self.window.buffer_size
        raw = self.ctx.screen.read(viewport=(0, 0, width, height), components=3, alignment=1)
        return np.frombuffer(raw, np.uint8).reshape(height, width, 3)[::-1].copy()

    def panes_with_captions(self) -> np.ndarray:
        """The panes side by side with their captions under them, laid out as `oim shot`'s all.png
        (not the window, whose UI would leave grey where it was)."""
        from oim.compose import labelled_row
        from oim.viewer.captions import pane_caption

        pixels = self.screenshot_pixels(include_ui=False)
        if self.scene is None:
            return pixels
        frame, _ = self.current_frame()
        height = pixels.shape[0]
        rects = self.pane_rects()
        width = min(w for _, _, w, _ in rects)  # the last pane takes the odd pixels: every tile at one size
        # labelled_row's font is width / 32 pixels (at least 12), a character about 0.6 of it: wrapped
        # to the tile, a caption never runs on under the next pane.
        characters = max(16, int(width / (0.6 * max(12, width // 32))))
        tiles = [(pixels[height - (y + h): height - y, x: x + width],
                  [part for line in pane_caption(self, index, frame)[1] for part in textwrap.wrap(line, characters)])
                 for index, (x, y, w, h) in enumerate(rects)]
        return labelled_row(tiles)

    def save_screenshot(self) -> Path:
        from oim.compose import save_png

        from oim.state_file import write_state

        path = Path(f"oim-screenshot-{time.strftime('%Y%m%d-%H%M%S')}.png").resolve()
        save_png(path, self.screenshot_pixels(True) if self.include_ui_in_screenshots else self.panes_with_captions())
        # Beside it, the view as data: `oim shot --state NAME.json` draws these panes again, `oim view --state` opens here.
        write_state(path.with_suffix(".json"), self.state, self._pane_size(), self.maps.size if self.maps is not None else self.state.map_size,
                    self.supersample, path.name, tuple(self.window.size))
        print(f"saved {path} and {path.with_suffix('.json').name}", flush=True)
        self.status_message = f"saved {path} and {path.with_suffix('.json').name}"
        self.request_redraw()
        return path
