"""High-to-low baking: rays from the low-poly find the high-poly's normals."""

import numpy as np
import trimesh

from oim.core.mesh.model import build_model
from oim.core.mesh.transfer import HighPolySurface, simplify
from oim.core.unwrap.atlas import prepare_atlas


def sphere(subdivisions, bumps=0.0):
    s = trimesh.creation.icosphere(subdivisions=subdivisions)
    v = np.asarray(s.vertices)
    r = 1 + bumps * np.sin(25 * v[:, 0]) * np.sin(25 * v[:, 1]) * np.sin(25 * v[:, 2])
    return build_model("sphere", v * r[:, None], s.faces, None if bumps else v, normalise=False)


def test_rays_find_the_high_poly_normal_both_ways():
    high = sphere(5)
    surface = HighPolySurface(high)
    directions = np.random.default_rng(2).normal(size=(2000, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    outside, inside = directions * 1.02, directions * 0.97  # a low-poly surface lies both sides of the high one
    for points in (outside, inside):
        result = surface.transfer(points, directions, max_distance=0.1)
        assert result.hit.all()
        angle = np.degrees(np.arccos(np.clip((result.normals * directions).sum(axis=1), -1, 1)))
        assert angle.max() < 1.0
    missed = surface.transfer(directions * 1.5, directions, max_distance=0.1)  # beyond the maximum distance
    assert not missed.hit.any() and np.allclose(missed.normals, directions, atol=1e-6)


def test_simplify_keeps_the_model_in_place_and_near_the_face_count():
    high = sphere(5, bumps=0.01)
    low = simplify(high, 1000)
    assert 900 <= len(low.faces) <= 1100
    assert abs(np.linalg.norm(low.positions, axis=1).mean() - np.linalg.norm(high.positions, axis=1).mean()) < 0.01


def test_baked_low_poly_maps_carry_the_high_poly_normals(gl_ctx):
    from oim.gl.bake import bake_oim_maps, rasterise_surface

    high = sphere(6)
    low, atlas = prepare_atlas(sphere(2))
    maps = bake_oim_maps(gl_ctx, low, 256, atlas.gutter_uv, source=high, use_cache=False)
    assert maps.notes["transfer_misses"] == 0
    _, positions = rasterise_surface(gl_ctx, low, 256)
    covered = maps.covered
    radial = positions[covered][:, :3] / np.linalg.norm(positions[covered][:, :3], axis=1, keepdims=True)
    angle = np.degrees(np.arccos(np.clip((maps.normals[covered] * radial).sum(axis=1), -1, 1)))
    # The low-poly's own interpolated normals are off by up to ~5 degrees on a 320-face sphere;
    # the transferred ones follow the 81,920-face sphere.
    assert np.percentile(angle, 99) < 0.5


def test_oim_on_a_simplified_bumpy_model_beats_per_vertex(gl_ctx, tmp_path):
    from scenes import low_against_high

    from oim.core.camera import OrbitCamera
    from oim.core.lighting.light import Lighting
    from oim.gl.bake import bake_oim_maps

    high = sphere(6, bumps=0.015)
    low, atlas = prepare_atlas(simplify(high, 3000))
    maps = bake_oim_maps(gl_ctx, low, 1024, atlas.gutter_uv, source=high, use_cache=False)
    vertex, oim, _, _ = low_against_high(gl_ctx, low, high, maps, OrbitCamera(), Lighting((0.3, 0.5, 0.8)), (320, 320))
    assert oim.rmse_lsb < 0.6 * vertex.rmse_lsb, (oim, vertex)


def test_supersampling_averages_the_four_texels_of_a_bake_twice_the_size(gl_ctx):
    from oim.gl.bake import bake_oim_maps

    model, atlas = prepare_atlas(sphere(3))
    fine = bake_oim_maps(gl_ctx, model, 256, atlas.gutter_uv, use_cache=False)
    coarse = bake_oim_maps(gl_ctx, model, 128, atlas.gutter_uv, use_cache=False, supersample=True)
    children = fine.covered.reshape(128, 2, 128, 2)
    full = children.all(axis=(1, 3))  # texels whose four children are all covered
    average = fine.normals.reshape(128, 2, 128, 2, 3).sum(axis=(1, 3))
    average /= np.linalg.norm(average, axis=-1, keepdims=True)
    assert full.mean() > 0.5
    assert np.abs(coarse.normals[full] - average[full]).max() < 1e-4
