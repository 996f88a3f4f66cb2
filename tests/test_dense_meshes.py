"""Dense meshes never give a silently broken image.

A sphere whose triangles are many for the map size: with xatlas off (its worker crashing) or timed
out, the grid atlas used to be baked at the requested size, with gaps under a texel between
triangles, and OIM came out speckled (RMSE 20 LSB, max 228 on this 5,120-face sphere at 256)
while `oim shot` exited 0. Now the map grows until the gaps hold the bake, and the OIM image is
right, or the model is refused with the ways out.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import trimesh

from oim import defaults
from oim.core.lighting.light import unit_light_direction
from oim.core.lighting.passes import PassOrder
from oim.errors import OimError

ROOT = Path(__file__).resolve().parents[1]
MAX_OIM_RMSE_LSB = 1.5  # the bound for a smooth sphere of any density
MAX_OIM_LSB = 3.5  # the 8-bit arithmetic's own bound is 3.23 (docs/precision.md)


def icosphere_file(folder: Path, subdivisions: int) -> Path:
    path = folder / f"icosphere-{subdivisions}.ply"
    path.write_bytes(trimesh.exchange.ply.export_ply(trimesh.creation.icosphere(subdivisions=subdivisions)))
    return path


@pytest.fixture
def xatlas_off(monkeypatch, tmp_path):
    """The xatlas worker dies of SIGSEGV; its grid fallback is cached in this test's own cache only."""
    import oim.core.unwrap.atlas as atlas

    monkeypatch.setenv("OIM_CACHE_DIR", str(tmp_path / "cache"))

    crash = [sys.executable, "-c", "import os, signal; os.kill(os.getpid(), signal.SIGSEGV)"]
    monkeypatch.setattr(atlas, "_worker_command", lambda *arguments: crash)


def shot_options(path: Path, map_size: int):
    from oim.commands.shot import ShotOptions
    from oim.core.lighting.light import Lighting

    lighting = Lighting(tuple(unit_light_direction(defaults.LIGHT_WORLD)), defaults.LIGHT_COLOUR, defaults.MATERIAL_COLOUR,
                        PassOrder.ADDITIVE_FIRST)
    return ShotOptions(model=str(path), lighting=lighting, size=(200, 200), map_size=map_size, out_dir=path.parent / "shot")


def test_dense_sphere_with_xatlas_off_gets_larger_maps_and_a_right_image(tmp_path, xatlas_off, gl_ctx):
    from oim.commands.shot import run_shot

    metrics = run_shot(shot_options(icosphere_file(tmp_path, 4), 256))
    assert metrics["model"]["uv_source"] == "grid"
    assert metrics["oim"]["map_size"] == 2048  # the smallest whose gaps hold the bake's growth
    assert any("crashed (signal 11)" in note for note in metrics["notes"])
    assert any("map size 2048 instead of 256" in note for note in metrics["notes"])
    oim = metrics["modes"]["oim"]
    assert oim["rmse_lsb"] <= MAX_OIM_RMSE_LSB and oim["max_lsb"] <= MAX_OIM_LSB, oim
    # 5,120 faces are enough for per-vertex lighting to reach 8-bit OIM's estimated RMSE: the label says so.
    assert any("already below 8-bit OIM's RMSE" in note for note in metrics["notes"])


def test_dense_sphere_with_xatlas_timing_out_is_announced_and_right(tmp_path, gl_ctx):
    path = icosphere_file(tmp_path, 4)
    run = subprocess.run([sys.executable, "-m", "oim", "shot", str(path), "--map-size", "256", "--unwrap-timeout", "0.01",
                          "--size", "200x200", "--out-dir", str(tmp_path / "out")],
                         capture_output=True, text=True, env={**os.environ, "PYTHONPATH": str(ROOT / "app")}, timeout=300)
    assert run.returncode == 0, run.stderr
    assert "note: UV atlas: xatlas took longer than 0.01 s" in run.stderr and "map size 2048 instead of 256" in run.stderr
    oim = json.loads((tmp_path / "out" / "metrics.json").read_text())["modes"]["oim"]
    assert oim["rmse_lsb"] <= MAX_OIM_RMSE_LSB and oim["max_lsb"] <= MAX_OIM_LSB, oim


def test_a_sphere_too_dense_for_any_grid_is_refused_with_the_fixes(tmp_path, xatlas_off):
    from oim.commands.shot import run_shot

    path = icosphere_file(tmp_path, 6)  # 81,920 faces: the grid's gaps stay under 3 texels even at 4096
    with pytest.raises(OimError) as refused:
        run_shot(shot_options(path, 1024))
    message = str(refused.value)
    assert str(path) in message and "--map-size" in message and "--simplify" in message and "--unwrap-timeout" in message
    assert "\n" not in message
    assert not (tmp_path / "shot").exists()  # no image at all rather than a broken one
