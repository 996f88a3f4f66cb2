"""Every part's base colour: per-part glTF textures and factors, OBJ map_Kd and Kd, merged into one
texture that the per-vertex, OIM and reference passes all multiply by, on by default when the model
has colours of its own. Every model is made here with trimesh; the colours are checked against the
source texture or factor: in the merged texture at each vertex, and at the pixels of each mode."""

import numpy as np
import pytest
import trimesh
from PIL import Image
from test_cli import oim
from trimesh.visual import TextureVisuals
from trimesh.visual.material import PBRMaterial

from oim.core.mesh.base_colour import PartColour, merge_base_colours
from oim.core.mesh.model import load_model

RED, YELLOW, BLUE, GREEN = (255, 0, 0), (255, 255, 0), (0, 0, 255), (0, 255, 0)
TEAL = (51, 204, 229)  # the glass's baseColorFactor, 0.2 0.8 0.9 as uint8
ORANGE, SKY = (255, 128, 0), (0, 128, 255)
KD_GREEN = (51, 178, 76)  # an MTL's Kd 0.2 0.7 0.3


def checker(a, b, size=64, cell=32) -> Image.Image:
    y, x = np.mgrid[:size, :size]
    return Image.fromarray(np.where(((x // cell + y // cell) % 2)[..., None] == 0, a, b).astype(np.uint8))


def box_with_planar_uvs(offset, size=0.5, repeat=1.0):
    box = trimesh.creation.box(extents=(size, size, size))
    box.unmerge_vertices()
    uv = (box.vertices[:, :2] - box.vertices[:, :2].min(0)) / size * repeat
    box.apply_translation(offset)
    return box, uv


def truck(path, repeat=1.0):
    """Body and wheel with base-colour textures of their own, glass with only a baseColorFactor."""
    scene = trimesh.Scene()
    for name, offset, image in (("body", (-0.6, -0.3, 0), checker(RED, YELLOW)), ("wheel", (0.6, -0.3, 0), checker(BLUE, GREEN))):
        box, uv = box_with_planar_uvs(offset, repeat=repeat)
        box.visual = TextureVisuals(uv=uv, material=PBRMaterial(baseColorTexture=image, baseColorFactor=(255, 255, 255, 255)))
        scene.add_geometry(box, geom_name=name)
    glass, _ = box_with_planar_uvs((0, 0.45, 0))
    glass.visual = TextureVisuals(material=PBRMaterial(baseColorFactor=np.array([*TEAL, 255], np.uint8)))
    scene.add_geometry(glass, geom_name="glass")
    scene.export(path)
    return path


def obj_with_mtl(folder):
    """Two parts: one with map_Kd (Kd 1 1 1), one with only Kd."""
    stripes = np.zeros((32, 64, 3), np.uint8)
    stripes[:, :32], stripes[:, 32:] = ORANGE, SKY
    Image.fromarray(stripes).save(folder / "stripes.png")
    (folder / "parts.mtl").write_text("newmtl textured\nKd 1 1 1\nmap_Kd stripes.png\nnewmtl plain\nKd 0.2 0.7 0.3\n")
    lines, offset = ["mtllib parts.mtl"], 0
    for material, x in (("textured", -0.6), ("plain", 0.6)):
        box, uv = box_with_planar_uvs((x, 0, 0))
        lines += [f"o {material}"] + [f"v {a} {b} {c}" for a, b, c in box.vertices] + [f"vt {a} {b}" for a, b in uv]
        lines += [f"usemtl {material}"] + ["f " + " ".join(f"{i + 1 + offset}/{i + 1 + offset}" for i in face) for face in box.faces]
        offset += len(box.vertices)
    (folder / "parts.obj").write_text("\n".join(lines) + "\n")
    return folder / "parts.obj"


def duck(path):
    """One textured part, as the glTF sample duck is: a yellow texture on a sphere."""
    sphere = trimesh.creation.uv_sphere(radius=1.0, count=(24, 24))
    uv = np.stack([np.arctan2(sphere.vertices[:, 1], sphere.vertices[:, 0]) / (2 * np.pi) + 0.5,
                   np.arccos(np.clip(sphere.vertices[:, 2], -1, 1)) / np.pi], axis=1)
    image = Image.fromarray(np.full((16, 16, 3), (250, 210, 20), np.uint8))
    sphere.visual = TextureVisuals(uv=uv, material=PBRMaterial(baseColorTexture=image, baseColorFactor=(255, 255, 255, 255)))
    sphere.export(path)
    return path


def sample(image: np.ndarray, uvs: np.ndarray) -> np.ndarray:
    """Nearest texel at UVs (v up; the image top row first), as the GL texture reads it."""
    height, width = image.shape[:2]
    x = np.clip(np.floor(uvs[:, 0] * width).astype(int), 0, width - 1)
    y = np.clip(np.floor((1 - uvs[:, 1]) * height).astype(int), 0, height - 1)
    return image[y, x]


@pytest.mark.parametrize("repeat", [1.0, 2.0])
def test_each_part_reads_its_own_texture_or_factor_in_the_merged_texture(tmp_path, repeat):
    path = truck(tmp_path / "truck.glb", repeat)
    scene = trimesh.load(path, force="scene", process=False)
    model = load_model(path)
    assert model.base_colour is not None and model.texture_uvs.shape == (len(model.positions), 2)
    face_colours = sample(model.base_colour, model.texture_uvs[model.faces].mean(axis=1))
    start = 0
    for node in scene.graph.nodes_geometry:  # the loader's order: each part's faces follow the previous part's
        name = scene.graph[node][1]
        geometry = scene.geometry[name]
        colours = face_colours[start:start + len(geometry.faces)]
        start += len(geometry.faces)
        if name == "glass":
            assert (colours == TEAL).all()
            continue
        # Each textured face's centre reads what the source texture holds at the same (repeated) UV.
        source = np.asarray(geometry.visual.material.baseColorTexture.convert("RGB"))
        corners = geometry.visual.uv[geometry.faces]
        spread = np.abs(np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])) > 1e-9
        # (the box's sides have a planar mapping's UVs along a line, on a repeat's boundary: left out)
        expected = sample(source, np.mod(corners.mean(axis=1), 1.0))
        assert spread.sum() >= 4 and (colours[spread] == expected[spread]).all(), name
    assert start == len(model.faces)


def test_an_obj_reads_map_kd_on_one_material_and_kd_on_the_other(tmp_path):
    model = load_model(obj_with_mtl(tmp_path))
    centroid = model.positions[model.faces].mean(axis=1)
    colours = sample(model.base_colour, model.texture_uvs[model.faces].mean(axis=1))
    assert (colours[centroid[:, 0] > 0] == KD_GREEN).all()
    assert {tuple(c) for c in colours[centroid[:, 0] < 0]} == {ORANGE, SKY}


def test_a_part_whose_texture_cannot_be_used_gets_a_note_saying_why():
    image = checker(RED, YELLOW)
    parts = [PartColour("wheel", 3, None, image, np.array([0.5, 0.5, 0.5, 1.0])),
             PartColour("tyre", 3, np.array([[0, 0], [40, 0], [0, 40.0]]), image, np.ones(4))]
    merged = merge_base_colours(parts)
    assert merged.notes == (
        "part 'wheel': its texture is not used: the part has no texture coordinates (drawn in its colour factor)",
        "part 'tyre': its texture is repeated 40 x 40 times across it, more than one atlas tile holds (16): drawn in the "
        "texture's average colour")
    colours = sample(merged.image, merged.texture_uvs)
    assert (colours[:3] == (128, 128, 128)).all() and (colours[3:6] == (255, 128, 0)).all()  # the factor; the average


def test_a_model_without_colours_of_its_own_has_no_base_colour(tmp_path):
    box = trimesh.creation.box()
    box.export(tmp_path / "plain.glb")
    assert load_model(tmp_path / "plain.glb").base_colour is None


def _shot(model, folder, *flags):
    run = oim("shot", str(model), "--out-dir", str(folder), "--size", "240x240", "--material-colour", "1,1,1", *flags)
    assert run.returncode == 0, run.stderr
    return {mode: np.asarray(Image.open(folder / f"{mode}.png").convert("RGB"), np.float64) for mode in ("vertex", "oim", "reference")}


def _base_colour_at_pixels(lit, plain, mask):
    """Where the light falls well, the coloured pixel over the uncoloured one is the base colour."""
    bright = mask & (plain.min(axis=-1) > 90)
    return lit[bright], plain[bright]


@pytest.mark.parametrize("make, colours", [(truck, (RED, YELLOW, BLUE, GREEN, TEAL)), (obj_with_mtl, (ORANGE, SKY, KD_GREEN))],
                         ids=["gltf parts", "obj mtl"])
def test_every_mode_multiplies_by_each_parts_colour_by_default(tmp_path, make, colours):
    model = make(tmp_path / "truck.glb") if make is truck else make(tmp_path)
    coloured = _shot(model, tmp_path / "on")  # no flag: on, because the model has colours
    plain = _shot(model, tmp_path / "off", "--no-colour-texture")
    mask = np.asarray(Image.open(tmp_path / "on" / "mask.png").convert("L")) > 0
    palette = np.array(colours, np.float64)
    for mode in ("vertex", "oim", "reference"):
        lit, unlit = _base_colour_at_pixels(coloured[mode], plain[mode], mask)
        predicted = unlit[:, None, :] * palette[None] / 255  # (pixels, colours, rgb)
        distance = np.abs(lit[:, None, :] - predicted).max(axis=-1)
        nearest = distance.argmin(axis=1)
        matched = distance.min(axis=1) <= 4  # rounding of the two pictures and of the texture's filtering
        assert matched.mean() > 0.9, (mode, matched.mean())  # the rest: texel boundaries, filtered between two colours
        shares = np.bincount(nearest[matched], minlength=len(colours)) / matched.sum()
        assert (shares > 0.02).all(), (mode, dict(zip(colours, shares.round(3))))  # every part's colour is seen


def test_a_duck_is_yellow_by_default_and_cream_when_turned_off(tmp_path):
    path = duck(tmp_path / "duck.glb")
    on = _shot(path, tmp_path / "on")["reference"]
    off = _shot(path, tmp_path / "off", "--no-colour-texture")["reference"]
    mask = np.asarray(Image.open(tmp_path / "on" / "mask.png").convert("L")) > 0
    lit, unlit = _base_colour_at_pixels(on, off, mask)
    ratio = np.median(lit / np.maximum(unlit, 1), axis=0)
    assert np.allclose(ratio, np.array([250, 210, 20]) / 255, atol=0.02), ratio


def test_vertex_colours_become_tiles_that_read_the_interpolated_colour(tmp_path):
    """Each triangle's tile holds the linear blend of its corners' colours: at the triangle's centroid
    and at its corners the texture reads what GL's interpolation of the vertex colours gives."""
    sphere = trimesh.creation.icosphere(subdivisions=2)
    colours = np.round((sphere.vertices * 0.4 + 0.5) * 255).astype(np.uint8)
    trimesh.Trimesh(sphere.vertices, sphere.faces, vertex_colors=np.c_[colours, np.full(len(colours), 255, np.uint8)],
                    process=False).export(tmp_path / "painted.ply")
    model = load_model(tmp_path / "painted.ply")
    assert model.base_colour is not None and model.notes == ()
    corners = model.texture_uvs[model.faces].astype(np.float64)  # (F, 3, 2)
    expected_corners = colours[np.asarray(sphere.faces)].astype(np.float64)  # the loader keeps the faces' order
    assert np.abs(sample(model.base_colour, corners.reshape(-1, 2)).reshape(-1, 3, 3) - expected_corners).max() <= 1
    centroid = _bilinear(model.base_colour, corners.mean(axis=1))
    assert np.abs(centroid - expected_corners.mean(axis=1)).max() <= 1.0


def _bilinear(image: np.ndarray, uvs: np.ndarray) -> np.ndarray:
    """GL's bilinear read at UVs (v up; image rows top first)."""
    height, width = image.shape[:2]
    x = uvs[:, 0] * width - 0.5
    y = (1 - uvs[:, 1]) * height - 0.5
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]

    def at(i, j):
        return image[np.clip(j, 0, height - 1), np.clip(i, 0, width - 1)].astype(np.float64)

    return (at(x0, y0) * (1 - fx) * (1 - fy) + at(x0 + 1, y0) * fx * (1 - fy) + at(x0, y0 + 1) * (1 - fx) * fy
            + at(x0 + 1, y0 + 1) * fx * fy)
