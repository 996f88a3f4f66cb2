"""GIFs for slides: the light orbiting (one frame per light position) and the passes accumulating."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image, ImageSequence

from oim.cli import main


def frames_of(path):
    with Image.open(path) as gif:
        return [np.asarray(frame.convert("RGB"), dtype=float) for frame in ImageSequence.Iterator(gif)], gif.info["duration"]


def test_a_sweep_has_n_frames_that_differ(gl_ctx, tmp_path):
    out = tmp_path / "sweep.gif"
    assert main(["shot", "--sweep", "5", "--size", "96x96", "--map-size", "128", "--frame-delay", "50", "--out", str(out)]) == 0
    frames, delay = frames_of(out)
    assert len(frames) == 5 and delay == 50
    assert frames[0].shape[1] > 3 * 96  # the three modes side by side
    assert all(np.abs(a - b).mean() > 1.0 for a, b in zip(frames, frames[1:]))  # the light moved every frame


def test_the_passes_gif_has_one_frame_per_drawn_pass_and_grows(gl_ctx, tmp_path):
    out = tmp_path / "passes.gif"
    assert main(["shot", "--passes", "--size", "96x96", "--map-size", "128", "--light=0,1,0", "--out", str(out)]) == 0
    frames, delay = frames_of(out)
    assert len(frames) == 2 and delay == 900  # a light on +Y: Ny+ added, Ny- subtracted
    assert main(["shot", "--passes", "--size", "96x96", "--map-size", "128", "--out", str(out)]) == 0
    frames, _ = frames_of(out)
    assert len(frames) == 6
    right = [frame[:, frame.shape[1] // 2:] for frame in frames]  # the framebuffer after each pass
    brightness = [half.mean() for half in right]
    assert brightness[2] > brightness[1] > brightness[0]  # the three additive passes build the picture


@pytest.mark.parametrize("args, message", [
    (["--sweep", "4", "--out", "x.png"], "--sweep writes a video or an animated GIF"),
    (["--out", "x.gif"], "a GIF is an animation"),
    (["--sweep", "4", "--passes", "--out", "x.gif"], "each make their own GIF"),
    (["--sweep", "1", "--out", "x.gif"], "from 2 to 720"),
    (["--frame-delay", "100", "--out", "x.png"], "--frame-delay is for an animated GIF"),
])
def test_gif_options_are_checked(capsys, args, message):
    try:
        code = main(["shot", *args])
    except SystemExit as exit:  # argparse's own refusal of a value
        code = exit.code
    assert code == 2 and message in capsys.readouterr().err
