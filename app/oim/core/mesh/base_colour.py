"""Every part's base colour in one texture: each part's own image (times its factor), or its factor
alone, packed into one atlas, and each part's texture coordinates moved into its tile.

A glTF truck has a texture for its body, another for its wheels and only a colour factor for its
glass; an OBJ has `map_Kd` on one material and `Kd` on another. The per-vertex, OIM and reference
passes read one base-colour texture (the original's eighth pass), so the parts' colours become
tiles of one image: a texture as it is (repeated in its tile as many times as its coordinates run
over 0..1), a factor as a small solid tile, vertex colours as a tile per triangle, each tile's border extended by a few texels so
filtering never reaches a neighbour's colour. GL-free; what cannot be used is said in a note.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

PADDING = 4  # texels of each tile's border repeated outwards: linear filtering and two mip levels stay in the tile
SOLID_TILE = 4  # a factor-only part's tile, in texels a side
MAX_ATLAS_SIDE = 8192  # larger sets of textures are scaled down to fit (with a note)
MAX_REPEATS = 16  # a texture repeated more often than this across a part is drawn in its average colour
WHITE = np.ones(4)


@dataclass
class PartColour:
    """What one part of a scene says about its base colour, as trimesh read it."""

    name: str
    vertices: int
    uvs: np.ndarray | None  # (n, 2), v up (GL's convention; images are top row first)
    image: object | None  # a PIL image, decoded only when merged
    factor: np.ndarray  # (4,) RGBA from 0 to 1: glTF's baseColorFactor, OBJ's Kd; white when none is given
    vertex_colours: np.ndarray | None = None  # (n, 3) from 0 to 1, one per vertex, each triangle's own (see unwelded)

    @property
    def coloured(self) -> bool:
        return self.image is not None or not np.allclose(self.factor[:3], 1.0) or self.vertex_colours is not None


def part_colour(name: str, visual, vertices: int, uvs: np.ndarray | None) -> PartColour:
    """The base colour of one trimesh geometry's visual (TextureVisuals or ColorVisuals)."""
    material = getattr(visual, "material", None)
    image = getattr(material, "baseColorTexture", None) or getattr(material, "image", None)
    factor = getattr(material, "baseColorFactor", None)
    if factor is None:
        factor = getattr(material, "diffuse", None)  # an OBJ's Kd (SimpleMaterial)
    if image is not None and min(image.size) < 4:
        # trimesh's placeholder for UVs without a material (a 2 x 2 image of its default grey): no colour at all
        image, factor = None, None
    factor = WHITE if factor is None else np.asarray(factor, dtype=np.float64).reshape(-1)[:4] / 255.0
    if len(factor) == 3:
        factor = np.append(factor, 1.0)
    colours = None
    if getattr(visual, "kind", None) == "vertex" and image is None:
        colours = np.asarray(visual.vertex_colors, dtype=np.float64)[:, :3] / 255.0
        colours = colours if len(colours) == vertices else None
    return PartColour(name, vertices, uvs, image, factor, colours)


def unwelded(part: PartColour, arrays: tuple) -> tuple[PartColour, tuple]:
    """A vertex-coloured part, and its (positions, faces, normals, uvs), with each triangle's corners
    its own vertices, so that each triangle can read a tile of its own (see _vertex_colour_tiles);
    any other part as it is."""
    if part.vertex_colours is None:
        return part, arrays
    from dataclasses import replace

    positions, faces, normals, uvs = arrays

    def corners(values):
        return None if values is None else values[faces].reshape(-1, values.shape[1])

    colour = replace(part, vertices=3 * len(faces), vertex_colours=corners(part.vertex_colours), uvs=corners(part.uvs))
    return colour, (corners(positions), np.arange(3 * len(faces)).reshape(-1, 3), corners(normals), corners(uvs))


@dataclass
class MergedColour:
    image: np.ndarray  # (H, W, 3) uint8, top row first
    texture_uvs: np.ndarray  # (V, 2) float64 over all parts, in the order given
    notes: tuple[str, ...]


def merge_base_colours(parts: list[PartColour]) -> MergedColour | None:
    """One texture for all the parts, or None when no part has a colour of its own (the model is then
    drawn with the procedural base colour only when asked, as before)."""
    notes: list[str] = []
    if not any(part.coloured for part in parts):
        return None
    shared = _one_shared_image(parts)
    if shared is not None:
        return MergedColour(shared, np.concatenate([part.uvs for part in parts]), tuple(notes))
    tiles, mappers = [], []
    for part in parts:
        tile, mapper, note = _tile(part)
        tiles.append(tile)
        mappers.append(mapper)
        notes += [note] if note else []
    scale = _fit_scale(tiles)
    if scale < 1:
        tiles = [_resized(tile, scale) for tile in tiles]
        notes.append(f"the parts' textures were scaled by {scale:.2f} to fit one {MAX_ATLAS_SIDE} x {MAX_ATLAS_SIDE} texture")
    positions, (width, height) = _shelf_pack([(t.shape[1] + 2 * PADDING, t.shape[0] + 2 * PADDING) for t in tiles])
    atlas = np.full((height, width, 3), 255, dtype=np.uint8)
    uvs = []
    for tile, mapper, (x, y) in zip(tiles, mappers, positions):
        padded = np.pad(tile, ((PADDING, PADDING), (PADDING, PADDING), (0, 0)), mode="edge")
        atlas[y:y + padded.shape[0], x:x + padded.shape[1]] = padded
        local = mapper()  # (n, 2) in 0..1 of the tile, v up
        inner_x, inner_y, inner_w, inner_h = x + PADDING, y + PADDING, tile.shape[1], tile.shape[0]
        u = (inner_x + local[:, 0] * inner_w) / width
        v = 1.0 - (inner_y + (1.0 - local[:, 1]) * inner_h) / height
        uvs.append(np.stack([u, v], axis=1))
    return MergedColour(atlas, np.concatenate(uvs), tuple(notes))


def _one_shared_image(parts: list[PartColour]) -> np.ndarray | None:
    """Every part reads the same image with the same factor and coordinates within it: that image
    (times the factor) as it is, coordinates unchanged."""
    first, factor = parts[0].image, parts[0].factor[:3]
    if first is None or any(part.image is not first or part.uvs is None or not np.allclose(part.factor[:3], factor)
                            for part in parts):
        return None
    if any(np.asarray(part.uvs).min() < -1e-3 or np.asarray(part.uvs).max() > 1 + 1e-3 for part in parts):
        return None  # repeats: tiled in the merged atlas
    image = _rgb(first)
    return image if np.allclose(factor, 1.0) else np.round(image * factor).astype(np.uint8)


def _tile(part: PartColour):
    """(tile image, a function giving the part's coordinates in 0..1 of the tile, a note or '')."""
    factor = part.factor[:3]
    count = part.vertices

    def centre():
        return np.full((count, 2), 0.5)

    if part.vertex_colours is not None:
        return _vertex_colour_tiles(part.vertex_colours * factor)
    if part.image is None:
        return _solid(factor), centre, ""
    if part.uvs is None:
        return _solid(factor), centre, (f"part '{part.name}': its texture is not used: the part has no texture "
                                        "coordinates (drawn in its colour factor)")
    image = _rgb(part.image)
    if not np.allclose(factor, 1.0):
        image = np.round(image * factor).astype(np.uint8)
    uvs = np.asarray(part.uvs, dtype=np.float64)
    if not np.isfinite(uvs).all():
        return _solid(image.reshape(-1, 3).mean(axis=0) / 255), centre, (
            f"part '{part.name}': its texture is not used: some texture coordinates are not finite (drawn in its average colour)")
    low = np.floor(uvs.min(axis=0) + 1e-6)
    high = np.maximum(np.ceil(uvs.max(axis=0) - 1e-6), low + 1)
    repeats = (high - low).astype(int)
    if repeats.prod() > MAX_REPEATS:
        return _solid(image.reshape(-1, 3).mean(axis=0) / 255), centre, (
            f"part '{part.name}': its texture is repeated {repeats[0]} x {repeats[1]} times across it, more than one "
            f"atlas tile holds ({MAX_REPEATS}): drawn in the texture's average colour")
    tiled = np.tile(image, (repeats[1], repeats[0], 1))  # rows repeat upwards as v does: the same image either way
    return tiled, lambda: (uvs - low) / repeats, ""


VERTEX_TILE = 4  # texels a side of each vertex-coloured triangle's tile


def _vertex_colour_tiles(colours: np.ndarray):
    """Vertex colours as a texture: each triangle (three consecutive vertices) gets a VERTEX_TILE square
    tile whose texels hold the linear blend of its corners' colours at their centres, its corners at
    the centres of three corner texels. Bilinear filtering of a linear function is that function, so
    inside the triangle the texture reads what GL's interpolation of the colours gives (to 8 bits;
    where the blend runs past 0 or 1 outside the triangle it is clamped there)."""
    triangles = colours.reshape(-1, 3, 3)
    count = len(triangles)
    side = int(np.ceil(np.sqrt(count)))
    texel = (np.arange(VERTEX_TILE) + 0.5 - 0.5) / (VERTEX_TILE - 1)  # 0 at the first centre, 1 at the last
    u, v = np.meshgrid(texel, texel[::-1])  # image rows top first; v up
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    tiles = a[:, None, None] + u[None, ..., None] * (b - a)[:, None, None] + v[None, ..., None] * (c - a)[:, None, None]
    image = np.zeros((side * VERTEX_TILE, side * VERTEX_TILE, 3))
    rows, columns = np.divmod(np.arange(count), side)
    grid = image.reshape(side, VERTEX_TILE, side, VERTEX_TILE, 3)
    grid[rows, :, columns] = tiles
    image = np.round(np.clip(image, 0, 1) * 255).astype(np.uint8)
    size = side * VERTEX_TILE
    corner = np.array([[0.5, 0.5], [VERTEX_TILE - 0.5, 0.5], [0.5, VERTEX_TILE - 0.5]])  # texel units, v up within the tile

    def mapper():
        x = columns[:, None] * VERTEX_TILE + corner[None, :, 0]
        y_up = (side - 1 - rows)[:, None] * VERTEX_TILE + corner[None, :, 1]
        return np.stack([x / size, y_up / size], axis=-1).reshape(-1, 2)

    return image, mapper, ""


def _solid(colour: np.ndarray) -> np.ndarray:
    rgb = np.round(np.clip(np.asarray(colour, dtype=np.float64)[:3], 0, 1) * 255).astype(np.uint8)
    return np.broadcast_to(rgb, (SOLID_TILE, SOLID_TILE, 3)).copy()


def _rgb(image) -> np.ndarray:
    return np.asarray(image.convert("RGB"), dtype=np.uint8)  # PIL decodes only now


def _fit_scale(tiles: list[np.ndarray]) -> float:
    area = sum((t.shape[0] + 2 * PADDING) * (t.shape[1] + 2 * PADDING) for t in tiles)
    largest = max(max(t.shape[:2]) + 2 * PADDING for t in tiles)
    # Shelf packing wastes up to about a third: leave room for it.
    return min(1.0, MAX_ATLAS_SIDE / largest, MAX_ATLAS_SIDE / np.sqrt(area * 1.5))


def _resized(tile: np.ndarray, scale: float) -> np.ndarray:
    if tile.shape[0] <= SOLID_TILE and tile.shape[1] <= SOLID_TILE:
        return tile
    from PIL import Image

    size = (max(1, round(tile.shape[1] * scale)), max(1, round(tile.shape[0] * scale)))
    return np.asarray(Image.fromarray(tile).resize(size, Image.Resampling.LANCZOS))


def _shelf_pack(sizes: list[tuple[int, int]]) -> tuple[list[tuple[int, int]], tuple[int, int]]:
    """Top-left corners for rectangles (w, h), tallest first along shelves of a width near the square root of their area."""
    width = max(max(w for w, _ in sizes), int(np.ceil(np.sqrt(sum(w * h for w, h in sizes)))))
    order = sorted(range(len(sizes)), key=lambda i: -sizes[i][1])
    positions: list[tuple[int, int]] = [(0, 0)] * len(sizes)
    x = y = shelf = 0
    for index in order:
        w, h = sizes[index]
        if x + w > width:
            x, y, shelf = 0, y + shelf, 0
        positions[index] = (x, y)
        x, shelf = x + w, max(shelf, h)
    return positions, (width, y + shelf)
