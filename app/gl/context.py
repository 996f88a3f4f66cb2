"""A headless OpenGL context through EGL, with an actionable message when none can be made."""

from __future__ import annotations

import moderngl

from app.errors import OimError

REQUIRED_GL_VERSION = 330


def create_headless_context() -> moderngl.Context:
    """An OpenGL 3.3+ core context with no window and no X server (Mesa llvmpipe works)."""
    try:
        ctx = moderngl.create_context(standalone=True, backend="egl", require=REQUIRED_GL_VERSION)
    except Exception as error:
        reason = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
        raise OimError(
            f"cannot create an OpenGL {REQUIRED_GL_VERSION // 100}.{REQUIRED_GL_VERSION % 100 // 10} context through EGL "
            f"({reason}); install Mesa's EGL driver (Debian/Ubuntu: apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri), "
            "and on a machine with several drivers pick Mesa with "
            "__EGL_VENDOR_LIBRARY_FILENAMES=/usr/share/glvnd/egl_vendor.d/50_mesa.json"
        ) from None
    return ctx


def renderer_name(ctx: moderngl.Context) -> str:
    return f"{ctx.info['GL_RENDERER']} ({ctx.info['GL_VERSION']})"
