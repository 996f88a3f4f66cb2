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


CLIP = (0, 0, 100, 50)


def misfits(*rects, clip=CLIP, check=None, **kw) -> list[tuple]:
    check = check or FitCheck()
    check._scan_command(*quads(*rects, **kw), clip)
    return [(m.kind, tuple(float(v) for v in m.where), tuple(m.limit), m.text) for m in check.misfits]


def test_each_side_of_the_clip_names_its_cut_the_first_glyph_and_how_many_crossed():
    assert misfits((-5, 10, 3, 24)) == [("cut left", (-5.0, 10.0, 3.0, 24.0), CLIP, "1 glyphs")]
    assert misfits((95, 10, 103, 24), (96, 30, 104, 40)) == [("cut right", (95.0, 10.0, 103.0, 24.0), CLIP, "2 glyphs")]
    assert misfits((10, -4, 18, 10)) == [("cut top", (10.0, -4.0, 18.0, 10.0), CLIP, "1 glyphs")]
    assert misfits((10, 45, 18, 59)) == [("cut bottom", (10.0, 45.0, 18.0, 59.0), CLIP, "1 glyphs")]
    assert [m[0] for m in misfits((-5, -4, 103, 59))] == ["cut left", "cut right", "cut top", "cut bottom"]


def test_three_quarters_of_a_pixel_past_the_clip_is_no_cut_and_a_glyph_out_of_sight_is_none():
    assert misfits((-0.75, 10, 8, 24), (90, 10, 100.75, 24), (10, -0.75, 18, 8), (10, 40, 18, 50.75)) == []
    assert [m[0] for m in misfits((-0.8, 10, 8, 24))] == ["cut left"]
    assert [m[0] for m in misfits((90, 10, 100.8, 24))] == ["cut right"]
    assert [m[0] for m in misfits((10, -0.8, 18, 8))] == ["cut top"]
    assert [m[0] for m in misfits((10, 40, 18, 50.8))] == ["cut bottom"]
    # wholly outside (touching the edge is outside): clipped away, not cut
    assert misfits((100, 10, 108, 24), (-8, 10, 0, 24), (10, -8, 18, 0), (10, 50, 18, 58)) == []
    assert [m[0] for m in misfits((99.5, 10, 108, 24))] == ["cut right"]


def test_only_rectangles_of_the_atlas_are_glyphs_and_a_lone_triangle_is_nothing():
    assert misfits((95, 10, 130, 24), uv=((0.1, 0.2), (0.3, 0.2))) == []  # one v: an antialiased line
    assert misfits((95, 10, 130, 24), uv=((0.1, 0.2), (0.1, 0.4))) == []  # one u
    check = FitCheck()
    vertices, _ = quads((95, 10, 130, 24))
    check._scan_command(vertices, np.array([3, 4, 5], np.uint32), CLIP)
    check._scan_command(vertices, np.array([3, 4, 5, 3, 4, 6], np.uint32), CLIP)  # i, i+1, i+2, i, i+1, i+3: not a quad
    assert check.misfits == [] and check.frames == 0


def test_a_scrolling_rectangle_allows_clips_within_a_pixel_of_it_on_its_axes_until_the_next_frame():
    check = FitCheck()
    check.scrolls(CLIP, "x")
    assert misfits((99, 10, 110, 24), clip=(-1, -1, 101, 51), check=check) == []
    for clip in ((-1.5, 0, 100, 50), (0, -1.5, 100, 50), (0, 0, 101.5, 50), (0, 0, 100, 51.5)):
        assert [m[0] for m in misfits((99, 10, 110, 24), clip=clip, check=FitCheck(scrolling=list(check.scrolling)))] == ["cut right"]
    check.new_frame()
    assert [m[0] for m in misfits((99, 10, 110, 24), check=check)] == ["cut right"]


def test_covered_and_inside_leave_three_quarters_of_a_pixel_and_say_what_and_where():
    check = FitCheck()
    for other in ((39.25, 0, 50, 10), (0, 0, 10.75, 10), (20, 10, 30, 20), (20, -10, 30, 0)):
        check.covered("20.6", (10, 0, 40, 10), other)
    assert check.misfits == []
    for other in ((39.2, 0, 50, 10), (0, 0, 10.8, 10), (20, 9.9, 30, 20), (20, -10, 30, 0.1)):
        check.covered("20.6", (10, 0, 40, 10), other)
    assert [(m.kind, m.where, m.limit, m.text) for m in check.misfits] == [
        ("covered", (10, 0, 40, 10), other, "20.6")
        for other in ((39.2, 0, 50, 10), (0, 0, 10.8, 10), (20, 9.9, 30, 20), (20, -10, 30, 0.1))]
    check = FitCheck()
    check.inside("Phong", (9.25, 0, 60.75, 10), (10, 0, 60, 10))
    assert check.misfits == []
    check.inside("Phong", (9.2, 0, 50, 10), (10, 0, 60, 10))
    check.inside("Phong", (20, 0, 60.8, 10), (10, 0, 60, 10))
    assert [(m.kind, m.where, m.limit, m.text) for m in check.misfits] == [
        ("cut", (9.2, 0, 50, 10), (10, 0, 60, 10), "Phong"), ("cut", (20, 0, 60.8, 10), (10, 0, 60, 10), "Phong")]


def test_a_misfit_reads_as_its_kind_text_and_rectangles_in_whole_units():
    from oim.viewer.fit import Misfit

    assert str(Misfit("cut right", (95.4, 10, 103, 24), CLIP, "2 glyphs")) == "cut right: 2 glyphs at (95, 10, 103, 24), limit (0, 0, 100, 50)"
    assert str(Misfit("covered", (10, 0, 40, 10), (35, 0, 47, 10))) == "covered: a glyph at (10, 0, 40, 10), limit (35, 0, 47, 10)"


def test_each_index_of_the_quad_pattern_decides():
    vertices, _ = quads((95, 10, 130, 24))
    whole = [3, 4, 5, 3, 5, 6]
    check = FitCheck()
    check._scan_command(vertices, np.array(whole, np.uint32), CLIP)
    assert len(check.misfits) == 1
    for place in range(1, 6):
        broken = list(whole)
        broken[place] = 7 - broken[place] % 4  # another corner of the quad
        check = FitCheck()
        check._scan_command(vertices, np.array(broken, np.uint32), CLIP)
        assert check.misfits == [], broken


def test_scrolling_allows_a_cut_on_every_side_of_its_axes():
    check = FitCheck()
    check.scrolls(CLIP, "xy")
    assert misfits((-5, 10, 3, 24), (95, 10, 103, 24), (10, -4, 18, 10), (10, 45, 18, 59), check=check) == []
    check = FitCheck()
    check.scrolls(CLIP, "y")
    assert [m[0] for m in misfits((-5, -4, 3, 24), check=check)] == ["cut left"]
    check = FitCheck()
    check.scrolls(CLIP, "x")
    assert [m[0] for m in misfits((-5, -4, 3, 24), check=check)] == ["cut top"]


def test_each_quad_is_a_glyph_by_its_own_uvs_beside_a_glyph():
    glyph_vertices, glyph_indices = quads((10, 10, 18, 24))  # inside
    for uv in (((0.1, 0.2), (0.1, 0.4)), ((0.1, 0.2), (0.3, 0.2))):  # one u, one v: not glyphs, though they cross
        line_vertices, line_indices = quads((95, 10, 130, 24), uv=uv)
        vertices = np.concatenate([glyph_vertices, line_vertices])
        indices = np.concatenate([glyph_indices, line_indices + len(glyph_vertices)])
        check = FitCheck()
        check._scan_command(vertices, indices, CLIP)
        assert check.misfits == [], uv
