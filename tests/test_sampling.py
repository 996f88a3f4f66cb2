"""The CPU's model of GL texture sampling: by hand, and against the GPU's sampler on maps of noise
(where nearest, bilinear and each mip level read clearly different values, so a sampler fault shows)."""

from __future__ import annotations

import numpy as np
import pytest

from oim.core.lighting.sampling import UNORM8_STEP, mip_levels, sample_bilinear, sample_maps, sample_nearest, sample_trilinear


def level(values):
    """The 8-bit levels k of what an 8-bit sampler read, checked to be as the GPU converts them: k x float32(1/255)."""
    values = np.asarray(values)
    k = np.round(values * 255)
    assert np.array_equal(values, (k.astype(np.float32) * UNORM8_STEP).astype(np.float64)), values * 255
    return k


def test_an_8bit_level_reads_as_k_times_the_float32_of_one_255th_as_llvmpipe_converts_it():
    """242 x float32(1/255) is 0.9490197, one float32 step above float32(242 / 255): the GPU's value,
    on which a 16f sum can round the other way (tests/test_gl_render.py)."""
    read = sample_nearest(np.array([[[242]]], np.uint8), np.array([[0.5, 0.5]]))[0, 0]
    assert np.float32(read) == np.float32(242) * np.float32(1 / 255) and np.float32(read) > np.float32(242 / 255)


def plane(*rows) -> np.ndarray:
    return np.array([rows], dtype=np.uint8)  # (1, S, S)


def test_nearest_reads_the_texel_whose_square_holds_the_uv():
    maps = plane([10, 20], [30, 40])  # row 0 at v = 0
    uv = np.array([[0.1, 0.1], [0.9, 0.1], [0.1, 0.9], [0.99, 0.6], [1.2, -0.3]])  # the last clamps to the edge
    assert level(sample_nearest(maps, uv)[0]).tolist() == [10, 20, 30, 40, 20]


def test_bilinear_by_hand_in_8bit_fixed_point():
    maps = plane([10, 20], [30, 41])
    # Texel centres at 0.25 and 0.75: there the texel itself; halfway along u 10 + (10 x 128 + 128) >> 8 = 15.
    centre, middle = np.array([[0.25, 0.25]]), np.array([[0.5, 0.25]])
    assert level(sample_bilinear(maps, centre)[0, 0]) == 10
    assert level(sample_bilinear(maps, middle)[0, 0]) == 15
    # The centre of all four: rows 15 and 30 + (11 x 128 + 128) >> 8 = 36 (35.5 rounds up), then 15 + (21 x 128 + 128) >> 8 = 26.
    assert level(sample_bilinear(maps, np.array([[0.5, 0.5]]))[0, 0]) == 26
    # A weight of 0.3 texels is 77/256 (76.8 rounded): 10 + (10 x 77 + 128) >> 8 = 13; a float map gets 10 + 3 = 13 exactly.
    assert level(sample_bilinear(maps, np.array([[0.25 + 0.3 / 2, 0.25]]))[0, 0]) == 13
    assert sample_bilinear(maps.astype(np.float32) / 255, np.array([[0.4, 0.25]]))[0, 0] * 255 == pytest.approx(13.0)


def test_mip_levels_by_hand():
    maps = plane([10, 21, 0, 0], [30, 40, 0, 0], [0, 0, 255, 255], [0, 0, 255, 254])
    levels = mip_levels(maps, 2)
    # Top left: rows 10 + (11 x 128 + 128) >> 8 = 16 and 35, then 16 + (19 x 128 + 128) >> 8 = 26 (the mean is 25.25).
    assert levels[1][0].tolist() == [[26, 0], [0, 255]]
    assert levels[2][0].tolist() == [[71]]  # rows 13 and 128, then 13 + (115 x 128 + 128) >> 8 = 71
    floats = mip_levels(maps.astype(np.float32), 1)[1][0]
    assert floats.tolist() == [[25.25, 0.0], [0.0, 254.75]]


def test_trilinear_mixes_two_levels_by_the_truncated_fraction():
    levels = [plane([0, 0], [0, 0]), plane([100])]
    # Level 0.4: a weight of floor(0.4 x 256) = 102, so 0 + (100 x 102 + 128) >> 8 = 40.
    assert level(sample_trilinear(levels, np.array([[0.5, 0.5]]), np.array([0.4]))[0, 0]) == 40
    assert level(sample_trilinear(levels, np.array([[0.5, 0.5]]), np.array([7.0]))[0, 0]) == 100  # clamped to the last level


def test_an_unknown_filtering_is_refused():
    with pytest.raises(ValueError, match="filtering"):
        sample_maps(plane([1])[None][0], np.zeros((1, 1, 4)), np.ones((1, 1), bool), "anisotropic", 0)


# A 4 x 4 map with no two texels alike (row 0 at v = 0), as 8-bit and as float.
RAMP = plane([10, 20, 30, 40], [50, 60, 70, 90], [100, 110, 130, 160], [200, 210, 220, 250])


@pytest.mark.parametrize("stored", [RAMP, RAMP.astype(np.float32) / 255], ids=["8bit", "float"])
def test_bilinear_inside_the_map_and_clamped_at_its_edges(stored):
    # (0.4, 0.6) is 1.1, 1.9 in texel centres: texels (1, 1) to (2, 2), weights 0.1 along u and 0.9 along v.
    # Float: rows 60 x 0.9 + 70 x 0.1 = 61 and 110 x 0.9 + 130 x 0.1 = 112, then 61 x 0.1 + 112 x 0.9 = 106.9.
    # 8-bit: weights round(25.6) = 26 and round(230.4) = 230: rows 60 + (10 x 26 + 128) >> 8 = 61 and
    # 110 + (20 x 26 + 128) >> 8 = 112, then 61 + (51 x 230 + 128) >> 8 = 107.
    inside = sample_bilinear(stored, np.array([[0.4, 0.6]]))[0, 0]
    assert level(inside) == 107 if stored.dtype == np.uint8 else inside * 255 == pytest.approx(106.9)
    # Within half a texel of an edge, and beyond it, both neighbours are the edge texel: clamp to edge, no wrapping.
    edges = np.array([[0.05, 0.05], [0.95, 0.95], [1.3, -0.2], [-0.4, 0.97], [0.875, 0.125]])
    assert (sample_bilinear(stored, edges)[0] * 255).round(4).tolist() == [10, 250, 40, 200, 40]


def test_float_mip_levels_are_stored_in_the_maps_format():
    halves = np.array([[[0.1, 0.2], [0.3, 0.7]]], dtype=np.float16)
    level = mip_levels(halves, 1)[1]
    mean = np.float64(halves).mean()  # 0.325..., not a half float: the level holds the half nearest it
    assert level.dtype == np.float16 and level[0, 0, 0] == np.float16(mean) and float(level[0, 0, 0]) != mean


# Three levels of constant texels (so bilinear in each is the constant): 200, 250 and 10.
LEVELS = [np.full((1, 4, 4), 200, np.uint8), np.full((1, 2, 2), 250, np.uint8), np.full((1, 1, 1), 10, np.uint8)]
AT = np.array([-0.5, 0.5, 1.5, 0.25, 9.0])  # below level 0, between 0 and 1, between 1 and 2, a quarter, past the last


def test_trilinear_by_hand_at_8bit_between_each_pair_of_levels():
    # 0.5: 200 + (50 x 128 + 128) >> 8 = 225; 1.5: 250 + (-240 x 128 + 128) >> 8 = 250 - 120 = 130 (the shift floors);
    # 0.25: a weight of 64, 200 + (50 x 64 + 128) >> 8 = 213 (the float mix would give 212.5).
    values = sample_trilinear(LEVELS, np.full((5, 2), 0.3), AT)
    assert values.shape == (1, 5) and level(values[0]).tolist() == [200, 225, 130, 213, 10]
    # Fixed point rounds each level's texel to 8 bits before the mix: 200 and 250 (not 200.78 and 251 of x 256).
    assert level(sample_trilinear([LEVELS[0], LEVELS[1]], np.array([[0.5, 0.5]]), np.array([0.5]))[0, 0]) == 225


def test_trilinear_with_float_levels_mixes_exactly():
    levels = [level.astype(np.float32) / 255 for level in LEVELS]
    values = sample_trilinear(levels, np.full((5, 2), 0.3), AT)
    assert (values[0] * 255).tolist() == pytest.approx([200, 225, 130, 212.5, 10])


def test_trilinear_with_one_level_is_bilinear_on_it():
    assert level(sample_trilinear(LEVELS[:1], np.array([[0.3, 0.3]]), np.array([0.7]))[0, 0]) == 200


@pytest.mark.parametrize("filtering", ["nearest", "bilinear", "mipmap"])
def test_the_sampler_reads_each_covered_pixel_with_its_filter_and_leaves_the_rest_zero(filtering):
    rng = np.random.default_rng(5)
    stored = rng.integers(0, 256, size=(6, 8, 8)).astype(np.uint8)
    uv_and_level = np.concatenate([rng.uniform(-0.1, 1.1, size=(3, 4, 2)), np.zeros((3, 4, 1)),
                                   np.linspace(-1.0, 5.0, 12).reshape(3, 4, 1)], axis=-1)
    covered = np.ones((3, 4), bool)
    covered[1, 2] = covered[0, 0] = False
    texels = sample_maps(stored, uv_and_level, covered, filtering, 2)
    assert texels.shape == (6, 3, 4) and not texels[:, ~covered].any()
    uv = uv_and_level[covered][:, :2]
    level = np.clip(uv_and_level[covered][:, 3], 0.0, 2.0)  # the GPU's level of detail, held to the levels there are
    expected = {"nearest": lambda: sample_nearest(stored, uv), "bilinear": lambda: sample_bilinear(stored, uv),
                "mipmap": lambda: sample_trilinear(mip_levels(stored, 2), uv, level)}[filtering]()
    assert np.array_equal(texels[:, covered], expected)
    assert not np.array_equal(expected, sample_nearest(stored, uv) if filtering != "nearest" else sample_bilinear(stored, uv))


def test_the_mip_levels_are_held_to_max_level_not_to_those_the_maps_could_have():
    stored = np.zeros((6, 8, 8), np.uint8)
    stored[:, :4, :4] = 255  # level 1 is 255 at its top-left quarter, level 2 at a quarter of its top-left texel ...
    uv_and_level = np.array([[[0.3, 0.3, 0.0, 3.0]]])  # the GPU asks for level 3 (of the 8 x 8 map's 4)
    texels = sample_maps(stored, uv_and_level, np.ones((1, 1), bool), "mipmap", 1)
    assert level(texels[0, 0, 0]) == 255  # read at level 1, where (0.3, 0.3) is inside the lit quarter


@pytest.fixture(scope="module")
def noise_maps():
    from oim.gl.bake import OimMaps

    rng = np.random.default_rng(7)
    normals = rng.normal(size=(256, 256, 3)).astype(np.float32)
    normals /= np.linalg.norm(normals, axis=-1, keepdims=True)
    return OimMaps(np.ones((256, 256), bool), 4, lambda: normals)


@pytest.mark.parametrize("precision", ["8bit", "32f"])
@pytest.mark.parametrize("filtering, size", [("nearest", 256), ("bilinear", 256), ("mipmap", 96)])
def test_the_cpu_samples_the_stored_maps_as_the_gpu_does(gl_ctx, noise_maps, precision, filtering, size):
    """At 96 x 96 pixels the 256 map is read at mip levels 1.9 to 3.6; at 256 x 256 magnified.

    Measured on llvmpipe: equal at every pixel (2e-5 LSB, the float read-back), at 8 bits too,
    where the bilinear weights are fixed point (1/256 of a texel) and each lerp rounds. On noise a
    wrong filter misses by tens of LSB on average (level 0 read where levels 2-3 were wanted: 43 LSB).
    """
    from scenes import heightfield

    from oim.core.camera import OrbitCamera
    from oim.core.lighting.emulate import emulate_oim
    from oim.core.lighting.light import Lighting
    from oim.core.lighting.precision import PRECISIONS
    from oim.gl.modes import ModeName
    from oim.gl.scene import SceneRenderer

    scene = SceneRenderer(gl_ctx, heightfield(16), noise_maps, PRECISIONS[precision], filtering, (size, size))
    try:
        frame = scene.frame(OrbitCamera(), Lighting((0.3, 0.5, 0.8)))
        gpu = scene.sample_map_texels(frame)[:6]
        cpu = scene.cpu_sampled_texels(frame)
        _, mask = scene.reference_float(frame)
        oim = scene.image(ModeName.OIM, frame)
    finally:
        scene.release()
    assert mask.mean() > 0.2
    assert np.abs(gpu - cpu[:6])[:, mask].max() * 255 <= 1e-3
    if precision == "8bit":
        assert np.abs(oim - emulate_oim(frame.plan, cpu, PRECISIONS[precision]))[mask].max() * 255 <= 1e-3
