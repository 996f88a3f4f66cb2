"""The original demo's terrain: full-resolution maps over geometry subsampled by 16."""

import numpy as np

from oim.core.mesh.terrain import Z_UP_TO_Y_UP, fractal_heights, heightfield_mesh, terrain_models


def test_the_subsampled_terrain_is_the_same_surface_every_sixteenth_sample():
    high, low = terrain_models(samples=129, subsample=16)
    assert len(low.faces) == 2 * 8 * 8 and len(high.faces) == 2 * 128 * 128
    # Each low-poly vertex is a high-poly vertex.
    high_points = {tuple(p) for p in np.round(high.positions, 6)}
    assert all(tuple(p) in high_points for p in np.round(low.positions, 6))
    assert (high.normals[:, 2] > 0).all()  # z-up heightfield: no normal faces down, Nz- is empty
    heights = fractal_heights(129)
    assert np.abs(heights).max() == 1.0 and heights.std() > 0.1


def test_terrain_skips_nz_minus_and_oim_beats_per_vertex_from_above(gl_ctx):
    from scenes import low_against_high

    from oim.core.camera import OrbitCamera
    from oim.core.lighting.light import Lighting
    from oim.core.unwrap.atlas import OWN_UV_GUTTER
    from oim.gl.bake import bake_oim_maps

    high, low = terrain_models(samples=257, subsample=16)
    maps = bake_oim_maps(gl_ctx, low, 512, OWN_UV_GUTTER, source=high, use_cache=False)
    assert maps.statistics()[5].max_value == 0.0  # Nz-
    top = OrbitCamera(yaw_deg=0, pitch_deg=89)
    vertex, oim, mask, frame = low_against_high(gl_ctx, low, high, maps, top, Lighting((0.6, 0.5, 0.3)), (256, 256), Z_UP_TO_Y_UP)
    assert [s.map_name for s in frame.plan if not s.drawn] == ["Nz-"]
    assert mask.mean() > 0.3
    assert oim.rmse_lsb < 0.5 * vertex.rmse_lsb, (oim, vertex)


def test_the_light_reaches_object_space_through_the_model_matrix(gl_ctx):
    from oim.core.camera import OrbitCamera
    from oim.core.lighting.light import Lighting
    from oim.core.lighting.precision import PRECISIONS
    from oim.gl.bake import bake_oim_maps
    from oim.gl.scene import SceneRenderer

    low = heightfield_mesh(fractal_heights(33), 1)
    maps = bake_oim_maps(gl_ctx, low, 64, use_cache=False)
    scene = SceneRenderer(gl_ctx, low, maps, PRECISIONS["8bit"], "bilinear", (32, 32), Z_UP_TO_Y_UP)
    try:
        frame = scene.frame(OrbitCamera(), Lighting((0.0, 1.0, 0.0)))  # world up
    finally:
        scene.release()
    assert np.allclose(frame.light_object, (0.0, 0.0, 1.0), atol=1e-6)  # the terrain's up
