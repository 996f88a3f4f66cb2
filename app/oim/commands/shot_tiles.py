"""A big comparison shot drawn in tiles: the GL targets stay the size of one tile.

At 8192 x 8192 the targets of the three modes and the float reference are 44 bytes a pixel (on
llvmpipe that is main memory): 2.9 GB, held while the read images pile up beside them. Drawn in
tiles, each mode renders one tile at a time through a projection narrowed to that tile, and its
pixels are copied into the full-size arrays the measurement and the sheets read anyway.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from oim.gl.modes import Frame, ModeName
from oim.gl.scene import reference_and_mask
from oim.glm import glm

TILE_SIDE = 2048  # a tile's largest side: its targets are 44 x 2048^2 bytes, 185 MB
TILE_BYTES_PER_PIXEL = 44  # three RGBA8 targets and an RGBA32F one, each with its depth buffer
TILE_ABOVE_PIXELS = 2048 * 2048  # shots larger than this are drawn in tiles


def tiled(size: tuple[int, int], probe) -> bool:
    """Whether a comparison of this size is drawn in tiles (a probed pixel is drawn whole)."""
    return size[0] * size[1] > TILE_ABOVE_PIXELS and probe is None


def tile_matrix(size: tuple[int, int], left: int, top: int, tile_size: tuple[int, int]) -> glm.mat4:
    """Clip space of the whole image to that of the tile whose top-left pixel is (left, top)."""
    width, height = size
    tile_width, tile_height = tile_size
    bottom = height - top - tile_height  # GL counts rows from the bottom
    scale = glm.vec3(width / tile_width, height / tile_height, 1.0)
    offset = glm.vec3((width - 2 * left) / tile_width - 1.0, (height - 2 * bottom) / tile_height - 1.0, 0.0)
    return glm.translate(offset) * glm.scale(scale)  # type: ignore[return-value]  # pyglm's stubs type mat4 * mat4 as mat4x2


def tiles(size: tuple[int, int], side: int | None = None):
    """(left, top, (width, height)) of each tile, row by row from the top left."""
    width, height = size
    side = side or TILE_SIDE
    for top in range(0, height, side):
        for left in range(0, width, side):
            yield left, top, (min(side, width - left), min(side, height - top))


@dataclass
class TiledImages:
    images: dict  # ModeName -> (H, W, 3) uint8
    reference: np.ndarray  # (H, W, 3) float32
    mask: np.ndarray  # (H, W) bool
    clamped_reference: np.ndarray | None
    pass_images: list


def draw_in_tiles(scene, reference_scene, frame: Frame, size: tuple[int, int], clamped: bool, pass_frames: list[Frame],
                  side: int | None = None) -> TiledImages:
    """What the whole-image path reads (the three modes, the float reference and its mask, the
    clamp-first reference if `clamped`, the image after each of `pass_frames`), drawn tile by tile.
    The renderers are left drawing at the last tile's size."""
    width, height = size
    images = {name: np.empty((height, width, 3), np.uint8) for name in ModeName}
    reference = np.empty((height, width, 3), np.float32)
    mask = np.empty((height, width), bool)
    clamp_first = np.empty((height, width, 3), np.float32) if clamped else None
    passes = [np.empty((height, width, 3), np.uint8) for _ in pass_frames]
    for left, top, tile_size in tiles(size, side or TILE_SIDE):
        for renderer in {id(scene): scene, id(reference_scene): reference_scene}.values():
            renderer.resize(tile_size)
        narrowed = tile_matrix(size, left, top, tile_size)

        def in_tile(whole: Frame) -> Frame:
            return replace(whole, model_view_projection=narrowed * whole.model_view_projection)  # type: ignore[arg-type]  # pyglm's stubs

        rows, columns = slice(top, top + tile_size[1]), slice(left, left + tile_size[0])
        tile_frame = in_tile(frame)
        reference[rows, columns], mask[rows, columns] = reference_and_mask(scene, reference_scene, tile_frame)
        images[ModeName.REFERENCE][rows, columns] = reference_scene.drawn_uint8(ModeName.REFERENCE)
        for name in (ModeName.VERTEX, ModeName.OIM):
            images[name][rows, columns] = scene.image_uint8(name, tile_frame)
        if clamp_first is not None:
            clamp_first[rows, columns] = reference_scene.reference_float(replace(tile_frame, clamp_before_base_colour=True))[0]
        for picture, pass_frame in zip(passes, pass_frames):
            picture[rows, columns] = scene.image_uint8(ModeName.OIM, in_tile(pass_frame))
    return TiledImages(images, reference, mask, clamp_first, passes)
