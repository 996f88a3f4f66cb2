"""Labelled side-by-side pictures and contact sheets (GL-free, Pillow)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from app.files import replacing


def to_uint8(image: np.ndarray) -> np.ndarray:
    """(H, W, 3) floats in [0, 1] (already 8-bit values) to uint8, exactly; uint8 stays as it is."""
    if image.dtype == np.uint8:
        return image
    scaled = np.clip(image, 0.0, 1.0)  # one float temporary, worked in place (an 8192^2 image is 0.8 GB of it)
    scaled *= 255.0
    return np.rint(scaled, out=scaled).astype(np.uint8)


def save_png(path: Path, pixels: np.ndarray | Image.Image) -> Path:
    """uint8 (H, W[, 3]), uint16 (H, W) (PNG stores it as 16-bit), floats in [0, 1], or a PIL image."""
    path.parent.mkdir(parents=True, exist_ok=True)
    if isinstance(pixels, np.ndarray) and pixels.dtype.kind == "f":
        pixels = to_uint8(pixels)
    image = pixels if isinstance(pixels, Image.Image) else Image.fromarray(pixels)
    # Level 1: a third of the encoding time of the default for files about a fifth larger.
    with replacing(path) as temporary:  # never half a PNG, even on Ctrl+C
        image.save(temporary, format="PNG", compress_level=1)
    return path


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
    sheet = Image.new("RGB", (columns * width + (columns - 1) * gap, rows * (height + caption) + (rows - 1) * gap), (24, 24, 24))
    from PIL import ImageDraw  # only for captions: a plain screenshot does not pay for it

    draw = ImageDraw.Draw(sheet)
    font = _font(font_size)
    for index, (pixels, lines) in enumerate(tiles):
        x = (index % columns) * (width + gap)
        y = (index // columns) * (height + caption + gap)
        sheet.paste(Image.fromarray(pixels), (x, y))
        for row, text in enumerate(lines):
            draw.text((x + font_size // 2, y + height + font_size // 4 + row * line_height), text, fill=(235, 235, 235), font=font)
    return sheet
