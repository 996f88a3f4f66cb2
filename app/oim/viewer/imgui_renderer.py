"""A moderngl renderer for Dear ImGui >= 1.92 (imgui-bundle), with the new texture protocol.

ImGui 1.92 no longer hands the backend one font atlas at start-up: with
`ImGuiBackendFlags_RendererHasTextures` set, every frame's `ImDrawData.textures` lists textures
whose status asks the backend to create them (WantCreate), update rectangles of them
(WantUpdates) or destroy them (WantDestroy); the backend answers with `set_tex_id` and
`set_status(OK / Destroyed)`. moderngl-window 3.1.1's integration predates this (it calls the
removed `get_tex_data_as_rgba32`), hence this module.

Our own GL textures (the panes' thumbnails, the maps) are shown with `register(texture)`, which
returns the ImTextureID to pass to `imgui.image`.
"""

from __future__ import annotations

import ctypes

import moderngl
import numpy as np
from imgui_bundle import imgui
from pyglm import glm

from oim.gl.programs import load_program


class ImguiRenderer:
    def __init__(self, ctx: moderngl.Context):
        self.ctx = ctx
        self.program = load_program(ctx, "imgui.glsl")
        self.vertex_buffer = ctx.buffer(reserve=1 << 16, dynamic=True)
        self.index_buffer = ctx.buffer(reserve=1 << 16, dynamic=True)
        self.vao = ctx.vertex_array(
            self.program, [(self.vertex_buffer, "2f 2f 4f1", "in_position", "in_uv", "in_colour")],
            self.index_buffer, index_element_size=imgui.INDEX_SIZE,
        )
        self._textures: dict[int, moderngl.Texture] = {}  # ImTextureID -> texture
        self._owned: set[int] = set()  # the ones ImGui asked us to create
        # Indices are 32-bit in imgui-bundle, so ImGui never needs a vertex offset per command.
        imgui.get_io().backend_flags |= imgui.BackendFlags_.renderer_has_textures

    # --- textures -------------------------------------------------------------------------

    def register(self, texture: moderngl.Texture) -> int:
        """Make one of our textures drawable by `imgui.image`; the id is the GL name."""
        self._textures[texture.glo] = texture
        return texture.glo

    def own_texture_ids(self) -> set[int]:
        """The textures ImGui asked for (its font atlas): what text is drawn from."""
        return set(self._owned)

    def unregister(self, texture: moderngl.Texture) -> None:
        self._textures.pop(texture.glo, None)

    def update_textures(self, textures) -> None:
        """Answer every request in `ImDrawData.textures` (or `platform_io.textures`)."""
        for tex in textures:
            status = tex.status
            if status == imgui.ImTextureStatus.want_create:
                self._create(tex)
            elif status == imgui.ImTextureStatus.want_updates:
                self._update(tex)
            elif status == imgui.ImTextureStatus.want_destroy and tex.unused_frames > 0:
                self._destroy(tex)

    def _create(self, tex) -> None:
        if tex.format != imgui.ImTextureFormat.rgba32:
            raise ValueError(f"unsupported ImGui texture format {tex.format}")
        pixels = np.ascontiguousarray(tex.get_pixels_array()).reshape(tex.height, tex.width, 4)
        texture = self.ctx.texture((tex.width, tex.height), 4, pixels.tobytes())
        texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
        texture.repeat_x = texture.repeat_y = False
        self._textures[texture.glo] = texture
        self._owned.add(texture.glo)
        tex.set_tex_id(texture.glo)
        tex.set_status(imgui.ImTextureStatus.ok)

    def _update(self, tex) -> None:
        texture = self._textures[tex.tex_id]
        pixels = np.asarray(tex.get_pixels_array()).reshape(tex.height, tex.width, 4)
        for rect in tex.updates:  # only the changed rectangles travel to the GPU
            x, y, w, h = rect.x, rect.y, rect.w, rect.h
            block = np.ascontiguousarray(pixels[y:y + h, x:x + w])
            texture.write(block.tobytes(), viewport=(x, y, w, h))
        tex.set_status(imgui.ImTextureStatus.ok)

    def _destroy(self, tex) -> None:
        texture = self._textures.pop(tex.tex_id, None)
        if texture is not None:
            self._owned.discard(texture.glo)
            texture.release()
        tex.set_tex_id(0)
        tex.set_status(imgui.ImTextureStatus.destroyed)

    # --- drawing --------------------------------------------------------------------------

    def render(self, draw_data) -> None:
        """Draw one frame's lists into the bound framebuffer (the window, or a test target)."""
        self.update_textures(draw_data.textures)
        width, height = draw_data.display_size
        scale_x, scale_y = draw_data.framebuffer_scale
        fb_width, fb_height = int(width * scale_x), int(height * scale_y)
        if fb_width <= 0 or fb_height <= 0:
            return
        ctx = self.ctx
        ctx.viewport = (0, 0, fb_width, fb_height)
        ctx.enable_only(moderngl.BLEND)
        ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA, moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA  # type: ignore[assignment]  # moderngl's stubs
        ctx.blend_equation = moderngl.FUNC_ADD  # type: ignore[assignment]  # moderngl's stubs
        left, top = draw_data.display_pos
        projection = glm.ortho(left, left + width, top + height, top, -1.0, 1.0)
        self.program["projection"].write(projection.to_bytes())
        self.program["ui_texture"].value = 0
        ctx.scissor = None
        for commands in draw_data.cmd_lists:
            self._upload(self.vertex_buffer, commands.vtx_buffer.data_address(), commands.vtx_buffer.size() * imgui.VERTEX_SIZE)
            self._upload(self.index_buffer, commands.idx_buffer.data_address(), commands.idx_buffer.size() * imgui.INDEX_SIZE)
            for command in commands.cmd_buffer:
                x0, y0, x1, y1 = command.clip_rect
                x0, y0 = (x0 - left) * scale_x, (y0 - top) * scale_y
                x1, y1 = (x1 - left) * scale_x, (y1 - top) * scale_y
                if x1 <= x0 or y1 <= y0:
                    continue
                ctx.scissor = (int(x0), int(fb_height - y1), int(x1 - x0), int(y1 - y0))  # GL counts from the bottom
                texture = self._textures.get(command.tex_ref.get_tex_id())
                if texture is None:
                    continue
                texture.use(0)
                self.vao.render(moderngl.TRIANGLES, vertices=command.elem_count, first=command.idx_offset)
        ctx.scissor = None
        ctx.disable(moderngl.BLEND)

    @staticmethod
    def _upload(buffer: moderngl.Buffer, address: int, size: int) -> None:
        if buffer.size < size:
            buffer.orphan(max(size, 2 * buffer.size))
        buffer.write(ctypes.string_at(address, size))

    def release(self) -> None:
        for glo in list(self._owned):
            self._textures.pop(glo).release()
        self.vao.release()
        self.vertex_buffer.release()
        self.index_buffer.release()
