"""Size bombs: small files that declare huge contents (used by tests/test_fuzz_loader.py)."""

from __future__ import annotations

import json
import struct
import zlib
from pathlib import Path

import numpy as np


def png_header(width: int, height: int) -> bytes:
    """A PNG that declares width x height pixels; its data is a few bytes (decoding would fail late)."""
    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(b"\0" * 64)) + chunk(b"IEND", b""))


def glb(document: dict, binary: bytes) -> bytes:
    text = json.dumps(document).encode()
    text += b" " * (-len(text) % 4)
    binary += b"\0" * (-len(binary) % 4)
    body = struct.pack("<I", len(text)) + b"JSON" + text + struct.pack("<I", len(binary)) + b"BIN\0" + binary
    return b"glTF" + struct.pack("<II", 2, 12 + len(body)) + body


def textured_triangle_glb(image: bytes, declared_buffer: int | None = None) -> bytes:
    positions = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32).tobytes()
    uvs = np.array([[0, 0], [1, 0], [0, 1]], np.float32).tobytes()
    binary = positions + uvs + image
    document = {
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
        "textures": [{"source": 0}], "images": [{"bufferView": 2, "mimeType": "image/png"}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
                      {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 24},
                        {"buffer": 0, "byteOffset": 60, "byteLength": len(image)}],
        "buffers": [{"byteLength": declared_buffer or len(binary)}],
    }
    return glb(document, binary)


def write_bombs(folder: Path) -> dict[str, tuple[Path, str]]:
    """Each bomb's file and the words its refusal must contain (the limit's option)."""
    folder.mkdir(parents=True, exist_ok=True)
    ply = folder / "vertices.ply"
    ply.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 2147483648\nproperty float x\nproperty float y\n"
                    b"property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n" + b"\0" * 64)
    ply_fits = folder / "vertices-fit.ply"  # within --max-faces x 3, but far beyond the file's bytes
    ply_fits.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 9000000\nproperty float x\nproperty float y\n"
                         b"property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n" + b"\0" * 64)
    buffer = folder / "buffer.glb"
    buffer.write_bytes(textured_triangle_glb(png_header(8, 8), declared_buffer=6 * 2**30))
    texture = folder / "texture.glb"
    texture.write_bytes(textured_triangle_glb(png_header(50_000, 50_000)))
    obj = folder / "faces.obj"
    obj.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n" + "f 1 2 3\n" * 200)
    off = folder / "faces.off"
    off.write_text("OFF\n3 3000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    stl = folder / "faces.stl"
    stl.write_bytes(b"\0" * 80 + struct.pack("<I", 300) + b"\0" * 50 * 300)
    return {
        "PLY of 2^31 vertices": (ply, "--max-faces"),
        "PLY larger than its file": (ply_fits, "bytes"),
        "GLB of a 6 GB buffer": (buffer, "--max-file-mb"),
        "glTF texture of 50,000 x 50,000": (texture, "--max-texture-size"),
        "OBJ over --max-faces 100": (obj, "--max-faces"),
        "OFF of 3e9 faces": (off, "--max-faces"),
        "binary STL over --max-faces 100": (stl, "--max-faces"),
    }
