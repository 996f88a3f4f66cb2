"""Models as they come from model sites: Draco-compressed glTF, glTF and OBJ+MTL base-colour textures.

Every file is generated here: a sphere with UVs whose texture is red on the left half (u < 0.5)
and blue on the right, so the eighth pass (--colour-texture) shows which texel it read.
"""

import io
import json
import os
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from scenes import uv_sphere

from oim.core.mesh.model import load_model
from oim.errors import OimError

ROOT = Path(__file__).resolve().parents[1]
RED, BLUE = (220, 30, 30), (30, 30, 220)


def half_red_half_blue(size: int = 16) -> np.ndarray:
    image = np.empty((size, size, 3), np.uint8)
    image[:, : size // 2], image[:, size // 2:] = RED, BLUE
    return image


def png_bytes(image: np.ndarray) -> bytes:
    stream = io.BytesIO()
    Image.fromarray(image).save(stream, format="PNG")
    return stream.getvalue()


def write_draco_glb(path: Path, sphere, texture: np.ndarray | None) -> Path:
    """A GLB with one Draco-compressed primitive (KHR_draco_mesh_compression) and an embedded PNG."""
    import DracoPy  # a dependency (pyproject.toml): missing, this fails rather than skips

    encoded = DracoPy.encode(sphere.positions.astype(np.float64), sphere.faces.astype(np.int64),
                             tex_coord=sphere.uvs.astype(np.float64), normals=sphere.normals.astype(np.float64),
                             quantization_bits=16)
    # The encoder numbers the attributes itself: read the ids back by attribute type.
    kinds = {int(a["attribute_type"]): a["unique_id"] for a in DracoPy.decode(encoded).attributes}
    ids = {"POSITION": kinds[0], "NORMAL": kinds[1], "TEXCOORD_0": kinds[3]}
    blob = encoded + b"\0" * (-len(encoded) % 4)
    views = [{"buffer": 0, "byteOffset": 0, "byteLength": len(encoded)}]
    document = {
        "asset": {"version": "2.0"}, "extensionsUsed": ["KHR_draco_mesh_compression"],
        "extensionsRequired": ["KHR_draco_mesh_compression"],
        "scenes": [{"nodes": [0]}], "scene": 0, "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3,
                                    "extensions": {"KHR_draco_mesh_compression": {"bufferView": 0, "attributes": ids}}}]}],
        "accessors": [
            {"componentType": 5126, "count": len(sphere.positions), "type": "VEC3",
             "min": sphere.positions.min(0).tolist(), "max": sphere.positions.max(0).tolist()},
            {"componentType": 5126, "count": len(sphere.positions), "type": "VEC3"},
            {"componentType": 5126, "count": len(sphere.positions), "type": "VEC2"},
            {"componentType": 5125, "count": 3 * len(sphere.faces), "type": "SCALAR"},
        ],
        "bufferViews": views,
    }
    if texture is not None:
        image = png_bytes(texture)
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(image)})
        blob += image + b"\0" * (-len(image) % 4)
        document |= {"images": [{"bufferView": 1, "mimeType": "image/png"}], "textures": [{"source": 0}],
                     "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]}
        document["meshes"][0]["primitives"][0]["material"] = 0
    document["buffers"] = [{"byteLength": len(blob)}]
    text = json.dumps(document).encode()
    text += b" " * (-len(text) % 4)
    path.write_bytes(b"glTF" + struct.pack("<II", 2, 28 + len(text) + len(blob)) + struct.pack("<I", len(text)) + b"JSON"
                     + text + struct.pack("<I", len(blob)) + b"BIN\0" + blob)
    return path


def write_obj_with_mtl(folder: Path, sphere, texture: np.ndarray) -> Path:
    (folder / "colour.png").write_bytes(png_bytes(texture))
    (folder / "sphere.mtl").write_text("newmtl painted\nKd 1 1 1\nmap_Kd colour.png\n")
    lines = ["mtllib sphere.mtl", "usemtl painted"]
    lines += [f"v {x:.7f} {y:.7f} {z:.7f}" for x, y, z in sphere.positions]
    lines += [f"vt {u:.7f} {v:.7f}" for u, v in sphere.uvs]
    lines += [f"f {a}/{a} {b}/{b} {c}/{c}" for a, b, c in sphere.faces + 1]
    path = folder / "sphere.obj"
    path.write_text("\n".join(lines) + "\n")
    return path


def test_a_draco_gltf_loads_with_its_uvs_and_texture(tmp_path):
    sphere = uv_sphere(32, 16)
    model = load_model(write_draco_glb(tmp_path / "draco.glb", sphere, half_red_half_blue()))
    assert len(model.faces) == len(sphere.faces)
    # Draco quantises to 16 bits and merges identical vertices; the sphere is already in the unit sphere.
    from scipy.spatial import cKDTree

    assert cKDTree(sphere.positions).query(model.positions)[0].max() < 1e-3
    assert cKDTree(model.positions).query(sphere.positions)[0].max() < 1e-3
    assert model.uvs is not None and model.uvs.min() >= -1e-4 and model.uvs.max() <= 1 + 1e-4
    assert model.base_colour is not None and (model.base_colour == half_red_half_blue()).all()
    assert model.normals_source == "file"


def test_a_draco_gltf_without_a_texture_has_none(tmp_path):
    model = load_model(write_draco_glb(tmp_path / "plain.glb", uv_sphere(16, 8), None))
    assert model.base_colour is None and len(model.faces) == len(uv_sphere(16, 8).faces)


def test_without_the_decoder_the_draco_error_stays(tmp_path, monkeypatch):
    path = write_draco_glb(tmp_path / "draco.glb", uv_sphere(16, 8), None)
    monkeypatch.setitem(sys.modules, "DracoPy", None)  # import DracoPy now raises ImportError
    with pytest.raises(OimError, match="Draco-compressed .*no Draco decoder"):
        load_model(path)


def test_an_obj_with_an_mtl_texture_keeps_it(tmp_path):
    model = load_model(write_obj_with_mtl(tmp_path, uv_sphere(32, 16), half_red_half_blue()))
    assert model.base_colour is not None and (model.base_colour == half_red_half_blue()).all()
    assert model.texture_uvs is not None and model.texture_uvs.shape == (len(model.positions), 2)


@pytest.mark.parametrize("kind", ["draco glb", "obj+mtl"])
def test_the_eighth_pass_multiplies_by_the_files_texture(tmp_path, kind, gl_ctx):
    """Seen from -X, the sphere's u runs from 0.25 to 0.75 across the view: red, then blue."""
    sphere = uv_sphere(64, 32)
    path = (write_draco_glb(tmp_path / "draco.glb", sphere, half_red_half_blue()) if kind == "draco glb"
            else write_obj_with_mtl(tmp_path, sphere, half_red_half_blue()))
    out = tmp_path / "oim.png"
    run = subprocess.run([sys.executable, "-m", "oim", "shot", str(path), "--colour-texture", "--mode", "oim", "--out", str(out),
                          "--size", "160x160", "--map-size", "256", "--light=-1,0,0", "--yaw=-90", "--pitch", "0"],
                         capture_output=True, text=True, env={**os.environ, "PYTHONPATH": str(ROOT / "app")}, timeout=300)
    assert run.returncode == 0, run.stderr
    pixels = np.asarray(Image.open(out).convert("RGB")).astype(int)
    reddish = (pixels[..., 0] > 2 * pixels[..., 2] + 20).sum()
    bluish = (pixels[..., 2] > 2 * pixels[..., 0] + 20).sum()
    assert reddish > 500 and bluish > 500  # a procedural checker or an untextured pass gives neither
