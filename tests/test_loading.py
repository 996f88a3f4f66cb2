"""Loading: every format, normalisation, normals, and a clear one-line error for every bad input."""

import json
import struct

import numpy as np
import pytest
import trimesh

from oim.core.mesh.model import angle_weighted_normals, build_model, load_model
from oim.errors import OimError
from oim.resources import bundled_model


def write_mesh(path, mesh):
    data = mesh.export(file_type=path.suffix[1:])
    path.write_bytes(data if isinstance(data, bytes) else data.encode())
    return path


@pytest.fixture
def box():
    return trimesh.creation.box(extents=(2.0, 1.0, 0.5))


@pytest.mark.parametrize("suffix", [".obj", ".ply", ".stl", ".off", ".glb"])
def test_every_common_format_loads_to_the_unit_sphere(tmp_path, box, suffix):
    model = load_model(write_mesh(tmp_path / f"box{suffix}", box))
    assert len(model.faces) == 12
    radius = np.linalg.norm(model.positions, axis=1)
    assert radius.max() == pytest.approx(1.0, abs=1e-6)
    assert np.allclose(np.linalg.norm(model.normals, axis=1), 1.0, atol=1e-5)


def test_gltf_scene_is_flattened_with_its_transforms(tmp_path, box):
    scene = trimesh.Scene()
    scene.add_geometry(box, transform=trimesh.transformations.translation_matrix((10, 0, 0)))
    scene.add_geometry(box, transform=trimesh.transformations.translation_matrix((-10, 0, 0)))
    path = tmp_path / "two.glb"
    path.write_bytes(scene.export(file_type="glb"))
    model = load_model(path)
    assert len(model.faces) == 24
    # Two boxes 20 apart: after scaling into the unit sphere they sit at x = +-0.9 or so, not on each other.
    assert model.positions[:, 0].min() < -0.8 and model.positions[:, 0].max() > 0.8


@pytest.mark.parametrize("offset, scale", [(1e6, 1.0), (0.0, 1e-5), (1e6, 1e-3), (-3e5, 1e4)])
def test_far_away_or_tiny_models_are_recentred_and_scaled(offset, scale):
    sphere = trimesh.creation.icosphere(subdivisions=2)
    reference = build_model("ref", sphere.vertices, sphere.faces)
    moved = build_model("moved", sphere.vertices * scale + offset, sphere.faces)
    assert np.abs(moved.positions - reference.positions).max() < 1e-4
    assert np.abs(moved.normals - reference.normals).max() < 1e-3


def test_angle_weighted_normals_of_a_cube_corner_point_along_the_diagonal():
    box = trimesh.creation.box()
    normals = angle_weighted_normals(np.asarray(box.vertices, float), np.asarray(box.faces))
    expected = np.sign(box.vertices) / np.sqrt(3)
    # Angle weighting makes a cube corner's normal the diagonal whatever the triangulation is.
    assert np.allclose(normals, expected, atol=1e-9)


def test_a_triangle_soup_gets_smooth_normals(tmp_path):
    sphere = trimesh.creation.icosphere(subdivisions=2)
    soup = trimesh.Trimesh(sphere.vertices[sphere.faces].reshape(-1, 3), np.arange(len(sphere.faces) * 3).reshape(-1, 3), process=False)
    model = load_model(write_mesh(tmp_path / "soup.stl", soup))
    # On a sphere the smooth normal is the position; flat face normals would differ by several degrees.
    assert np.abs(model.normals - model.positions / np.linalg.norm(model.positions, axis=1, keepdims=True)).max() < 0.02


def test_degenerate_faces_are_removed_and_zero_normals_replaced():
    positions = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (2, 0, 0)]
    faces = [(0, 1, 2), (0, 1, 3), (1, 1, 2)]  # the second is collinear, the third repeats an index
    normals = [(0, 0, 0), (0, 0, 1), (float("nan"), 0, 0), (0, 0, 1)]
    model = build_model("m", positions, faces, normals)
    assert model.faces.tolist() == [[0, 1, 2]] and model.degenerate_faces_removed == 2
    assert np.allclose(np.linalg.norm(model.normals, axis=1), 1.0)
    assert np.allclose(model.normals[[0, 2]], (0, 0, 1))


def _draco_gltf(path):
    """A glTF whose mesh is Draco-compressed: without a decoder its accessors have no data (all zeros)."""
    document = {
        "asset": {"version": "2.0"}, "extensionsUsed": ["KHR_draco_mesh_compression"],
        "scenes": [{"nodes": [0]}], "scene": 0, "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1,
                                    "extensions": {"KHR_draco_mesh_compression": {"bufferView": 0, "attributes": {"POSITION": 0}}}}]}],
        "accessors": [{"componentType": 5126, "count": 3, "type": "VEC3", "max": [1, 1, 0], "min": [0, 0, 0]},
                      {"componentType": 5125, "count": 3, "type": "SCALAR"}],
        "bufferViews": [{"buffer": 0, "byteLength": 4}], "buffers": [{"byteLength": 4, "uri": "data:application/octet-stream;base64,AAAAAA=="}],
    }
    path.write_text(json.dumps(document))
    return path


def _bad_inputs(tmp_path):
    bunny = bundled_model().read_bytes()
    cases = {
        "missing": (tmp_path / "nope.obj", "no such file"),
        "directory": (tmp_path, "is a directory"),
        "empty": (tmp_path / "empty.ply", "empty"),
        "unknown format": (tmp_path / "model.xyz123", "unknown model format"),
        "garbage ply": (tmp_path / "garbage.ply", "not a valid .ply"),
        "garbage obj": (tmp_path / "garbage.obj", "not a valid .obj"),
        "garbage glb": (tmp_path / "garbage.glb", "not a valid .glb"),
        "truncated": (tmp_path / "truncated.ply", "not a valid .ply"),
        "point cloud": (tmp_path / "points.obj", "no faces"),
        "non-finite": (tmp_path / "nan.obj", "non-finite"),
        "index out of range": (tmp_path / "oor.off", "range"),
        "index out of range (ply)": (tmp_path / "oor.ply", "out of range"),
        "all degenerate": (tmp_path / "flat.obj", "degenerate"),
        "all zeros": (tmp_path / "zeros.obj", "all zeros"),
        "draco": (tmp_path / "draco.gltf", "Draco"),
    }
    rng = np.random.default_rng(1)
    (tmp_path / "empty.ply").write_bytes(b"")
    (tmp_path / "model.xyz123").write_text("hello")
    (tmp_path / "garbage.ply").write_bytes(rng.bytes(2000))
    (tmp_path / "garbage.obj").write_bytes(rng.bytes(2000))
    (tmp_path / "garbage.glb").write_bytes(rng.bytes(2000))
    (tmp_path / "truncated.ply").write_bytes(bunny[: len(bunny) // 3])
    (tmp_path / "points.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n")
    (tmp_path / "nan.obj").write_text("v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n")
    (tmp_path / "oor.off").write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")
    (tmp_path / "oor.ply").write_text("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                                      "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n")
    (tmp_path / "flat.obj").write_text("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n")
    (tmp_path / "zeros.obj").write_text("v 0 0 0\nv 0 0 0\nv 0 0 0\nf 1 2 3\n")
    _draco_gltf(tmp_path / "draco.gltf")
    return cases


BAD_CASES = ["missing", "directory", "empty", "unknown format", "garbage ply", "garbage obj", "garbage glb", "truncated",
             "point cloud", "non-finite", "index out of range", "index out of range (ply)", "all degenerate", "all zeros", "draco"]


@pytest.mark.parametrize("case", BAD_CASES)
def test_bad_input_gives_one_line_naming_the_file(tmp_path, case):
    path, expected = _bad_inputs(tmp_path)[case]
    with pytest.raises(OimError) as caught:
        load_model(path)
    message = str(caught.value)
    assert expected.lower() in message.lower(), message
    assert str(path) in message and "\n" not in message


def test_face_limit(tmp_path, box):
    path = write_mesh(tmp_path / "box.ply", box)
    with pytest.raises(OimError, match="more than the limit of 11"):
        load_model(path, max_faces=11)
    assert len(load_model(path, max_faces=12).faces) == 12


def test_unreadable_file(tmp_path, box):
    import os

    path = write_mesh(tmp_path / "locked.ply", box)
    path.chmod(0)
    try:
        if os.access(path, os.R_OK):
            pytest.skip("running as root: permissions do not stop reading")
        with pytest.raises(OimError, match="cannot be read"):
            load_model(path)
    finally:
        path.chmod(0o644)


def test_binary_stl_with_nan_is_refused(tmp_path):
    header = b"\0" * 80 + struct.pack("<I", 1)
    triangle = struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 1, 0, 0, float("nan"), 1, 0, 0)
    (tmp_path / "nan.stl").write_bytes(header + triangle)
    with pytest.raises(OimError, match="non-finite"):
        load_model(tmp_path / "nan.stl")


def test_a_textured_model_keeps_its_texture_and_uvs_through_unwrap_and_subdivision(tmp_path):
    from PIL import Image

    from oim.core.mesh.model import subdivide_midpoint
    from oim.core.unwrap.atlas import prepare_atlas

    box = trimesh.creation.box()
    box.visual = trimesh.visual.TextureVisuals(uv=np.random.default_rng(0).random((len(box.vertices), 2)),
                                               image=Image.fromarray(np.full((8, 8, 3), 200, np.uint8)))
    path = tmp_path / "textured.glb"
    path.write_bytes(box.export(file_type="glb"))
    model = load_model(path)
    assert model.base_colour.shape == (8, 8, 3) and model.texture_uvs.shape == (len(model.positions), 2)
    unwrapped, _ = prepare_atlas(model, cache_dir=tmp_path)
    assert unwrapped.texture_uvs.shape == unwrapped.uvs.shape
    finer = subdivide_midpoint(unwrapped)
    assert finer.texture_uvs.shape == finer.uvs.shape == (len(finer.positions), 2)


def test_a_tiny_model_far_from_the_origin_stored_as_text_renders_like_the_unit_model(gl_ctx, tmp_path):
    """The stress cases scaled to 1e-6 / 1e6 are normalised before the GPU sees them, so they test
    the renderer on a unit model; this tests the loader itself on such a file: size 1e-5 at 3e6,
    every coordinate written out as text (17 digits), must render like the unit sphere."""
    from scenes import render_oim

    from oim.core.lighting.light import Lighting
    from oim.core.metrics import error_metrics
    from oim.core.unwrap.atlas import prepare_atlas
    from oim.gl.bake import bake_oim_maps

    sphere = trimesh.creation.icosphere(subdivisions=3)
    images = {}
    for name, positions in (("unit", sphere.vertices), ("far", sphere.vertices * 1e-5 + 3e6)):
        path = tmp_path / f"{name}.obj"
        path.write_text("".join(f"v {float(x)!r} {float(y)!r} {float(z)!r}\n" for x, y, z in positions)
                        + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in sphere.faces))
        model, atlas = prepare_atlas(load_model(path))
        maps = bake_oim_maps(gl_ctx, model, 256, atlas.gutter_uv, use_cache=False)
        frame, oim, reference, mask, _ = render_oim(gl_ctx, model, maps, Lighting((0.3, 0.5, 0.8)), size=(160, 160))
        images[name] = (oim, reference, mask)
    (oim_unit, ref_unit, mask_unit), (oim_far, ref_far, mask_far) = images["unit"], images["far"]
    # Doubles at 3e6 are 4.7e-10 apart, 5e-5 of this model's size: a silhouette pixel may flip, no more.
    both = mask_unit & mask_far
    assert mask_unit.mean() > 0.2 and (mask_unit != mask_far).sum() <= 0.01 * mask_unit.sum()
    assert np.abs(ref_far - ref_unit)[both].max() * 255 <= 1.0
    # OIM: each within the 8-bit bound of its own reference (their atlases may differ, and with them
    # which pixels round which way), and equally good.
    far, unit = error_metrics(oim_far, ref_far, mask_far), error_metrics(oim_unit, ref_unit, mask_unit)
    assert far.max_lsb <= 1.5 + 3 ** 0.5 + 0.5 and abs(far.rmse_lsb - unit.rmse_lsb) < 0.1, (far, unit)


@pytest.mark.parametrize("name, text, expected", [
    ("notes.obj", "hello, these are shopping notes\nmilk\n", "not a valid .obj file (it has no 'v' vertex or 'f' face lines"),
    ("notes.stl", "hello, these are shopping notes\nmilk\n", "not a valid .stl file (neither ASCII STL"),
    ("counts.off", "OFF\ngarbage here\n1 2\n", "not a valid .off file (line 2: the counts line needs 'VERTICES FACES [EDGES]'"),
    ("vertex.off", "OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n", "not a valid .off file (line 4: vertex 1 needs 3 numbers, found '1 0')"),
    ("face.off", "OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n", "not a valid .off file (line 5: face 0 needs a corner count"),
    ("empty.off", "OFF\n", "not a valid .off file (it ends after 'OFF'"),
    ("short.off", "OFF\n3\n", "not a valid .off file (line 2: the counts line"),
    ("words.off", "OFF\nfoo bar baz\n", "not a valid .off file (line 2: the counts line"),
    ("notes.glb", "hello, these are shopping notes\n", "not a valid .glb file (it does not begin with glTF's binary header"),
    ("notes.gltf", "hello, these are shopping notes\n", "not a valid .gltf file (its text is not JSON (Expecting value at line 1"),
    ("other.gltf", '{"asset": 3}', "not a valid .gltf file (its JSON has no 'asset' object"),
])
def test_a_file_that_is_not_its_format_is_named_with_the_rule_it_breaks(tmp_path, name, text, expected):
    """A text file renamed .obj or .stl is not "a point cloud of 0 points"; a bad OFF names its line,
    not Python's "not enough values to unpack"."""
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(OimError) as caught:
        load_model(path)
    message = str(caught.value)
    assert message.startswith(f"{path}: {expected}"), message
    assert "\n" not in message and "Error" not in message and "point cloud" not in message and "unpack" not in message


def test_a_parse_error_in_pythons_words_is_said_in_the_files(tmp_path):
    from oim.core.mesh.format_problems import describe_parse_error

    assert describe_parse_error(ValueError("not enough values to unpack (expected 3, got 2)")) == "its contents do not follow the format"
    assert describe_parse_error(ValueError("invalid literal for int() with base 10: 'x'")) == "its contents do not follow the format"
    assert describe_parse_error(ValueError("OFF file is missing the vertex/face count line")) == "OFF file is missing the vertex/face count line"
    assert describe_parse_error(KeyError("model.gltf")) == "its contents do not follow the format"  # only the key's name
    assert describe_parse_error(ValueError("DaeMalformedError: XML Parsing Error: line 1")) == "XML Parsing Error: line 1"
