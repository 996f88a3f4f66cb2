"""GL for the strategies' draws other than a blend pass: their programs, uniforms and blend states.

What a draw computes is in oim.core.lighting.strategies (the draw and the values the GPU is given)
and strategy_models (the CPU model); here those values go to the programs in shaders/strategy_*.glsl.
Nothing here draws the mesh: `draw_mesh(program)` is the caller's (the executor's), which binds
the program's vertex array, target, depth state and camera.
"""

from __future__ import annotations

from typing import Sequence

import moderngl
import numpy as np

from oim.core.lighting.precision import PrecisionModel, TargetFormat
from oim.core.lighting.sampling import WEIGHT_BITS
from oim.core.lighting.strategies import (
    ACCUM_ONE, MAX_TEXTURE_UNITS, Draw, DrawKind, combine_colours, dot3_colour, dot3_light_colour, is_highlight, shader_map_colours,
    shader_tint,
)
from oim.gl.programs import load_program

PROGRAM_FILES = {DrawKind.COMBINE: "strategy_multitex.glsl", DrawKind.DOT3: "strategy_dot3.glsl",
                 DrawKind.SHADER: "strategy_shader.glsl", DrawKind.ACCUMULATE: "strategy_accum.glsl",
                 DrawKind.RETURN: "strategy_accum.glsl"}
FULL_SCREEN = (DrawKind.ACCUMULATE, DrawKind.RETURN)  # drawn as one triangle over the target, not the mesh
# The SHADER draw's map words: each axis's Ni+ - Ni- (-255 ... 255) plus the offset, in a field of 9 bits.
WORD_FIELD_BITS, WORD_OFFSET = 9, 255


def strategy_program(ctx: moderngl.Context, kind: DrawKind, precision: PrecisionModel,
                     units: int = MAX_TEXTURE_UNITS, map_words: bool = False) -> moderngl.Program:
    """The program of a draw kind at this precision (8-bit stages where the target is fixed point).
    map_words: the SHADER program that reads the maps as one texture of words (packed_map_words),
    filtered in the shader, rather than two RGB textures filtered by the sampler."""
    eight_bit = int(precision.target is TargetFormat.RGBA8)
    defines = {
        DrawKind.COMBINE: {"N_UNITS": units, "EIGHT_BIT_STAGES": eight_bit},
        DrawKind.DOT3: {"EIGHT_BIT_STAGES": eight_bit},
        DrawKind.SHADER: ({"FIXED_POINT_WORDS": 1, "WEIGHT_BITS": WEIGHT_BITS, "WORD_FIELD_BITS": WORD_FIELD_BITS, "WORD_OFFSET": WORD_OFFSET}
                          if map_words else {"FIXED_POINT_WORDS": 0}),
        DrawKind.ACCUMULATE: {"ACCUM_ONE": float(ACCUM_ONE), "RETURN_STEP": 0},
        DrawKind.RETURN: {"ACCUM_ONE": float(ACCUM_ONE), "RETURN_STEP": 1},
    }[kind]
    return load_program(ctx, PROGRAM_FILES[kind], defines)


def set_draw_uniforms(program: moderngl.Program, draw: Draw, precision: PrecisionModel, *,
                      maps: Sequence[moderngl.Texture] = (), normal_map: moderngl.Texture | None = None,
                      source: moderngl.Texture | None = None) -> None:
    """Bind what the draw reads and set its uniforms. maps: the six illumination maps (COMBINE), or
    for SHADER the two textures of packed_maps or the one of packed_map_words; normal_map: the
    RGB (N + 1) / 2 map (DOT3); source: the colour buffer the term was drawn into (ACCUMULATE)
    or the accumulation target (RETURN), read at the fragment's pixel."""
    if draw.kind is DrawKind.COMBINE:
        units = program["term_colours"].array_length
        if len(draw.steps) > units:
            raise ValueError(f"{len(draw.steps)} terms for a program of {units} texture units")
        for unit, step in enumerate(draw.steps):
            maps[step.map_index].use(unit)
        colours = combine_colours(draw, precision) + [(0.0, 0.0, 0.0)] * (units - len(draw.steps))
        program["term_maps"].value = tuple(range(units))
        program["term_colours"].write(np.asarray(colours, dtype="f4").tobytes())
        program["term_count"].value = len(draw.steps)
    elif draw.kind is DrawKind.SHADER:
        for unit, (texture, name) in enumerate(zip(maps, ("map_words",) if len(maps) == 1 else ("positive_maps", "negative_maps"))):
            texture.use(unit)
            program[name].value = unit
        program["map_colours"].write(np.asarray(shader_map_colours(draw, precision), dtype="f4").tobytes())
        program["highlight"].value = is_highlight(draw)
        program["squarings"].value = int(draw.value).bit_length() - 1 if is_highlight(draw) else 0
        program["tint"].value = shader_tint(draw, precision)
    elif draw.kind is DrawKind.DOT3:
        normal_map.use(0)
        program["normal_map"].value = 0
        program["light_as_colour"].value = dot3_light_colour(draw, precision)
        program["dot3_colour"].value = dot3_colour(draw, precision)
    elif draw.kind in FULL_SCREEN:
        source.use(0)
        program["source"].value = 0
        if draw.kind is DrawKind.ACCUMULATE:
            program["accumulate_value"].value = draw.sign * draw.value
        else:
            program["return_gain"].value = draw.value
            program["ceiling"].value = 1.0 if precision.target is TargetFormat.RGBA8 else float(np.finfo(np.float32).max)
    else:
        raise ValueError(f"a {draw.kind.value} draw is a blend pass: oim_pass.glsl draws it")


def packed_maps(stored: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The six stored maps (6, ...) as the SHADER draw reads them where the map words do not serve
    (mip-maps, nearest, float maps): two RGBA images (..., 4), Nx+ Ny+ Nz+ and Nx- Ny- Nz- (alpha 0),
    the same stored values and dtype."""
    stored = np.asarray(stored)
    alpha = np.zeros(stored.shape[1:], stored.dtype)
    return tuple(np.ascontiguousarray(np.stack([stored[side], stored[side + 2], stored[side + 4], alpha], axis=-1)) for side in (0, 1))


def packed_map_words(stored: np.ndarray) -> np.ndarray | None:
    """The six stored 8-bit maps (6, ...) as the SHADER draw's words (...) uint32: for axis k, bits
    [9k, 9k + 9) hold Nk+ - Nk- + 255. None where the words cannot hold them: maps that are not
    8-bit, or a texel with both halves of an axis non-zero (a bake never makes one: Ni+ is N's
    positive part, Ni- its negative part)."""
    stored = np.asarray(stored)
    if stored.dtype != np.uint8 or stored.shape[0] != 6 or ((stored[0::2] > 0) & (stored[1::2] > 0)).any():
        return None
    difference = stored[0::2].astype(np.int64) - stored[1::2].astype(np.int64) + WORD_OFFSET
    return np.ascontiguousarray(sum(difference[axis] << (WORD_FIELD_BITS * axis) for axis in range(3)).astype(np.uint32))


def set_blend_state(ctx: moderngl.Context, draw: Draw) -> None:
    """ONE, ONE added or reverse-subtracted by the draw's sign; GL_RETURN replaces the target (no blending)."""
    if draw.kind is DrawKind.RETURN:
        ctx.disable(moderngl.BLEND)
        return
    ctx.enable(moderngl.BLEND)
    ctx.blend_func = moderngl.ONE, moderngl.ONE
    ctx.blend_equation = moderngl.FUNC_REVERSE_SUBTRACT if draw.sign < 0 and draw.kind is DrawKind.COMBINE else moderngl.FUNC_ADD


def full_screen_vertex_array(ctx: moderngl.Context, program: moderngl.Program) -> moderngl.VertexArray:
    """A vertex array with no buffer: fullscreen_triangle.glsl makes its three corners from gl_VertexID."""
    return ctx.vertex_array(program, [])


def run_full_screen(vertex_array: moderngl.VertexArray) -> None:
    vertex_array.render(moderngl.TRIANGLES, vertices=3)

