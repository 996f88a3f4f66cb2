"""Videos for slides: `oim shot --turntable N` and `--sweep N` to H.264 MP4, decoded back with PyAV."""

from __future__ import annotations

import math
from pathlib import Path

import av  # a dependency (pyproject.toml): missing, the run fails, never skips
import numpy as np
import pytest
from PIL import Image

from oim.cli import main
from oim.compose import caption_layout
from oim.core.camera import OrbitCamera
from oim.core.lighting.light import Lighting
from oim.video import read_mp4, write_mp4

SIDE = 128
GAP = caption_layout([(np.zeros((SIDE, SIDE, 3)), [""])], 1).gap  # between the tiles of a frame
# 4:2:0 H.264 at CRF 16 against the lossless still, over the OIM pane: measured 0.80 LSB mean, p99
# 8, max 39 (the outline, where one chroma sample is shared by 2 x 2 pixels of model and background).
CODEC_MEAN_LSB, CODEC_P99_LSB = 1.5, 12


def pane(frame: np.ndarray, index: int) -> np.ndarray:
    """Tile `index` of a frame (per-vertex 0, OIM 1, reference 2, heatmap 3)."""
    x = index * (SIDE + GAP)
    return frame[:SIDE, x:x + SIDE].astype(np.int16)


def test_a_turntable_mp4_has_n_frames_the_model_turns_and_its_first_frame_is_the_still(gl_ctx, tmp_path):
    out, still = tmp_path / "spin.mp4", tmp_path / "still.png"
    common = ["--size", f"{SIDE}x{SIDE}", "--map-size", "256"]
    assert main(["shot", "--turntable", "8", *common, "--fps", "10", "--out", str(out)]) == 0
    frames = read_mp4(out)
    assert len(frames) == 8
    with av.open(str(out)) as container:
        stream = container.streams.video[0]
        assert stream.codec_context.name == "h264" and stream.average_rate == 10 and stream.codec_context.pix_fmt == "yuv420p"
    assert frames[0].shape[1] >= 4 * SIDE  # per-vertex, OIM, reference and the heatmap side by side
    moved = [np.abs(pane(a, 1) - pane(b, 1)).mean() for a, b in zip(frames, frames[1:])]
    assert min(moved) > 2.0, moved  # every frame turned the model (codec noise alone is well under 1)

    assert main(["shot", "--mode", "oim", *common, "--out", str(still)]) == 0
    difference = np.abs(pane(frames[0], 1) - np.asarray(Image.open(still).convert("RGB"), np.int16))
    assert difference.mean() <= CODEC_MEAN_LSB and np.percentile(difference, 99) <= CODEC_P99_LSB, (
        difference.mean(), np.percentile(difference, 99))
    # Not just any picture: frame 4 (half a turn) is far from the still.
    assert np.abs(pane(frames[4], 1) - np.asarray(Image.open(still).convert("RGB"), np.int16)).mean() > 4 * CODEC_MEAN_LSB


def test_a_sweep_mp4_has_a_frame_per_light_position(gl_ctx, tmp_path):
    out = tmp_path / "sweep.mp4"
    assert main(["shot", "--sweep", "5", "--size", "64x64", "--map-size", "128", "--out", str(out)]) == 0
    frames = read_mp4(out)
    assert len(frames) == 5
    assert all(np.abs(a.astype(int) - b.astype(int)).mean() > 1.0 for a, b in zip(frames, frames[1:]))  # the light moved


def test_a_turntable_gif_is_kept(gl_ctx, tmp_path):
    from PIL import ImageSequence

    out = tmp_path / "spin.gif"
    assert main(["shot", "--turntable", "3", "--size", "48x48", "--map-size", "64", "--fps", "20", "--out", str(out)]) == 0
    with Image.open(out) as gif:
        assert sum(1 for _ in ImageSequence.Iterator(gif)) == 3 and gif.info["duration"] == 50


def test_the_turntable_turns_the_camera_and_the_light_together():
    """The model turns under a still light: in the camera's frame the light never moves, and the
    camera goes once round, in equal steps."""
    from oim.animation import turntable_views

    camera = OrbitCamera(yaw_deg=-30.0, pitch_deg=20.0)
    lighting = Lighting((0.3, 0.8, 0.52), (1.0, 1.0, 1.0), (0.8, 0.8, 0.8))
    views = list(turntable_views(camera, lighting, 6))
    assert [view.yaw_deg for view, _ in views] == pytest.approx([-30.0 + 60.0 * k for k in range(6)])
    in_camera = []
    for view, lit in views:
        matrix = np.array(view.view(), dtype=np.float64).reshape(4, 4)  # world to camera
        in_camera.append(matrix[:3, :3] @ np.asarray(lit.direction_world))
    assert np.allclose(in_camera, in_camera[0], atol=1e-6)
    assert all(math.isclose(np.linalg.norm(lit.direction_world), np.linalg.norm(lighting.direction_world)) for _, lit in views)


def test_the_writer_pads_odd_sides_and_refuses_a_frame_of_another_size(tmp_path):
    from oim.errors import OimError

    frames = [np.full((33, 47, 3), 40 * k, np.uint8) for k in range(3)]
    assert write_mp4(tmp_path / "odd.mp4", iter(frames), 8) == 3
    back = read_mp4(tmp_path / "odd.mp4")
    assert len(back) == 3 and back[0].shape == (34, 48, 3)
    assert [int(np.median(frame)) for frame in back] == pytest.approx([0, 40, 80], abs=2)  # grey levels kept (BT.709 both ways)
    with pytest.raises(OimError, match="frame 2 is 20x20"):
        write_mp4(tmp_path / "mixed.mp4", [frames[0], np.zeros((20, 20, 3), np.uint8)], 8)
    assert not Path(tmp_path / "mixed.mp4").exists() and not list(tmp_path.glob(".mixed*"))  # whole or not at all


@pytest.mark.parametrize("args, message", [
    (["--turntable", "4", "--out", "x.png"], "--turntable writes a video or an animated GIF"),
    (["--out", "x.mp4"], "a video is an animation"),
    (["--sweep", "4", "--turntable", "4", "--out", "x.mp4"], "give one of them"),
    (["--turntable", "4", "--passes", "--out", "x.mp4"], "--passes makes a GIF"),
    (["--fps", "10", "--out", "x.png"], "--fps is for an animation"),
    (["--turntable", "1", "--out", "x.mp4"], "from 2 to 3600"),
])
def test_animation_mistakes_are_one_line(tmp_path, capsys, args, message):
    args = [a if not a.startswith("x.") else str(tmp_path / a) for a in args]
    try:
        code = main(["shot", *args])
    except SystemExit as exit:  # argparse's own refusal of a value
        code = exit.code
    assert code == 2 and message in capsys.readouterr().err
    assert not list(tmp_path.iterdir())
