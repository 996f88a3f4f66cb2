"""The executor's GL back end for a strategy's draws (core/lighting/strategies.py): blend draws as
GlBackend draws them, the others with their programs (shaders/strategy_*.glsl, gl/strategy_draws.py).

Depth as GlBackend lays it: a draw that adds to a fresh target lays depth itself (blending off,
equal to adding to zero), any other first draw gets a depth-only pass first. The accumulation
buffer of `accum` is an RGBA32F target of whole steps, emptied by each GL_RETURN; each term is
drawn into a colour buffer of its own (blending off, depth laid by that draw) and read back
full-screen by the GL_ACCUM program.
"""

from __future__ import annotations

from dataclasses import replace

import moderngl
import numpy as np

from oim.core.lighting.executor import Recorder
from oim.core.lighting.passes import Blend
from oim.core.lighting.precision import TargetFormat
from oim.core.lighting.strategies import ACCUM_ONE, STRATEGIES, DrawKind
from oim.core.lighting.strategy_models import stored_rgb_normal_map
from oim.gl.pass_backend import GlBackend, GlTarget
from oim.gl.programs import load_program
from oim.gl.resources import matching_target
from oim.gl.strategy_draws import (
    FULL_SCREEN, full_screen_vertex_array, packed_map_words, packed_maps, run_full_screen, set_blend_state, set_draw_uniforms,
    strategy_program,
)

COLOUR_BUFFER, ACCUMULATION = "colour buffer", "accumulation"  # roles of accum's targets among the mode's


class StrategyResources:
    """What the strategies' draws need beside the OIM mode's own: programs' vertex arrays and the
    RGB normal map of dot3, made on first use and kept by the mode between frames."""

    def __init__(self, ctx: moderngl.Context, mesh):
        self.ctx, self.mesh = ctx, mesh
        self.vertex_arrays: dict = {}  # program -> its vertex array (the mesh's, or none for full-screen)
        self.full_screen: list = []  # the vertex arrays of no buffer, released here (the mesh releases its own)
        self._normal_map = None  # (the illumination textures it goes with, the texture)
        self._packed = None  # (the illumination textures they go with, (positive, negative) textures)

    def vertex_array(self, program: moderngl.Program, full_screen: bool) -> moderngl.VertexArray:
        if program not in self.vertex_arrays:
            if full_screen:
                self.full_screen.append(full_screen_vertex_array(self.ctx, program))
                self.vertex_arrays[program] = self.full_screen[-1]
            else:
                self.vertex_arrays[program] = self.mesh.vertex_array(program)
        return self.vertex_arrays[program]

    def packed_maps(self, textures) -> tuple:
        """The six maps as the shader strategy reads them: 8-bit maps filtered bilinear as one texture
        of words (packed_map_words), filtered in the shader; else two RGB textures (packed_maps),
        filtered by the sampler as the maps are. One texture means the program of map words."""
        if self._packed is None or self._packed[0] is not textures:
            self.release_packed()
            maps = textures.baked
            stored = maps.stored(textures.dtype)
            words = packed_map_words(stored) if textures.filtering == "bilinear" else None
            if words is not None:
                texture = self.ctx.texture((maps.size, maps.size), 1, words, dtype="u4")
                texture.repeat_x = texture.repeat_y = False  # clamped to the edge, as the maps are
                texture.filter = moderngl.NEAREST, moderngl.NEAREST  # an integer texture; the shader filters
                self._packed = (textures, (texture,))
            else:
                self._packed = (textures, tuple(self._texture(maps, textures, image) for image in packed_maps(stored)))
        return self._packed[1]

    def _texture(self, maps, textures, image: np.ndarray) -> moderngl.Texture:
        """An RGBA texture of `image` (S, S, 4) stored, addressed and filtered as the illumination maps are."""
        texture = self.ctx.texture((maps.size, maps.size), 4, image, dtype=textures.dtype)
        texture.repeat_x = texture.repeat_y = False
        source = textures.textures[0]
        if source.filter[0] == moderngl.LINEAR_MIPMAP_LINEAR:
            texture.build_mipmaps(max_level=maps.max_mip_level)
        texture.filter = source.filter
        return texture

    def release_packed(self) -> None:
        if self._packed is not None:
            for texture in self._packed[1]:
                texture.release()
            self._packed = None

    def normal_map(self, textures) -> moderngl.Texture:
        """The (N + 1) / 2 map of these illumination textures' maps, stored and filtered as they are."""
        if self._normal_map is None or self._normal_map[0] is not textures:
            self.release_normal_map()
            maps = textures.baked
            stored = stored_rgb_normal_map(maps.normals, textures.dtype)
            rgba = np.concatenate([stored, np.full((1,) + stored.shape[1:], 255 if stored.dtype == np.uint8 else 1, stored.dtype)])
            self._normal_map = (textures, self._texture(maps, textures, np.ascontiguousarray(np.moveaxis(rgba, 0, -1))))
        return self._normal_map[1]

    def release_normal_map(self) -> None:
        if self._normal_map is not None:
            self._normal_map[1].release()
            self._normal_map = None

    def release(self) -> None:
        for vertex_array in self.full_screen:
            vertex_array.release()
        self.full_screen.clear()
        self.vertex_arrays.clear()
        self.release_normal_map()
        self.release_packed()


class StrategyGlBackend(GlBackend):
    """GlBackend whose draw() takes a strategy's Draw. `resources`: the mode's StrategyResources."""

    def __init__(self, mode, frame, display, size, targets: dict, strategy_name: str, resources: StrategyResources):
        super().__init__(mode, frame, display, size, targets)
        self.strategy, self.resources = STRATEGIES[strategy_name], resources
        self.accumulation_empty = False

    def draw(self, draw, target: GlTarget) -> None:
        if isinstance(draw, tuple) or draw.kind is DrawKind.BLEND:
            super().draw(draw if isinstance(draw, tuple) else draw.steps, target)
        elif draw.kind is DrawKind.ACCUMULATE:
            self._accumulate(draw)
        elif draw.kind is DrawKind.RETURN:
            self._return(draw, target)
        else:
            self._draw_mesh(draw, target)

    def _program(self, kind: DrawKind):
        map_words = kind is DrawKind.SHADER and len(self.resources.packed_maps(self.mode.maps)) == 1
        program = strategy_program(self.ctx, kind, self.precision, self.strategy.texture_units, map_words)
        return program, self.resources.vertex_array(program, kind in FULL_SCREEN)

    def _draw_mesh(self, draw, target: GlTarget) -> None:
        program, vertex_array = self._program(draw.kind)
        normal_map = self.resources.normal_map(self.mode.maps) if draw.kind is DrawKind.DOT3 else None
        maps = self.resources.packed_maps(self.mode.maps) if draw.kind is DrawKind.SHADER else self.mode.maps.textures

        def render() -> None:
            set_draw_uniforms(program, draw, self.precision, maps=maps, normal_map=normal_map)
            program["model_view_projection"].write(self.frame.model_view_projection.to_bytes())
            vertex_array.render(moderngl.TRIANGLES)

        self.draw_with_depth_rules(target, draw.sign > 0, lambda: set_blend_state(self.ctx, draw), render)

    def _accumulation(self) -> GlTarget:
        render_target = self.targets[ACCUMULATION] = matching_target(self.ctx, self.targets.get(ACCUMULATION), TargetFormat.RGBA32F, self.size)
        return GlTarget(render_target)

    def _accumulate(self, draw) -> None:
        """The term into the cleared colour buffer (the blend pass program, depth laid, blending off),
        then GL_ACCUM: the colour buffer times +-w, in whole steps, added to the accumulation."""
        colour_buffer = self.targets[COLOUR_BUFFER] = matching_target(self.ctx, self.targets.get(COLOUR_BUFFER), self.precision.target, self.size)
        (step,) = draw.steps
        buffer_target = GlTarget(colour_buffer)
        self.clear(buffer_target)
        self._draw_pass(replace(step, colour=draw.colour, blend=Blend.ADD), buffer_target)  # fresh: blending off
        accumulation = self._accumulation()
        if not self.accumulation_empty:
            accumulation.render_target.use_and_clear()
            self.accumulation_empty = True
        program, vertex_array = self._program(DrawKind.ACCUMULATE)
        set_draw_uniforms(program, draw, self.precision, source=colour_buffer.colour[0])
        accumulation.render_target.use()
        self.ctx.enable_only(moderngl.BLEND)
        set_blend_state(self.ctx, draw)
        run_full_screen(vertex_array)

    def _return(self, draw, target: GlTarget) -> None:
        """GL_RETURN: the accumulation times the gain, clamped, written over the target; then emptied."""
        accumulation = self._accumulation()
        if not self.accumulation_empty:  # a light with no term
            accumulation.render_target.use_and_clear()
        program, vertex_array = self._program(DrawKind.RETURN)
        set_draw_uniforms(program, draw, self.precision, source=accumulation.render_target.colour[0])
        target.render_target.use()
        self.ctx.enable_only(moderngl.NOTHING)
        run_full_screen(vertex_array)
        self.accumulation_empty = False
        target.fresh = False

    def read_accumulation(self) -> np.ndarray:
        """(H, W, 3) the accumulation buffer's signed value, A / ACCUM_ONE, top row first."""
        return self._accumulation().render_target.read()[..., :3] / ACCUM_ONE


class StrategyStrip(Recorder):
    """The pass strip of a strategy, from one frame drawn with this recorder: for draw k (or a light's
    result added into the sum), what it drew alone in targets[2k] and the target after it in
    targets[2k + 1], RGBA8 targets of the frame's size. An accumulation shows the colour buffer the
    term was drawn into and the signed accumulation buffer after it (a diverging colour map); the
    return, that buffer and the target it wrote. `labels`: (text, sign) a draw, for the strip."""

    def __init__(self, mode, targets: list):
        self.mode, self.targets = mode, targets
        self.labels: list[tuple[str, int]] = []

    def after(self, backend: StrategyGlBackend, operation) -> None:
        index = 2 * len(self.labels)
        if index + 1 >= len(self.targets):
            return
        alone, after = self.targets[index], self.targets[index + 1]
        draw = operation.draw
        if operation.kind == "add":
            self._show(operation.source.render_target, alone)
            self.labels.append((f"+max(0, {operation.source_name})", 1))
        elif draw is None or draw.kind is DrawKind.BLEND:
            steps = operation.steps
            lone = tuple(replace(step, blend=Blend.ADD) if step.map_index is not None else step for step in steps)
            self._draw_alone(backend, lone, alone)
            self.labels.append(("".join(f"{'-' if step.blend is Blend.REVERSE_SUBTRACT else '+'}{step.map_name}" for step in steps),
                                steps[0].blend.sign if steps[0].blend in (Blend.ADD, Blend.REVERSE_SUBTRACT) else 0))
        elif draw.kind is DrawKind.ACCUMULATE:
            self._show(backend.targets[COLOUR_BUFFER], alone)
            self._diverging(backend.targets[ACCUMULATION], after)
            self.labels.append((f"accum {'-' if draw.sign < 0 else '+'}{draw.value:.2f} {draw.steps[0].map_name}", draw.sign))
            return
        elif draw.kind is DrawKind.RETURN:
            self._diverging(backend.targets[ACCUMULATION], alone)
            self.labels.append((f"return x{draw.value:.2f}", 0))
        else:
            self._draw_alone(backend, replace(draw, sign=1), alone)
            maps = " ".join(step.map_name for step in draw.steps) if draw.kind is DrawKind.COMBINE else draw.kind.value
            self.labels.append((f"{'-' if draw.sign < 0 else '+'}({maps})" if draw.kind is DrawKind.COMBINE else maps, draw.sign))
        self._show(operation.target.render_target, after)

    def _draw_alone(self, backend: StrategyGlBackend, draw, target) -> None:
        """The draw on its own, into a cleared thumbnail (a subtraction shown as what it takes away)."""
        lone = GlTarget(target)
        backend.clear(lone)
        backend.draw(draw, lone)

    def _show(self, source, target) -> None:
        if source.format is TargetFormat.RGBA8:
            self.mode.ctx.copy_framebuffer(target.framebuffer, source.framebuffer)
        else:
            self.mode.resolve(source, target)  # the final clamp, as the frame's resolve applies it

    def _diverging(self, accumulation, target) -> None:
        ctx = self.mode.ctx
        program = load_program(ctx, "strategy_diverging.glsl", {"ACCUM_ONE": float(ACCUM_ONE)})
        vertex_array = self.mode.strategy_resources().vertex_array(program, True)
        accumulation.colour[0].use(0)
        program["source"].value = 0
        target.use()
        ctx.enable_only(moderngl.NOTHING)
        run_full_screen(vertex_array)
