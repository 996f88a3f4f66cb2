"""The UV atlas: own UVs when valid, xatlas in a child process, a grid when xatlas fails, a safe cache."""

import numpy as np
import pytest
import trimesh
from scenes import uv_sphere

from oim.core.mesh.model import build_model
from oim.core.unwrap.atlas import grid_atlas, prepare_atlas
from oim.core.unwrap.checks import uv_atlas_problem, uv_coverage


def icosphere_model(subdivisions: int):
    sphere = trimesh.creation.icosphere(subdivisions=subdivisions)
    return build_model(f"icosphere-{subdivisions}", sphere.vertices, sphere.faces)


def test_coverage_counts_texel_centres_strictly_inside():
    uvs = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    faces = np.array([[0, 1, 2], [1, 3, 2]])  # two triangles tiling the square
    coverage = uv_coverage(uvs, faces, 16)
    assert (coverage <= 1).all()
    # Texel centres on the shared diagonal belong to neither; every other centre to exactly one.
    on_diagonal = np.add.outer(np.arange(16), np.arange(16)) == 15
    assert (coverage[~on_diagonal] == 1).all() and (coverage[on_diagonal] == 0).all()


def test_overlapping_and_out_of_range_uvs_are_refused_valid_ones_kept():
    sphere = uv_sphere(16, 8)
    assert uv_atlas_problem(sphere.uvs, sphere.faces) is None
    stacked = sphere.uvs * 0.5  # still inside [0, 1]; now mirror half of it onto the other half
    stacked[:, 0] = np.where(stacked[:, 0] > 0.25, 0.5 - stacked[:, 0], stacked[:, 0])
    assert "overlap" in uv_atlas_problem(stacked, sphere.faces)
    assert "outside [0, 1]" in uv_atlas_problem(sphere.uvs * 2, sphere.faces)
    collapsed = np.zeros_like(sphere.uvs)
    assert "zero area" in uv_atlas_problem(collapsed, sphere.faces)


def test_own_uvs_are_used_without_unwrapping(tmp_path):
    sphere = uv_sphere(16, 8)
    model, info = prepare_atlas(sphere, cache_dir=tmp_path)
    assert info.source == "model" and model is sphere
    assert not list(tmp_path.iterdir())  # nothing unwrapped, nothing cached


def test_grid_atlas_never_overlaps_and_keeps_the_surface():
    model = icosphere_model(3)
    vertex_map, faces, uvs = grid_atlas(model.faces)
    assert uv_atlas_problem(uvs, faces) is None
    assert uvs.min() > 0 and uvs.max() < 1
    # Each new triangle is the old one: same corner vertices, in the same order.
    assert (vertex_map[faces] == model.faces).all()


def test_xatlas_unwrap_is_valid_and_cached(tmp_path):
    model = icosphere_model(2)
    unwrapped, info = prepare_atlas(model, cache_dir=tmp_path)
    assert info.source == "xatlas" and not info.cached
    assert uv_atlas_problem(unwrapped.uvs, unwrapped.faces) is None
    again, info_again = prepare_atlas(model, cache_dir=tmp_path)
    assert info_again.cached and np.array_equal(again.uvs, unwrapped.uvs)


def test_corrupt_cache_entry_is_rebuilt(tmp_path):
    model = icosphere_model(2)
    first, _ = prepare_atlas(model, cache_dir=tmp_path)
    (entry,) = tmp_path.glob("atlas-*.npz")
    entry.write_bytes(entry.read_bytes()[:200])  # truncated, as after a crash mid-write
    rebuilt, info = prepare_atlas(model, cache_dir=tmp_path)
    assert not info.cached and np.array_equal(rebuilt.uvs, first.uvs)
    _, info_after = prepare_atlas(model, cache_dir=tmp_path)
    assert info_after.cached


def test_cached_entry_with_pickled_objects_is_not_loaded(tmp_path):
    model = icosphere_model(1)
    prepare_atlas(model, cache_dir=tmp_path)
    (entry,) = tmp_path.glob("atlas-*.npz")
    np.savez(entry, vertex_map=np.array([object()], dtype=object), faces=np.zeros((1, 3)), uvs=np.zeros((1, 2)),
             source=np.str_("xatlas"), note=np.str_(""))
    _, info = prepare_atlas(model, cache_dir=tmp_path)
    assert not info.cached and info.source == "xatlas"


def test_xatlas_crash_falls_back_to_the_grid(tmp_path, monkeypatch):
    """A worker killed by a signal (xatlas 0.0.11 segfaulted on a whole 81,920-face icosphere) only
    costs the atlas: this process reads the signal, says so, and uses the grid."""
    import sys

    import oim.core.unwrap.atlas as atlas

    crash = [sys.executable, "-c", "import os, signal; os.kill(os.getpid(), signal.SIGSEGV)"]
    monkeypatch.setattr(atlas, "_worker_command", lambda *arguments: crash)
    model = icosphere_model(3)
    unwrapped, info = prepare_atlas(model, cache_dir=tmp_path)
    assert info.source == "grid" and info.is_fallback and "crashed (signal 11)" in info.note
    assert uv_atlas_problem(unwrapped.uvs, unwrapped.faces) is None


def test_dense_icosphere_is_unwrapped_by_xatlas_in_pieces(tmp_path):
    """The 81,920-face icosphere that crashed xatlas whole (and whose quarters xatlas flattens into
    overlapping charts) gets a valid xatlas atlas from the split unwrap, with gutters measured."""
    from oim.core.unwrap.atlas import MIN_GUTTER_TEXELS, xatlas_work_split

    model = icosphere_model(6)
    assert len(model.faces) == 81920
    piece, max_chart_area = xatlas_work_split(model)
    counts = np.bincount(piece)
    assert len(counts) > 1 and counts.max() - counts.min() <= 1 and max_chart_area > 0  # equal halves of halves
    unwrapped, info = prepare_atlas(model, cache_dir=tmp_path, timeout_s=120)
    assert info.source == "xatlas", info.note
    assert uv_atlas_problem(unwrapped.uvs, unwrapped.faces) is None
    assert (unwrapped.positions[unwrapped.faces] == model.positions[model.faces]).all()  # same triangles, same order
    assert info.gutter_uv * 1024 >= MIN_GUTTER_TEXELS


def test_grid_fallback_on_a_dense_mesh_picks_a_larger_map_or_refuses():
    from oim.core.unwrap.atlas import MIN_GUTTER_TEXELS, AtlasInfo, grid_gutter_uv, map_size_for_atlas
    from oim.errors import OimError

    def grid(faces: int) -> AtlasInfo:
        return AtlasInfo("grid", "xatlas took longer than 60 s; fell back", 0.0, False, grid_gutter_uv(faces))

    assert map_size_for_atlas(grid(500), 1024, "m.ply") == (1024, None)  # wide enough as asked
    size, note = map_size_for_atlas(grid(20_480), 1024, "m.ply")
    assert size > 1024 and grid_gutter_uv(20_480) * size >= MIN_GUTTER_TEXELS and "instead of 1024" in note
    assert grid_gutter_uv(20_480) * size / 2 < MIN_GUTTER_TEXELS  # the smallest that works
    with pytest.raises(OimError, match="--simplify .*--unwrap-timeout"):
        map_size_for_atlas(grid(81_920), 1024, "m.ply")
    xatlas = AtlasInfo("xatlas", "unwrapped with xatlas", 0.0, False, 8 / 1200)
    assert map_size_for_atlas(xatlas, 64, "m.ply") == (64, None)  # a chosen small map on a real atlas stays


def test_xatlas_timeout_falls_back_to_the_grid(tmp_path):
    model = icosphere_model(4)
    unwrapped, info = prepare_atlas(model, cache_dir=tmp_path, timeout_s=0.05)
    assert info.source == "grid" and "longer than" in info.note
    assert len(unwrapped.faces) == len(model.faces)
    # Not cached: with time enough, the next run gets the real unwrap.
    _, patient = prepare_atlas(model, cache_dir=tmp_path, timeout_s=120)
    assert patient.source == "xatlas" and not patient.cached


def test_coverage_equals_testing_every_texel_centre_against_every_triangle():
    """The scan conversion against the definition: a centre is counted by each triangle whose three
    edge functions are all of one strict sign there (random triangles, some beyond the borders)."""
    rng = np.random.default_rng(5)
    size = 24
    uvs = rng.uniform(-0.2, 1.2, (90, 2))
    faces = rng.integers(0, len(uvs), (60, 3))
    faces = faces[(faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])]
    y, x = np.mgrid[0:size, 0:size] + 0.5
    expected = np.zeros((size, size), int)
    for a, b, c in uvs[faces] * size:
        def edge(p, q):
            return (q[0] - p[0]) * (y - p[1]) - (q[1] - p[1]) * (x - p[0])
        w = np.stack([edge(a, b), edge(b, c), edge(c, a)])
        expected += (w > 0).all(axis=0) | (w < 0).all(axis=0)
    assert expected.max() >= 3  # the triangles do overlap
    assert np.array_equal(uv_coverage(uvs, faces, size), expected)
