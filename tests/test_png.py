"""The PNG writer (app/oim/compose.py) against Pillow's decoder: every pixel comes back."""

import io
import zlib

import numpy as np
import pytest
from PIL import Image

from oim.compose import encode_png, save_png


@pytest.mark.parametrize("shape, mode", [((37, 53), "L"), ((37, 53, 3), "RGB"), ((1, 5, 4), "RGBA"), ((64, 1, 3), "RGB")])
def test_pillow_reads_back_every_pixel(shape, mode):
    pixels = np.random.default_rng(len(shape) * 100 + shape[0]).integers(0, 256, shape, dtype=np.uint8)  # wraps in the filter
    decoded = Image.open(io.BytesIO(encode_png(pixels)))
    decoded.load()  # checks every chunk's CRC and the deflate stream
    assert decoded.mode == mode and decoded.size == (shape[1], shape[0])
    assert np.array_equal(np.asarray(decoded), pixels)


def test_a_lit_sphere_is_about_as_small_as_pillows(tmp_path):
    """A diffuse sphere on a black background, as the renders are: bytes are not traded for speed."""
    y, x = (np.mgrid[:256, :256] - 127.5) / 110
    inside = x**2 + y**2 < 1
    normal = np.stack([x, -y, np.sqrt(np.clip(1 - x**2 - y**2, 0, 1))], -1)
    lit = np.clip(normal @ np.array([0.3, 0.5, 0.8]) / np.linalg.norm([0.3, 0.5, 0.8]), 0, 1)
    pixels = np.where(inside[..., None], np.round(lit[..., None] * [229.5, 216.75, 191.25]), 0).astype(np.uint8)
    ours = save_png(tmp_path / "ours.png", pixels)
    Image.fromarray(pixels).save(tmp_path / "pillow.png", compress_level=1)
    assert np.array_equal(np.asarray(Image.open(ours)), pixels)
    assert ours.stat().st_size <= 1.1 * (tmp_path / "pillow.png").stat().st_size


def test_floats_are_rounded_and_16_bit_goes_through_pillow(tmp_path):
    floats = np.array([[[0.0, 0.5, 1.0]]], np.float32)
    assert np.asarray(Image.open(save_png(tmp_path / "f.png", floats))).tolist() == [[[0, 128, 255]]]
    wide = np.array([[0, 65535, 1234]], np.uint16)
    assert np.array_equal(np.asarray(Image.open(save_png(tmp_path / "w.png", wide))), wide)


def test_other_arrays_are_refused():
    with pytest.raises(ValueError, match="uint8"):
        encode_png(np.zeros((4, 4, 2), np.uint8))


def test_a_large_image_is_one_valid_zlib_stream():
    rng = np.random.default_rng(9)
    pixels = np.repeat(rng.integers(0, 256, (700, 800, 1), dtype=np.uint8), 3, axis=-1)  # 1.7 MB of rows
    png = encode_png(pixels)
    assert png[12:16] == b"IHDR" and png[-8:-4] == b"IEND"
    idat_length = int.from_bytes(png[33:37], "big")
    assert png[37:41] == b"IDAT"
    rows = zlib.decompress(png[41:41 + idat_length])  # zlib checks the header and the Adler-32 of the whole
    assert len(rows) == 700 * (800 * 3 + 1) and rows[0] == 2  # every row filtered "up"
    assert np.array_equal(np.asarray(Image.open(io.BytesIO(png))), pixels)
