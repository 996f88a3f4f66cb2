"""The tessellation over a render (`oim shot --wireframe`, W in the viewer): thin lines on a copy.

The lines go on a copy of a mode's target, never on the target itself: the error figures, the
heatmaps and the probe read the renders as they are. Depth comes from the overlay's own depth-only
pass with a polygon offset, because a float OIM target is resolved into RGBA8 without its depth.
"""

from __future__ import annotations

import weakref

import moderngl
import numpy as np

from oim.core.lighting.precision import TargetFormat
from oim.gl.modes import Frame, ModeName
from oim.gl.programs import load_program
from oim.gl.resources import RenderTarget

LINE_COLOUR = (0.35, 0.8, 1.0, 0.7)  # light blue, part transparent: seen on lit and on unlit (black) surfaces
WIREFRAME_MODES = (ModeName.VERTEX, ModeName.OIM)  # the tessellation matters there; the reference is per pixel


class WireframeOverlay:
    """Copies of renders with the mesh's edges drawn over them, one target a mode, kept between frames."""

    def __init__(self, ctx: moderngl.Context):
        self.ctx = ctx
        self.program = load_program(ctx, "wireframe.glsl", {"LINE_COLOUR": f"vec4({', '.join(f'{c:.6f}' for c in LINE_COLOUR)})"})
        self._vaos: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()  # per GpuMesh: released with it
        self._targets: dict = {}

    def over(self, scene, frame: Frame, source: RenderTarget, key=None) -> RenderTarget:
        """A copy of `source` (a render of `scene` with `frame`) with the edges drawn over it."""
        key = key if key is not None else id(source)
        target = self._targets.get(key)
        if target is None or target.size != source.size:
            if target is not None:
                target.release()
            target = self._targets[key] = RenderTarget(self.ctx, source.size, TargetFormat.RGBA8)
        ctx = self.ctx
        ctx.copy_framebuffer(target.framebuffer, source.framebuffer)
        vao = self._vaos.get(scene.mesh)
        if vao is None:
            vao = self._vaos[scene.mesh] = scene.mesh.vertex_array(self.program)
        self.program["model_view_projection"].write(frame.model_view_projection.to_bytes())
        framebuffer = target.framebuffer
        ctx.enable_only(moderngl.DEPTH_TEST | moderngl.BLEND)
        framebuffer.color_mask = (False, False, False, False)
        framebuffer.depth_mask = True
        target.use()  # moderngl applies a framebuffer's masks when it is bound
        framebuffer.clear(depth=1.0)  # the colour mask keeps the copied picture
        ctx.depth_func = "<"
        vao.render(moderngl.TRIANGLES)
        framebuffer.color_mask = (True, True, True, True)
        framebuffer.depth_mask = False
        target.use()
        ctx.depth_func = "<="
        ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA  # type: ignore[assignment]  # moderngl's stubs
        ctx.blend_equation = moderngl.FUNC_ADD  # type: ignore[assignment]  # moderngl's stubs
        ctx.wireframe = True  # the triangles as lines (glPolygonMode), each edge drawn by its faces
        ctx.polygon_offset = (-1.0, -1.0)  # the edges a little in front of their own faces
        vao.render(moderngl.TRIANGLES)
        ctx.polygon_offset = (0.0, 0.0)
        ctx.wireframe = False
        framebuffer.depth_mask = True
        target.use()
        ctx.enable_only(moderngl.NOTHING)
        return target

    def release(self) -> None:
        for target in self._targets.values():
            target.release()
        self._targets.clear()


def wireframe_image(scene, name: ModeName, frame: Frame) -> np.ndarray:
    """(H, W, 3) uint8: the mode's render with the tessellation over it (a shot's picture only)."""
    overlay = WireframeOverlay(scene.ctx)
    try:
        return overlay.over(scene, frame, scene.render(name, frame)).read_uint8()
    finally:
        overlay.release()
