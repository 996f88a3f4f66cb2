"""Shader programs from `shaders/*.glsl`: one file a program, `#include`, and defines from Python.

Each file holds its stages between `#if defined VERTEX_SHADER` / `#elif defined FRAGMENT_SHADER`;
the stage macro and any `defines` are inserted as `#define` lines after `#version`, so a constant
shared with Python lives only in Python.
"""

from __future__ import annotations

import re
from functools import cache

import moderngl

from oim.resources import resource_dir

_INCLUDE = re.compile(r'^\s*#include\s+"([^"]+)"\s*$', re.M)


@cache
def shader_source(name: str) -> str:
    """The file's text with every `#include "file"` replaced by that file's text (recursively)."""
    text = (resource_dir("shaders") / name).read_text()
    return _INCLUDE.sub(lambda match: shader_source(match.group(1)), text)


def stage_source(name: str, stage: str, defines: dict[str, object] | None = None) -> str:
    from oim.core.lighting.passes import MAX_LIGHTS

    version, _, body = shader_source(name).partition("\n")
    every = {"MAX_LIGHTS": MAX_LIGHTS, **(defines or {})}  # constants Python and every shader share
    lines = [version, f"#define {stage}"] + [f"#define {key} {value}" for key, value in every.items()]
    return "\n".join(lines) + "\n" + body


def load_program(ctx: moderngl.Context, name: str, defines: dict[str, object] | None = None) -> moderngl.Program:
    """The program of this file and defines, compiled once per context and shared by every caller,
    who sets each uniform it uses before it draws. Never release one: the context does.

    llvmpipe compiles a program's machine code at its first draws, about 30 ms for a scene's
    modes, which every model of a batch and every model the viewer opens paid again.
    """
    if ctx.extra is None:
        ctx.extra = {}  # moderngl's slot for its users' data; moderngl-window keeps a dict there too
    programs = ctx.extra.setdefault("oim.programs", {})
    key = (name, tuple(sorted((defines or {}).items())))
    if key not in programs:
        programs[key] = ctx.program(vertex_shader=stage_source(name, "VERTEX_SHADER", defines),
                                    fragment_shader=stage_source(name, "FRAGMENT_SHADER", defines))
    return programs[key]
