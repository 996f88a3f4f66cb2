"""The project's moderngl renderer for ImGui 1.92: a UI frame drawn offscreen shows its text."""

import numpy as np
from imgui_bundle import imgui  # a dependency: missing, the test run fails, never skips


def draw_frame(text: str | None, size=(320, 120)):
    io = imgui.get_io()
    io.display_size = size
    io.display_framebuffer_scale = (1.0, 1.0)
    io.delta_time = 1 / 60
    imgui.new_frame()
    imgui.set_next_window_pos((0, 0))
    imgui.set_next_window_size(size)
    imgui.begin("test", flags=imgui.WindowFlags_.no_decoration | imgui.WindowFlags_.no_background)
    if text:
        imgui.text(text)
    imgui.end()
    imgui.render()
    return imgui.get_draw_data()


def test_text_pixels_appear_and_the_font_atlas_goes_through_the_texture_protocol(gl_ctx):
    from oim.core.lighting.precision import TargetFormat
    from oim.gl.resources import RenderTarget
    from oim.viewer.imgui_renderer import ImguiRenderer

    context = imgui.create_context()
    imgui.get_io().set_ini_filename("")  # no imgui.ini in the working folder
    try:
        renderer = ImguiRenderer(gl_ctx)
        assert imgui.get_io().backend_flags & imgui.BackendFlags_.renderer_has_textures
        target = RenderTarget(gl_ctx, (320, 120), TargetFormat.RGBA8)
        try:
            images = []
            for text in ("Orthogonal Illumination Maps", None):
                draw_data = draw_frame(text)
                target.use_and_clear()
                renderer.render(draw_data)
                images.append(target.read()[..., :3])
            atlas = [t for t in draw_data.textures if t.status == imgui.ImTextureStatus.ok]
            assert atlas and atlas[0].tex_id != 0  # created by the backend, as 1.92 asks
            with_text, without = images
            lit = with_text.max(axis=-1) > 0.5
            assert 200 < lit.sum() < 0.3 * lit.size  # glyph pixels, not a filled block
            assert without.max() < 0.5  # and they come from the text, not from clearing or a quad
            rows = np.nonzero(lit.any(axis=1))[0]
            assert rows.min() < 30  # the first line, at the top of the window
        finally:
            target.release()
            renderer.release()
    finally:
        imgui.destroy_context(context)
