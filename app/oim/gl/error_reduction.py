"""Max and RMSE of a render against the float reference, reduced on the GPU (the viewer's live figures).

Reading a whole pane back each time the picture changes costs a full-image transfer and numpy
work on the CPU; here the error image is folded BLOCK x BLOCK texels at a time until one texel is
left (300 x 498 -> 38 x 63 -> 5 x 8 -> 1 x 1), and 16 bytes come back. The definitions are those
of `oim.core.metrics.error_metrics` (per channel, in LSB, over the covered pixels), against which
the tests check it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import moderngl
import numpy as np

from oim.core.metrics import LSB
from oim.gl.programs import load_program

BLOCK = 8  # texels a side folded by one fragment: three levels reduce a 1280 x 720 pane


@dataclass(frozen=True)
class ReducedError:
    max_lsb: float
    rmse_lsb: float
    pixels: int


class ErrorReduction:
    """Owns its two programs and the intermediate levels (remade when the image size changes)."""

    def __init__(self, ctx: moderngl.Context):
        self.ctx = ctx
        defines = {"BLOCK": BLOCK, "LSB_PER_UNIT": f"{1.0 / LSB:.1f}"}
        self.from_images = load_program(ctx, "error_reduction.glsl", {**defines, "FROM_IMAGES": 1})
        self.fold = load_program(ctx, "error_reduction.glsl", defines)
        self.from_images["source"].value, self.from_images["reference"].value = 0, 1
        self.fold["source"].value = 0
        self._vaos = {program: ctx.vertex_array(program, []) for program in (self.from_images, self.fold)}
        self._size: tuple[int, int] | None = None
        self._levels: list[tuple[moderngl.Texture, moderngl.Framebuffer]] = []

    def _make_levels(self, size: tuple[int, int]) -> None:
        self._release_levels()
        width, height = size
        while True:
            width, height = math.ceil(width / BLOCK), math.ceil(height / BLOCK)
            texture = self.ctx.texture((width, height), 4, dtype="f4")
            texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
            self._levels.append((texture, self.ctx.framebuffer([texture])))
            if width == height == 1:
                break
        self._size = size

    def measure(self, image: moderngl.Texture, reference: moderngl.Texture) -> ReducedError | None:
        """The error of `image` (an 8-bit render) against `reference` (float, alpha = coverage), or
        None when the reference covers no pixel. Leaves the framebuffer binding to the caller."""
        if image.size != reference.size:
            raise ValueError(f"image {image.size} and reference {reference.size} differ in size")
        if image.size != self._size:
            self._make_levels(image.size)
        self.ctx.enable_only(moderngl.NOTHING)
        source: moderngl.Texture | None = None
        for index, (texture, framebuffer) in enumerate(self._levels):
            width, height = texture.size
            framebuffer.viewport = (0, 0, width, height)
            framebuffer.use()
            if index == 0:
                image.use(0)
                reference.use(1)
                self._vaos[self.from_images].render(moderngl.TRIANGLES, vertices=3)
            elif source is not None:
                source.use(0)
                self._vaos[self.fold].render(moderngl.TRIANGLES, vertices=3)
            source = texture
        worst, squares, pixels, _ = np.frombuffer(self._levels[-1][1].read(components=4, dtype="f4"), np.float32)
        if pixels < 0.5:
            return None
        return ReducedError(float(worst), math.sqrt(float(squares) / (3.0 * float(pixels))), int(round(float(pixels))))

    def _release_levels(self) -> None:
        if self._levels:  # as RenderTarget.release: never leave a deleted framebuffer bound
            self.ctx.detect_framebuffer(0).use()
        for texture, framebuffer in self._levels:
            framebuffer.release()
            texture.release()
        self._levels, self._size = [], None

    def release(self) -> None:
        self._release_levels()
        for vao in self._vaos.values():
            vao.release()
