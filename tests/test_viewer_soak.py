"""A long session in short, and the window's faults: tiny and minimised, open while baking, a failing bake.

The 10-minute form: `nice -n 19 xvfb-run -a -s "-screen 0 1600x1000x24" .venv/bin/python tests/viewer_soak.py soak 600`.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from viewer_soak import steady_growth_mb

ROOT = Path(__file__).resolve().parents[1]


def soak_driver(display_name, *args, cache=None, timeout=300):
    env = {**os.environ, "DISPLAY": display_name, "PYTHONPATH": str(ROOT / "app"), **({"OIM_CACHE_DIR": str(cache)} if cache else {})}
    env.pop("WAYLAND_DISPLAY", None)
    run = subprocess.run([sys.executable, str(ROOT / "tests" / "viewer_soak.py"), *map(str, args)], capture_output=True, text=True,
                         timeout=timeout, env=env)
    assert run.returncode == 0, run.stderr[-3000:]
    return json.loads(run.stdout.strip().splitlines()[-1])


# A cycle reopens three models and rebakes twice: keeping any one of them is more than 5 MB a cycle
# (a 256 map set alone is 1.5 MB, the bunny's buffers and caches more). The bound is on the median
# growth a cycle over the five cycles after the first, not on one pair of samples: under a loaded
# machine one cycle's RSS once jumped by 5 % (277 -> 292 MB) and came no further, and a quiet run
# grows 0 to 5 MB a cycle (median 2.4 MB, 299 -> 317 MB over six cycles at 640x360).
LEAK_MB_PER_CYCLE = 5.0
SOAK_CYCLES = 6


def test_the_growth_measure_sees_a_leak_and_not_a_one_off_step():
    def samples(rss):
        return [{"rss_mb": value} for value in rss]

    assert steady_growth_mb(samples([200, 277, 292, 292.5, 292, 293])) < LEAK_MB_PER_CYCLE  # one step: the failure once seen
    assert steady_growth_mb(samples([299, 307, 310.1, 310.1, 311.8, 317.1])) < LEAK_MB_PER_CYCLE  # a quiet run, as measured
    assert steady_growth_mb(samples([200, 277, 283, 289, 295, 301])) > LEAK_MB_PER_CYCLE  # 6 MB every cycle
    assert steady_growth_mb(samples([200, 277, 283, 299, 305, 311])) > LEAK_MB_PER_CYCLE  # a leak with a step in it
    with pytest.raises(ValueError):
        steady_growth_mb(samples([200, 277]))


@pytest.mark.slow
def test_cycles_of_every_setting_and_model_leak_no_gl_object_and_little_memory(display):  # noqa: F811
    result = soak_driver(display, "soak", 0, 0.03, "640x360", SOAK_CYCLES)
    samples = result["samples"]
    assert result["gl_errors"] == [] and len(samples) >= SOAK_CYCLES
    # After the first cycle (warm-up: caches, fonts, programs), the same state holds the same objects.
    assert len({s["gl_objects"] for s in samples[1:]}) == 1, samples
    assert len({s["ui_textures"] for s in samples[1:]}) == 1, samples  # the UI's texture table does not grow
    assert steady_growth_mb(samples) <= LEAK_MB_PER_CYCLE, samples
    assert samples[-1]["model"] == "bunny.ply" and result["last_error_message"] == ""  # the bad file's message went with the next load


@pytest.mark.slow
def test_tiny_window_open_while_baking_and_a_failing_bake_keep_the_viewer_and_its_model(display, tmp_path):  # noqa: F811
    result = soak_driver(display, "faults", cache=tmp_path)  # its own cache: the bunny's 128 maps must need a bake
    assert result["after_resizes"]["gl_error"] == "GL_NO_ERROR" and result["after_resizes"]["error_message"] == ""
    assert result["after_resizes"]["sizes_seen"][0] == [1, 1]
    opened = result["open_while_baking"]
    assert opened["baking_when_opened"] and opened["model"] == "ridged_torus.obj" and opened["maps_size"] == 128
    assert result["maps_are_the_models_own"]  # not the maps of the bake that was running for the bunny
    failed = result["failing_bake"]
    assert "bake failed: simulated failure" in failed["error_message"] and failed["model"] == failed["shown_before"]
    assert failed["maps_size"] == 128 and failed["gl_error"] == "GL_NO_ERROR"  # the previous maps stay
    assert result["after_failing_bake"] == {"maps_size": 64, "error_message": ""}
