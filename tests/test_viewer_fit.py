"""The fit check itself (oim/viewer/fit.py), on draw commands made by hand: a glyph past its clip rectangle
is a cut, one inside or a shape is not, a window's own scrolling is allowed, a number under a handle is covered."""

import numpy as np

from oim.viewer.fit import VERTEX_DTYPE, FitCheck


def quads(*rects, uv=((0.1, 0.2), (0.3, 0.4))) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and indices of PrimRectUV quads, after a lone triangle (as a circle's odd count would leave)."""
    vertices = [((0, 0), (0.5, 0.5), 0)] * 3
    indices = [0, 1, 2]
    (u0, v0), (u1, v1) = uv
    for x0, y0, x1, y1 in rects:
        first = len(vertices)
        vertices += [((x0, y0), (u0, v0), 0), ((x1, y0), (u1, v0), 0), ((x1, y1), (u1, v1), 0), ((x0, y1), (u0, v1), 0)]
        indices += [first, first + 1, first + 2, first, first + 2, first + 3]
    return np.array(vertices, VERTEX_DTYPE), np.array(indices, np.uint32)


def test_a_glyph_past_its_clip_rectangle_is_a_cut_and_one_inside_is_not():
    check = FitCheck()
    check._scan_command(*quads((10, 10, 18, 24), (95, 10, 103, 24)), (0, 0, 100, 50))
    assert [misfit.kind for misfit in check.misfits] == ["cut right"]
    check = FitCheck()
    check._scan_command(*quads((10, 10, 18, 24), (80, 10, 88, 24)), (0, 0, 100, 50))
    assert check.misfits == []


def test_shapes_and_scrolled_windows_are_not_cuts():
    check = FitCheck()
    check._scan_command(*quads((95, 10, 130, 24), uv=((0.5, 0.5), (0.5, 0.5))), (0, 0, 100, 50))  # the white texel: a shape
    assert check.misfits == []
    check.scrolls((0, 0, 100, 50), "y")
    check._scan_command(*quads((10, 45, 18, 59)), (0, 0, 100, 50))  # the panel's last row, scrolled half out
    assert check.misfits == []
    check._scan_command(*quads((95, 10, 103, 24)), (0, 0, 100, 50))  # sideways it does not scroll
    assert [misfit.kind for misfit in check.misfits] == ["cut right"]


def test_a_number_under_a_handle_is_covered():
    check = FitCheck()
    check.covered("20.6", (10, 0, 40, 10), (50, 0, 62, 10))
    assert check.misfits == []
    check.covered("20.6", (10, 0, 40, 10), (35, 0, 47, 10))
    assert [misfit.kind for misfit in check.misfits] == ["covered"]
