"""Hard edges: crease-angle normals, atlas charts cut where the normal jumps, and the error that removes."""

import numpy as np
import pytest
import trimesh

from oim.core.mesh.hard_edged import cad_part, flat_icosphere, net_cube
from oim.core.mesh.model import build_model, crease_normals, load_model
from oim.core.unwrap.atlas import prepare_atlas
from oim.core.unwrap.checks import chart_statistics, hard_edges_spanned
from oim.errors import OimError


def test_a_cube_without_normals_gets_three_flat_normals_per_corner():
    box = trimesh.creation.box()
    model = build_model("box", box.vertices, box.faces)
    assert len(model.positions) == 24  # 8 corners x 3 faces
    # Every face's corners carry exactly that face's normal (computed independently by trimesh).
    assert np.allclose(model.normals[model.faces], np.asarray(box.face_normals)[:, None, :], atol=1e-6)
    assert "crease 30" in model.normals_source


def test_crease_180_smooths_everything_and_small_angles_keep_a_smooth_sphere():
    box = trimesh.creation.box()
    smooth = build_model("box", box.vertices, box.faces, crease_deg=180)
    assert len(smooth.positions) == 8 and np.allclose(np.abs(smooth.normals), 1 / np.sqrt(3), atol=1e-6)
    # An icosphere's neighbouring faces meet at about 16 degrees, but faces across a vertex's fan at
    # over 30: an edge-based crease keeps it smooth, a naive "any face at this vertex" one would not.
    sphere = trimesh.creation.icosphere(subdivisions=2)
    model = build_model("sphere", sphere.vertices, sphere.faces)
    assert len(model.positions) == len(sphere.vertices)
    assert np.abs(model.normals - model.positions / np.linalg.norm(model.positions, axis=1, keepdims=True)).max() < 0.02


def test_crease_split_follows_the_angle_on_a_cylinder():
    cylinder = trimesh.creation.cylinder(radius=1.0, height=1.0, sections=12)  # 30 degrees between side facets
    positions, faces = np.asarray(cylinder.vertices), np.asarray(cylinder.faces)
    sides = np.abs(np.asarray(cylinder.face_normals)[:, 2]) < 0.5
    for crease, side_normals_per_ring_vertex in ((25, 2), (35, 1)):
        vertex_map, new_faces, normals = crease_normals(positions, faces, crease)
        side_corners = np.unique(new_faces[sides])
        ring_vertices = np.unique(vertex_map[side_corners])
        assert len(side_corners) == side_normals_per_ring_vertex * len(ring_vertices)


def test_file_normals_are_kept(tmp_path):
    sphere = trimesh.creation.icosphere(subdivisions=1)
    normals = np.tile([0.0, 0.0, 1.0], (len(sphere.vertices), 1))  # deliberately not the sphere's
    model = build_model("given", sphere.vertices, sphere.faces, normals)
    assert model.normals_source == "file" and np.allclose(model.normals, (0, 0, 1))


def test_float32_formats_too_coarse_for_the_detail_fail_clearly_while_doubles_render(tmp_path):
    box = trimesh.creation.box(extents=(1e-3, 1e-3, 1e-3))
    box.apply_translation((1e6, 1e6, 1e6))  # float32 spacing at 1e6 is 0.0625: the box collapses to a point
    for suffix in ("stl", "ply"):  # both binary, float32
        file = tmp_path / f"far.{suffix}"
        file.write_bytes(box.export(file_type=suffix))
        with pytest.raises(OimError, match=rf"far\.{suffix}: all vertices are at one point; .{suffix} stores float32"):
            load_model(file)
    obj = tmp_path / "far.obj"
    obj.write_text(box.export(file_type="obj", digits=12))
    model = load_model(obj)
    assert len(model.faces) == 12 and len(model.positions) == 24


@pytest.mark.parametrize("suffix", ["3mf", "dae"])
def test_3mf_and_collada_load(tmp_path, suffix):
    box = trimesh.creation.box(extents=(2.0, 1.0, 0.5))
    box.apply_translation((5.0, 0.0, 0.0))
    file = tmp_path / f"box.{suffix}"
    data = box.export(file_type=suffix)
    file.write_bytes(data if isinstance(data, bytes) else data.encode())
    model = load_model(file)
    assert len(model.faces) == 12
    assert np.linalg.norm(model.positions, axis=1).max() == pytest.approx(1.0, abs=1e-6)
    # The box's extents survive the format (2 : 1 : 0.5 after scaling into the unit sphere).
    extent = model.positions.max(axis=0) - model.positions.min(axis=0)
    assert extent / extent[0] == pytest.approx((1.0, 0.5, 0.25), abs=1e-5)


def test_unknown_format_names_the_supported_ones(tmp_path):
    file = tmp_path / "model.blend"
    file.write_bytes(b"BLENDER")
    with pytest.raises(OimError, match=r"model\.blend: unknown model format '\.blend' \(supported: OBJ.*3MF, COLLADA"):
        load_model(file)


def test_own_uvs_spanning_hard_edges_are_refused_and_the_unwrap_cuts_them(tmp_path):
    cube = net_cube()
    assert hard_edges_spanned(cube) == (12, 9)  # 5 shared edges, 4 more meeting them at a shared corner
    unwrapped, info = prepare_atlas(cube, cache_dir=tmp_path)
    assert info.source == "xatlas" and "spans 9 of its 12 hard edges" in info.note
    assert hard_edges_spanned(unwrapped) == (12, 0)
    assert chart_statistics(unwrapped, 1024).charts == 6
    # The old behaviour, kept for the bench: own UVs as they are.
    kept, kept_info = prepare_atlas(cube, cache_dir=tmp_path, cut_hard_edges=False)
    assert kept_info.source == "model" and chart_statistics(kept, 1024).charts == 1


def test_xatlas_charts_never_span_a_hard_edge(tmp_path):
    model = flat_icosphere(2)
    bare = build_model("flat", model.positions, model.faces, model.normals)  # no UVs: xatlas decides
    cut, _ = prepare_atlas(bare, cache_dir=tmp_path)
    spanning, _ = prepare_atlas(bare, cache_dir=tmp_path, cut_hard_edges=False)
    hard, spanned = hard_edges_spanned(cut)
    assert hard == 480 and spanned == 0
    assert hard_edges_spanned(spanning)[1] > 100  # xatlas's default weight grows charts across them


def _oim_against_reference(ctx, model, atlas_dir, size=(400, 400)):
    from oim import defaults
    from oim.core.camera import OrbitCamera
    from oim.core.lighting.light import Lighting, unit_light_direction
    from oim.core.lighting.precision import PRECISIONS
    from oim.core.metrics import error_metrics
    from oim.gl.bake import bake_oim_maps
    from oim.gl.modes import ModeName
    from oim.gl.scene import SceneRenderer

    prepared, atlas = prepare_atlas(model, cache_dir=atlas_dir)
    maps = bake_oim_maps(ctx, prepared, 1024, atlas.gutter_uv, use_cache=False)
    lighting = Lighting(tuple(unit_light_direction(defaults.LIGHT_WORLD)), material=defaults.MATERIAL_COLOUR)
    scene = SceneRenderer(ctx, prepared, maps, PRECISIONS["8bit"], "bilinear", size)
    try:
        frame = scene.frame(OrbitCamera(), lighting)
        reference, mask = scene.reference_float(frame)
        return {mode: error_metrics(scene.image(mode, frame), reference, mask) for mode in (ModeName.VERTEX, ModeName.OIM)}
    finally:
        scene.release()


@pytest.mark.parametrize("make, rmse, p99", [(lambda: flat_icosphere(2), 1.0, 3.0), (net_cube, 1.0, 3.0), (cad_part, 1.5, None)])
def test_oim_on_hard_edged_models_meets_the_figures(gl_ctx, tmp_path, make, rmse, p99):
    from oim.gl.modes import ModeName

    errors = _oim_against_reference(gl_ctx, make(), tmp_path)
    oim = errors[ModeName.OIM]
    assert oim.rmse_lsb <= rmse and (p99 is None or oim.p99_lsb <= p99), oim
    # A bright line along every edge (the texels shared across a hard edge) would show as a large max.
    assert oim.max_lsb < 16


def test_a_flat_cube_looks_the_same_in_all_three_modes(gl_ctx, tmp_path):
    from oim.gl.modes import ModeName

    box = trimesh.creation.box()
    errors = _oim_against_reference(gl_ctx, build_model("box", box.vertices, box.faces), tmp_path)
    assert errors[ModeName.VERTEX].max_lsb <= 1.0  # per-vertex equals the reference within 1 LSB
    assert errors[ModeName.OIM].max_lsb <= 1.0
    smooth = _oim_against_reference(gl_ctx, build_model("box", box.vertices, box.faces, crease_deg=180), tmp_path)
    assert smooth[ModeName.VERTEX].max_lsb > 40  # the soft blob of averaged normals, for contrast


def test_texel_density_follows_curvature_on_the_cad_part(tmp_path):
    from oim.core.unwrap.atlas import scale_patches_by_need

    part = cad_part()
    # A model of one smooth patch, or of flat patches only, keeps xatlas's uniform density.
    sphere = trimesh.creation.icosphere(subdivisions=2)
    smooth = build_model("sphere", sphere.vertices, sphere.faces)
    assert np.array_equal(scale_patches_by_need(smooth), smooth.positions)
    assert np.array_equal(scale_patches_by_need(net_cube()), net_cube().positions)
    unwrapped, _ = prepare_atlas(part, cache_dir=tmp_path)
    uniform, _ = prepare_atlas(part, cache_dir=tmp_path, cut_hard_edges=False)
    # Smallest triangle several times larger than with xatlas's uniform density (1.5 texels there).
    assert chart_statistics(unwrapped, 1024).smallest_triangle_texels > 4 * chart_statistics(uniform, 1024).smallest_triangle_texels


def test_no_face_of_the_creased_bunny_shares_texels_across_a_hard_edge(tmp_path, monkeypatch):
    from oim.core.mesh import creases
    from oim.core.unwrap.checks import faces_sharing_texels_across_hard_edges
    from oim.resources import bundled_model

    # The bunny ships smooth normals; without them, crease 30 splits its coarse ears, whose creases
    # dangle as a scan's noise does (the loader would smooth them): kept here, for the atlas to cut.
    monkeypatch.setattr(creases, "crease_for_surface", lambda positions, faces, crease: creases.CreaseChoice(crease, None))
    scan = load_model(bundled_model())
    bunny = build_model("creased bunny", scan.positions, scan.faces)
    assert bunny.normals_source.startswith("computed") and len(bunny.positions) > len(scan.positions)
    # xatlas alone joins some faces across hard edges (slits, fans touching at a vertex):
    plain, _ = prepare_atlas(bunny, cache_dir=tmp_path, cut_hard_edges=False)
    assert faces_sharing_texels_across_hard_edges(plain).sum() > 50
    cut, info = prepare_atlas(bunny, cache_dir=tmp_path)
    assert not faces_sharing_texels_across_hard_edges(cut).any() and hard_edges_spanned(cut)[1] == 0
    assert "unwrapped apart" in info.note


def test_the_shot_says_in_one_line_why_the_models_uvs_were_not_used(gl_ctx, tmp_path, capsys):
    from oim.cli import main

    cube = net_cube()
    mesh = trimesh.Trimesh(cube.positions, cube.faces, vertex_normals=cube.normals,
                           visual=trimesh.visual.TextureVisuals(uv=cube.uvs), process=False)
    file = tmp_path / "cube.obj"
    file.write_text(mesh.export(file_type="obj"))
    assert main(["shot", str(file), "--out", str(tmp_path / "shot.png"), "--size", "64x64"]) == 0
    notes = [line for line in capsys.readouterr().err.splitlines() if line.startswith("note: the model's UVs")]
    assert len(notes) == 1 and "hard edges" in notes[0]
