"""The `oim` command end to end, in a child process as a user runs it."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]


def oim(*args, cwd=None, env=None):
    env = {**os.environ, "PYTHONPATH": str(ROOT / "app"), **(env or {})}
    return subprocess.run([sys.executable, "-m", "oim", *map(str, args)], capture_output=True, text=True, cwd=cwd, env=env, timeout=300)


@pytest.fixture(scope="module")
def needs_gl(gl_ctx):
    return gl_ctx


@pytest.mark.parametrize("args, expected", [
    (["shot", "/nonexistent/model.obj"], "no such file"),
    (["shot", "--light", "0,0,0"], "zero length"),
    (["bake", "/nonexistent/model.obj", "--out-dir", "x"], "no such file"),
])
def test_user_mistakes_get_one_line_and_exit_code_2(args, expected, tmp_path):
    result = oim(*args, cwd=tmp_path)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("oim: error: ") and expected in lines[0], result.stderr
    assert "Traceback" not in result.stderr


@pytest.mark.parametrize("args", [["shot", "--size", "banana"], ["shot", "--map-size", "1000"], ["shot", "--light", "1,2"]])
def test_bad_options_are_refused_by_argparse(args):
    result = oim(*args)
    assert result.returncode == 2 and "Traceback" not in result.stderr and "error:" in result.stderr


def test_debug_shows_the_traceback(tmp_path):
    result = oim("--debug", "shot", "/nonexistent/model.obj", cwd=tmp_path)
    assert result.returncode != 0 and "Traceback" in result.stderr


def _model_pixels(path, mask):
    return np.asarray(Image.open(path).convert("RGB"), dtype=np.int64)[mask]


def test_shot_writes_every_output_and_the_light_moves_the_lit_side(needs_gl, tmp_path):
    result = oim("shot", "--out-dir", tmp_path / "a", "--size", "200x200", "--map-size", "256", "--passes", "--light", "1,0.2,0.3")
    assert result.returncode == 0, result.stderr
    out = tmp_path / "a"
    for name in ("vertex.png", "oim.png", "reference.png", "heatmap.png", "mask.png", "metrics.json", "passes.png", "all.png"):
        assert (out / name).is_file(), name
    metrics = json.loads((out / "metrics.json").read_text())
    for mode in ("vertex", "oim", "reference"):
        assert {"max_lsb", "rmse_lsb", "p99_lsb", "psnr_db", "frame_ms"} <= metrics["modes"][mode].keys()
    assert len(metrics["oim"]["passes"]) == 6 and {"map", "colour", "blend"} <= metrics["oim"]["passes"][0].keys()
    assert {"load_s", "unwrap_s", "bake_s"} <= metrics["timings"].keys()
    assert metrics["model"]["faces"] == 3674 and metrics["model"]["uv_source"] in ("xatlas", "grid")
    assert metrics["gl_renderer"]

    mask = np.asarray(Image.open(out / "mask.png"))[..., 0] > 0
    assert 0.1 < mask.mean() < 0.9
    oim_pixels = _model_pixels(out / "oim.png", mask)
    assert oim_pixels.std() > 10 and len(np.unique(oim_pixels)) > 50  # neither blank nor uniform

    moved = oim("shot", "--mode", "oim", "--out", tmp_path / "b.png", "--size", "200x200", "--map-size", "256", "--light=-1,0.2,0.3")
    assert moved.returncode == 0, moved.stderr
    moved_pixels = _model_pixels(tmp_path / "b.png", mask)
    # World +x is image right (camera yaw 30): light from +x makes the right half the brighter one,
    # light from -x the left half, and the right half loses much of its light.
    columns = np.nonzero(mask)[1]
    right = columns > np.median(columns)
    assert oim_pixels[right].mean() > oim_pixels[~right].mean() + 10
    assert moved_pixels[~right].mean() > moved_pixels[right].mean() + 10
    assert oim_pixels[right].mean() > moved_pixels[right].mean() + 20


def test_bake_writes_six_maps_an_atlas_preview_and_statistics(needs_gl, tmp_path):
    result = oim("bake", "--out-dir", tmp_path, "--map-size", "256")
    assert result.returncode == 0, result.stderr
    names = ["Nxpos", "Nxneg", "Nypos", "Nyneg", "Nzpos", "Nzneg"]
    planes = [np.asarray(Image.open(tmp_path / f"{n}.png"), dtype=np.float64) / 255 for n in names]
    assert all(p.shape == (256, 256) for p in planes)
    squared = sum(p**2 for p in planes)
    assert np.abs(squared - 1).max() < 0.02  # Equation 3 on unit normals, everywhere (dilated too)
    assert (tmp_path / "atlas.png").is_file()
    report = json.loads((tmp_path / "maps.json").read_text())
    assert all(0.9 < report["maps"][name]["max"] <= 1.0 for name in ("Nx+", "Nx-", "Ny+", "Ny-", "Nz+", "Nz-"))


def test_bake_16_bit(needs_gl, tmp_path):
    result = oim("bake", "--out-dir", tmp_path, "--map-size", "64", "--precision", "16f")
    assert result.returncode == 0, result.stderr
    image = Image.open(tmp_path / "Nxpos.png")
    assert image.mode.startswith("I") and np.asarray(image).max() > 255


def test_no_gl_context_is_one_actionable_line(monkeypatch):
    import moderngl

    from oim.errors import OimError
    from oim.gl.context import create_headless_context

    def refuse(**_):
        raise Exception("eglInitialize failed (0x3001)\nsecond line")

    monkeypatch.setattr(moderngl, "create_context", refuse)
    with pytest.raises(OimError) as caught:
        create_headless_context()
    message = str(caught.value)
    assert "\n" not in message and "eglInitialize failed" in message
    assert "apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri" in message and "__EGL_VENDOR_LIBRARY_FILENAMES" in message


@pytest.mark.parametrize("argv, expected", [
    (["box.obj"], ["view", "box.obj"]),
    (["--debug", "box.obj", "--map-size", "512"], ["--debug", "view", "box.obj", "--map-size", "512"]),
    (["--size", "800x600", "box.obj"], ["view", "--size", "800x600", "box.obj"]),
    (["shot", "box.obj"], ["shot", "box.obj"]),  # a command name stays a command, even if such a file exists
    ([], []), (["--debug"], ["--debug"]), (["-h"], ["-h"]),  # plain oim: main opens the bunny
])
def test_a_first_word_that_is_not_a_command_is_a_model_for_the_viewer(argv, expected):
    from oim.cli import with_view_command

    assert with_view_command(argv) == expected


def test_oim_model_reaches_the_viewer_and_a_typo_is_named(tmp_path):
    env_without_display = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    run = subprocess.run([sys.executable, "-m", "oim", str(ROOT / "assets" / "bunny.ply")], capture_output=True, text=True,
                         env={**env_without_display, "PYTHONPATH": str(ROOT / "app")}, timeout=60)
    assert run.returncode == 2 and "no display" in run.stderr and "invalid choice" not in run.stderr
    typo = oim("shto", cwd=tmp_path)
    assert typo.returncode == 2 and "shto: not a command (did you mean `oim shot`?)" in typo.stderr
    far = oim("zzqq", cwd=tmp_path)  # a word like no command's name: a missing model, and the commands listed
    assert far.returncode == 2 and "zzqq: no such file (and not a command: view, shot" in far.stderr


def test_a_cold_shot_leaves_every_cache_entry_whole_though_it_exits_at_once(tmp_path):
    """`oim` leaves through os._exit, and the bake's entries are written on a background thread:
    they must be finished first (each entry reads back; 2048 maps: 48 MB of normals outlast the draw)."""
    from oim.core.cache import read_entry

    cache = tmp_path / "cache"
    done = oim("shot", "--mode", "oim", "--size", "64x64", "--map-size", "2048", "--out", tmp_path / "a.png",
               env={"OIM_CACHE_DIR": str(cache)})
    assert done.returncode == 0, done.stderr
    names = sorted(path.name.split("-")[0] for path in cache.iterdir())
    assert names == ["atlas", "bake", "bake", "model"]  # bake and bake-normals
    assert all(read_entry(path) is not None for path in cache.iterdir())
