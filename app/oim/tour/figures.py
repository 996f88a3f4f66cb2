"""The tour's extra pictures and figures, beside the three modes: what each pass changed, the error
inside the outline, the same step under other lights, the vectors of object space, a worked pixel.

Each function takes what the exporter already rendered for the step's frame (images, the
reference, the mask, the plan) and returns pixels or text; none of them chooses a number that the
frame did not produce. Pictures are uint8 (H, W, 3).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from oim.core.lighting.passes import MAP_NAMES, Blend, PassStep

INTERIOR_MARGIN_PX = 10  # "inside": more than this many pixels from the outline, where parallax and facets cannot reach
INTERIOR_LIMIT_LSB = 8  # the share of interior pixels worse than this is printed
ADDED, SUBTRACTED = np.array([60, 220, 90]), np.array([235, 60, 60])  # green adds, red subtracts
CONTRIBUTION_SCALES = (1, 2, 4, 8, 16, 32, 64)


def interior_mask(mask: np.ndarray, margin: int = INTERIOR_MARGIN_PX) -> np.ndarray:
    """The covered pixels more than `margin` pixels (8-connected steps) from any uncovered one."""
    from scipy import ndimage

    return ndimage.binary_erosion(mask, structure=np.ones((3, 3), bool), iterations=margin, border_value=0)


def interior_values(image: np.ndarray, reference: np.ndarray, mask: np.ndarray) -> dict[str, str]:
    """RMSE over the interior pixels and the share of them whose worst channel is over INTERIOR_LIMIT_LSB."""
    inner = interior_mask(mask)
    if not inner.any():
        return {"interior_pixels": "0"}
    error = np.abs(np.asarray(image, np.float64)[inner] - np.asarray(reference, np.float64)[inner]) * 255.0
    worst = error.max(axis=-1)
    return {"interior_pixels": f"{int(inner.sum()):,}", "interior_rmse": f"{math.sqrt(float(np.mean(error ** 2))):.2f}",
            "interior_over": f"{100.0 * float(np.mean(worst > INTERIOR_LIMIT_LSB)):.1f}"}


def contribution_scale(change_lsb: np.ndarray) -> int:
    """The power of two (1 to 64) that brings most of a pass's changes (the 90th percentile of the
    pixels it changed) to a visible brightness; the few larger changes saturate."""
    changed = np.abs(change_lsb[change_lsb != 0])
    typical = float(np.percentile(changed, 90)) if changed.size else 0.0
    fitting = [scale for scale in CONTRIBUTION_SCALES if typical * scale <= 200.0]
    return fitting[-1] if fitting else 1


def contribution_picture(before: np.ndarray, after: np.ndarray, scale: int | None = None) -> tuple[np.ndarray, int, int]:
    """What one pass changed, after - before in LSB (mean of the channels): green where it added, red
    where it subtracted, times `scale` (chosen by contribution_scale when None). Returns the picture,
    the scale and the number of pixels the pass changed."""
    change = (np.round(np.asarray(after, np.float64) * 255) - np.round(np.asarray(before, np.float64) * 255)).mean(axis=-1)
    scale = contribution_scale(change) if scale is None else scale
    strength = np.clip(np.abs(change) * scale / 255.0, 0.0, 1.0)[..., None]
    colour = np.where((change < 0)[..., None], SUBTRACTED, ADDED)
    return np.round(colour * strength).astype(np.uint8), scale, int(np.count_nonzero(change))


def changed_by(with_pass: np.ndarray, without: np.ndarray, mask: np.ndarray) -> tuple[int, float]:
    """How many covered pixels differ between two 8-bit renders, and by how many LSB at most."""
    difference = np.abs(np.round(np.asarray(with_pass, np.float64) * 255) - np.round(np.asarray(without, np.float64) * 255)).max(axis=-1)
    changed = (difference > 0) & mask
    return int(changed.sum()), float(difference[mask].max(initial=0.0))


def changed_pixels_picture(with_pass: np.ndarray, without: np.ndarray) -> np.ndarray:
    """The image dimmed to a third, with every pixel whose 8-bit value the pass changed in full red."""
    difference = np.abs(np.round(np.asarray(with_pass, np.float64) * 255) - np.round(np.asarray(without, np.float64) * 255)).max(axis=-1)
    picture = np.round(np.asarray(with_pass, np.float64) * 255 / 3).astype(np.uint8)
    picture[difference > 0] = SUBTRACTED
    return picture


def opposite_passes(plan: Sequence[PassStep]) -> set[int]:
    """Indices of the drawn subtractive passes: the halves of the normal facing away from the light."""
    return {index for index, step in enumerate(plan) if step.drawn and step.blend is Blend.REVERSE_SUBTRACT}


def naive_order(plan: Sequence[PassStep]) -> tuple[PassStep, ...]:
    """The same passes with every subtraction first, as a naive multipass would draw them."""
    subtract = [step for step in plan if step.blend is Blend.REVERSE_SUBTRACT]
    add = [step for step in plan if step.blend is Blend.ADD and step.map_index is not None]
    rest = [step for step in plan if step not in subtract and step not in add]
    return tuple(subtract + add + rest)


# --- the worked pixel ------------------------------------------------------------------------

def worked_pixel_lines(probe: dict, title: str) -> list[str]:
    """A probe (PixelProbe.as_json) as a table with headed columns, values in 0-255: per pass the
    texel, the colour drawn, the fragment texel x colour (RGB), the framebuffer before, the sum before
    the target clamps it, and after."""
    if not probe["covered"]:
        return [f"{title}: the model does not cover this pixel"]

    def rgb(values) -> str:
        return " ".join(f"{v:6.1f}" for v in values)

    head = f"{'#':>2} {'map':<6} {'blend':<10} {'texel':>5} {'colour (RGB)':>17}  {'fragment (RGB)':>20}  " \
           f"{'before':>20}  {'unclamped':>20}  {'after (clamped)':>20}"
    lines = [title, head, "-" * len(head)]
    for number, step in enumerate(probe["passes"], start=1):
        texel = step["texel"] if isinstance(step["texel"], float) else max(step["texel"])
        colour = step["colour"]
        before, after = np.asarray(step["before"]), np.asarray(step["after"])
        if step["blend"] in (Blend.ADD.value, Blend.REVERSE_SUBTRACT.value):
            fragment = np.round(texel * np.asarray(colour) * 255.0) if probe.get("fixed_point", True) else texel * np.asarray(colour) * 255.0
            sign = -1 if step["blend"] == Blend.REVERSE_SUBTRACT.value else 1
            unclamped = before + sign * fragment
        else:
            fragment, unclamped = np.full(3, np.nan), after
        verb = {"add": "+ add", "reverse-subtract": "- subtract"}.get(step["blend"], step["blend"])
        mark = "  <- clamped at 0" if (unclamped < -1e-9).any() else "  <- clamped at 255" if (unclamped > 255 + 1e-9).any() else ""
        fragment_text = rgb(fragment) if np.isfinite(fragment).all() else f"{'-':>20}"
        lines.append(f"{number:>2} {step['map']:<6} {verb:<10} {texel:5.3f} {' '.join(f'{c:5.3f}' for c in colour):>17}  "
                     f"{fragment_text:>20}  {rgb(before)}  {rgb(unclamped)}  {rgb(after)}{mark}")
    lines.append(f"result {rgb(probe['oim'])}   reference {rgb(probe['reference'])}   error {probe['error_lsb']:.2f} LSB")
    return lines


# --- object space: N, L and the six components -----------------------------------------------

def vector_diagram(light_world: Sequence[float], light_object: Sequence[float], object_to_world: np.ndarray,
                   texels: Sequence[float] | np.ndarray, side: int) -> np.ndarray:
    """Three panels: the world axes with L; the model's own axes with L and the probed normal N; and
    the six clamped components of N beside |Li|, with their signed products and the sum L.N.

    texels: the six map values the probed pixel read (Nx+ ... Nz-); N = (Nx+ - Nx-, ...).
    object_to_world: 3x3, columns the object axes in world space.
    """
    from PIL import Image, ImageDraw

    from oim.compose import _font

    font, small = _font(max(12, side // 22)), _font(max(11, side // 28))
    texels = [float(t) for t in texels]
    normal = np.array([texels[0] - texels[1], texels[2] - texels[3], texels[4] - texels[5]])
    picture = Image.new("RGB", (3 * side, side), (24, 24, 24))
    draw = ImageDraw.Draw(picture)
    axis_colours = ((235, 90, 90), (90, 220, 110), (100, 150, 255))
    # A view of world space from the side, right-handed: x to the front right, y up, z to the left
    # and back; from the front, a light from the front (large z) would be foreshortened to a dot.
    view = np.array([[0.5, 0.0, -0.87], [0.3, -0.95, 0.25]])

    def arrow(centre, vector, colour, label, width=3):
        tip = centre + view @ np.asarray(vector, float) * side * 0.36
        draw.line([tuple(centre), tuple(tip)], fill=colour, width=width)
        direction = tip - centre
        length = float(np.hypot(*direction)) or 1.0
        unit, across = direction / length, np.array([-direction[1], direction[0]]) / length
        head = [tuple(tip), tuple(tip - unit * 10 + across * 5), tuple(tip - unit * 10 - across * 5)]
        draw.polygon(head, fill=colour)
        draw.text(tuple(tip + unit * 6 + np.array([2, -8])), label, fill=colour, font=small)

    for panel, (title, axes, vectors) in enumerate((
            ("world space", np.eye(3), [(light_world, (255, 214, 64), "L (world)")]),
            ("the model's own space", np.asarray(object_to_world, float),
             [(np.asarray(object_to_world, float) @ np.asarray(light_object, float), (255, 214, 64), "L (object)"),
              (np.asarray(object_to_world, float) @ normal, (245, 245, 245), "N")]))):
        centre = np.array([panel * side + side * 0.5, side * 0.58])
        draw.text((panel * side + 10, 8), title, fill=(235, 235, 235), font=font)
        for index, name in enumerate("xyz"):
            arrow(centre, axes[:, index] * 0.8, axis_colours[index], name, width=1)
        for vector, colour, label in vectors:
            arrow(centre, vector, colour, label)
    lo = np.asarray(light_object, float)
    draw.text((side + 10, side - 2.4 * font.size), f"L = ({lo[0]:+.2f}, {lo[1]:+.2f}, {lo[2]:+.2f})", fill=(255, 214, 64), font=small)
    draw.text((side + 10, side - 1.3 * font.size), f"N = ({normal[0]:+.2f}, {normal[1]:+.2f}, {normal[2]:+.2f})",
              fill=(245, 245, 245), font=small)
    # The six components as bars: the map value of N, and what it is multiplied by.
    left, top, bar = 2 * side + 10, 8, side * 0.14
    draw.text((left, top), "the six passes at this pixel", fill=(235, 235, 235), font=font)
    total = 0.0
    row_height = (side - 3.2 * font.size) / 6
    for index, name in enumerate(MAP_NAMES):
        axis, half = divmod(index, 2)
        weight = float(light_object[axis])
        lit = (weight > 0) == (half == 0) and weight != 0
        sign = 1 if lit else -1
        product = sign * abs(weight) * texels[index]
        total += product
        y = top + 1.6 * font.size + index * row_height
        draw.text((left, y), name, fill=axis_colours[axis], font=small)
        width = texels[index] * bar * 2.2
        draw.rectangle([left + 42, y + 2, left + 42 + max(width, 1), y + row_height * 0.55], fill=axis_colours[axis])
        text = f"{'+' if sign > 0 else '-'} {abs(weight):.2f} x {texels[index]:.2f} = {product + 0.0:+.3f}" if weight else "Li = 0: no pass"
        shade = tuple(int(c) for c in ADDED) if product > 0 else tuple(int(c) for c in SUBTRACTED) if product < 0 else (160, 160, 160)
        draw.text((left + 42 + bar * 2.3, y), text, fill=shade, font=small)
    draw.text((left, side - 1.4 * font.size), f"L.N = {total:+.3f}  ->  max(0, L.N) = {max(total, 0.0):.3f}",
              fill=(255, 214, 64), font=small)
    return np.asarray(picture)


CROSS_SECTION_COLOURS = {"exact": (245, 245, 245), "additive first": (255, 214, 64), "naive": (235, 60, 60),
                         "per-vertex": (100, 150, 255)}


def cross_section_plot(curves: dict[str, np.ndarray], covered: np.ndarray, row: int, image: np.ndarray, width: int) -> np.ndarray:
    """A plot of one image row: each curve (0-255 along x, a value a pixel) as a line over the
    covered pixels, the y axis 0 to 255, beside the image with the row marked."""
    from PIL import Image, ImageDraw

    from oim.compose import _font

    side = image.shape[0]
    picture = Image.new("RGB", (width + side, side), (24, 24, 24))
    marked = np.array(image if image.dtype == np.uint8 else np.round(np.clip(image, 0, 1) * 255).astype(np.uint8))
    marked[row, ::2] = (255, 214, 64)
    picture.paste(Image.fromarray(marked), (0, 0))
    draw = ImageDraw.Draw(picture)
    font = _font(max(11, side // 28))
    left, top, right, bottom = side + 44, 28, side + width - 10, side - 30
    draw.rectangle([left, top, right, bottom], outline=(90, 90, 90))
    for level in (0, 64, 128, 192, 255):
        y = bottom - (bottom - top) * level / 255
        draw.line([(left, y), (right, y)], fill=(48, 48, 48))
        draw.text((side + 8, y - 7), f"{level}", fill=(170, 170, 170), font=font)
    count = len(covered)
    xs = left + (right - left) * (np.arange(count) + 0.5) / count
    widths = {"exact": 7, "per-vertex": 4}  # drawn under the thinner ones: where the curves agree all of them still show
    for name in sorted(curves, key=lambda name: -widths.get(name, 2)):
        values, colour, width = curves[name], CROSS_SECTION_COLOURS.get(name, (200, 200, 200)), widths.get(name, 2)
        points = []
        for x, value, inside in zip(xs, values, covered):
            if inside:
                points.append((float(x), float(bottom - (bottom - top) * min(max(value, 0), 255) / 255)))
            elif points:
                draw.line(points, fill=colour, width=width, joint="curve")
                points = []
        if points:
            draw.line(points, fill=colour, width=width, joint="curve")
    draw.text((side + 8, 6), f"row {row}, red channel (0-255):", fill=(235, 235, 235), font=font)
    legend = side + 8 + draw.textlength(f"row {row}, red channel (0-255):  ", font=font)
    for name, colour in CROSS_SECTION_COLOURS.items():
        if name in curves:
            draw.text((legend, 6), name, fill=colour, font=font)
            legend += draw.textlength(name + "   ", font=font)
    draw.text((left, bottom + 8), "x along the row: curves where the model covers it", fill=(170, 170, 170), font=font)
    return np.asarray(picture)


def zoomed(image: np.ndarray, centre: tuple[int, int], side: int, factor: int) -> np.ndarray:
    """A square of `side // factor` pixels around `centre`, enlarged `factor` times with no filtering."""
    half = side // factor // 2
    height, width = image.shape[:2]
    x = min(max(centre[0] - half, 0), max(width - 2 * half, 0))
    y = min(max(centre[1] - half, 0), max(height - 2 * half, 0))
    crop = image[y:y + 2 * half, x:x + 2 * half]
    enlarged = np.repeat(np.repeat(crop, factor, axis=0), factor, axis=1)
    out = np.zeros((side, side, 3), np.uint8)
    out[:enlarged.shape[0], :enlarged.shape[1]] = enlarged[:side, :side]
    return out
