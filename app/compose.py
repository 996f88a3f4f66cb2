"""Labelled side-by-side pictures and contact sheets (GL-free, Pillow), and a fast PNG writer."""

from __future__ import annotations

import struct
import zlib
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from app.files import replacing

if TYPE_CHECKING:  # Pillow is imported where captions are drawn: a plain screenshot does not load it
    from PIL import Image

PNG_COLOUR_TYPES = {1: 0, 3: 2, 4: 6}  # channels -> PNG colour type: grey, RGB, RGBA
PNG_DEFLATE_LEVEL = 1
DEFLATE_IN_TWO_ABOVE = 1 << 20  # bytes of filtered rows; below it a second thread costs more than it saves
DEFLATE_WINDOW = 32768


def to_uint8(image: np.ndarray) -> np.ndarray:
    """(H, W, 3) floats in [0, 1] (already 8-bit values) to uint8, exactly; uint8 stays as it is."""
    if image.dtype == np.uint8:
        return image
    scaled = np.clip(image, 0.0, 1.0)  # one float temporary, worked in place (an 8192^2 image is 0.8 GB of it)
    scaled *= 255.0
    return np.rint(scaled, out=scaled).astype(np.uint8)


def save_png(path: Path, pixels) -> Path:
    """uint8 (H, W[, 3 or 4]) through `encode_png`; uint16 (H, W) (PNG stores it as 16-bit) or a PIL
    image through Pillow; floats in [0, 1] are made uint8 first. Written whole or not at all."""
    path.parent.mkdir(parents=True, exist_ok=True)
    if isinstance(pixels, np.ndarray) and pixels.dtype.kind == "f":
        pixels = to_uint8(pixels)
    with replacing(path) as temporary:  # never half a PNG, even on Ctrl+C
        if isinstance(pixels, np.ndarray) and pixels.dtype == np.uint8:
            temporary.write_bytes(encode_png(pixels))
        else:
            from PIL import Image  # only for 16-bit maps and captioned sheets: a screenshot does not pay for it

            image = pixels if isinstance(pixels, Image.Image) else Image.fromarray(pixels)
            image.save(temporary, format="PNG", compress_level=1)
    return path


def encode_png(pixels: np.ndarray) -> bytes:
    """A PNG of uint8 pixels (H, W), (H, W, 3) or (H, W, 4), top row first.

    Every row is filtered "up" (its difference to the row above, one numpy subtraction) and the
    whole deflated at level 1. Pillow tries all five PNG filters on every row; on our renders
    (flat background, smooth shading) "up" alone compresses as well or better in half the time:
    a 1024 x 1024 render 344 KB in 37 ms against Pillow's 352 KB in 73 ms at its level 1.
    """
    if pixels.dtype != np.uint8 or pixels.ndim not in (2, 3) or (pixels.ndim == 3 and pixels.shape[2] not in PNG_COLOUR_TYPES):
        raise ValueError(f"encode_png takes uint8 (H, W), (H, W, 3) or (H, W, 4), got {pixels.dtype} {pixels.shape}")
    height, width = pixels.shape[:2]
    channels = 1 if pixels.ndim == 2 else pixels.shape[2]
    flat = np.ascontiguousarray(pixels).reshape(height, width * channels)
    rows = np.empty((height, width * channels + 1), np.uint8)
    rows[:, 0] = 2  # filter type 2, "up"; the first row's "row above" is zeros, so it is stored as is
    rows[:, 1:] = flat
    np.subtract(flat[1:], flat[:-1], out=rows[1:, 1:])  # modulo 256, as PNG defines it

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    header = struct.pack(">IIBBBBB", width, height, 8, PNG_COLOUR_TYPES[channels], 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", deflate(rows.tobytes(), PNG_DEFLATE_LEVEL))
            + chunk(b"IEND", b""))


def deflate(data: bytes, level: int) -> bytes:
    """A zlib stream of `data`, as zlib.compress makes one, deflated in two halves at once.

    zlib lets go of the GIL, so on a second core the halves take half the time (a 1024 x 1024
    screenshot: 20 ms, a fifteenth of the whole run). They join as pigz joins its blocks: the
    first half ends with a sync flush (byte-aligned, not final), the second is primed with the 32 KB
    before it so matches reach across, and the Adler-32 of the whole closes the stream.
    """
    if len(data) < DEFLATE_IN_TWO_ABOVE:
        return zlib.compress(data, level)
    import threading

    middle = len(data) // 2
    parts: list[bytes] = [b"", b""]

    def first_half() -> None:
        compressor = zlib.compressobj(level, zlib.DEFLATED, -15)
        parts[0] = compressor.compress(data[:middle]) + compressor.flush(zlib.Z_SYNC_FLUSH)

    helper = threading.Thread(target=first_half, name="oim-deflate")
    helper.start()
    compressor = zlib.compressobj(level, zlib.DEFLATED, -15, zdict=data[middle - DEFLATE_WINDOW:middle])
    parts[1] = compressor.compress(data[middle:]) + compressor.flush(zlib.Z_FINISH)
    helper.join()
    header = b"\x78\x01"  # deflate with a 32 KB window, the fastest level (as zlib.compress at level 1 writes)
    return header + parts[0] + parts[1] + struct.pack(">I", zlib.adler32(data) & 0xFFFFFFFF)


def _font(size: int):
    from PIL import ImageFont

    return ImageFont.load_default(size=size)


def labelled_row(tiles: list[tuple[np.ndarray, list[str]]], columns: int | None = None) -> np.ndarray:
    """Tiles (uint8 (H, W, 3) of one size, lines of caption) on a grid, each caption under its tile."""
    return np.asarray(labelled_sheet(tiles, columns))


def labelled_sheet(tiles: list[tuple[np.ndarray, list[str]]], columns: int | None = None) -> Image.Image:
    """`labelled_row` as a PIL image: saved as it is, a big sheet is not copied twice more."""
    height, width = tiles[0][0].shape[:2]
    font_size = max(12, width // 32)
    line_height = int(font_size * 1.3)
    caption = line_height * max(len(lines) for _, lines in tiles) + font_size // 2
    columns = columns or len(tiles)
    rows = (len(tiles) + columns - 1) // columns
    gap = 4
    from PIL import Image, ImageDraw  # only for captions: a plain screenshot does not pay for them

    sheet = Image.new("RGB", (columns * width + (columns - 1) * gap, rows * (height + caption) + (rows - 1) * gap), (24, 24, 24))
    draw = ImageDraw.Draw(sheet)
    font = _font(font_size)
    for index, (pixels, lines) in enumerate(tiles):
        x = (index % columns) * (width + gap)
        y = (index // columns) * (height + caption + gap)
        sheet.paste(Image.fromarray(pixels), (x, y))
        for row, text in enumerate(lines):
            draw.text((x + font_size // 2, y + height + font_size // 4 + row * line_height), text, fill=(235, 235, 235), font=font)
    return sheet
