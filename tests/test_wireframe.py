"""The wireframe overlay (`oim shot --wireframe`, W in the viewer): lines where the edges are, none
elsewhere, and the renders that are measured left as they were drawn."""

import numpy as np
import pytest
from pyglm import glm

from oim.core.camera import OrbitCamera
from oim.core.lighting.light import Lighting
from oim.core.lighting.precision import PRECISIONS
from oim.core.mesh.model import build_model
from oim.core.unwrap.atlas import prepare_atlas
from oim.gl.bake import bake_oim_maps
from oim.gl.modes import ModeName
from oim.gl.scene import SceneRenderer
from oim.gl.wireframe import LINE_COLOUR, WireframeOverlay

SIZE = (128, 128)


def _scene(ctx, positions, faces, precision="8bit"):
    positions = np.asarray(positions, float)
    normals = np.tile([0.0, 0.0, 1.0], (len(positions), 1))
    uvs = positions[:, :2] * 0.5 + 0.5
    model, _ = prepare_atlas(build_model("quads", positions, np.asarray(faces), normals, uvs))
    maps = bake_oim_maps(ctx, model, 64)
    return SceneRenderer(ctx, model, maps, PRECISIONS[precision], "bilinear", SIZE)


def _pixel(frame, point) -> tuple[int, int]:
    """The (row from the top, column) a model-space point lands on."""
    clip = frame.model_view_projection * glm.vec4(*point, 1.0)
    x, y = (clip.x / clip.w * 0.5 + 0.5) * SIZE[0], (clip.y / clip.w * 0.5 + 0.5) * SIZE[1]
    return SIZE[1] - 1 - int(y), int(x)


@pytest.mark.parametrize("precision", ["8bit", "32f"])
def test_lines_on_the_edges_none_inside_and_the_render_untouched(gl_ctx, precision):
    # A square of two triangles facing the camera: its diagonal is an edge, the triangles' middles are not.
    scene = _scene(gl_ctx, [(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], [(0, 1, 2), (0, 2, 3)], precision)
    overlay = WireframeOverlay(gl_ctx)
    try:
        frame = scene.frame(OrbitCamera(yaw_deg=0.0, pitch_deg=0.0), Lighting((0.0, 0.0, 1.0)))
        plain = scene.image_uint8(ModeName.OIM, frame).astype(int)
        source = scene.render(ModeName.OIM, frame)
        lined = overlay.over(scene, frame, source).read_uint8().astype(int)
        assert np.array_equal(source.read_uint8(), plain)  # what the error figures read is as drawn
        on_diagonal = [_pixel(frame, (t, t, 0.0)) for t in np.linspace(-0.6, 0.6, 7)]
        inside = [_pixel(frame, (0.5, -0.5, 0.0)), _pixel(frame, (-0.5, 0.5, 0.0))]
        for row, column in on_diagonal:  # the line colour blended over the lit square: bluer than it was
            near = lined[row - 1: row + 2, column - 1: column + 2] - plain[row - 1: row + 2, column - 1: column + 2]
            assert (near[..., 2] - near[..., 0]).max() > 20 * LINE_COLOUR[3], (row, column)
        for row, column in inside:
            assert np.array_equal(lined[row - 3: row + 4, column - 3: column + 4], plain[row - 3: row + 4, column - 3: column + 4])
    finally:
        overlay.release()
        scene.release()
