"""The tests write only under their temporary folders: HOME, the XDG folders and the atlas cache
are the sandbox's (tests/conftest.py), for the `oim` subprocesses too, and a viewer or CLI run
given a HOME writes its recent files under XDG_CONFIG_HOME when set and leaves that HOME alone."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

from conftest import _REAL_HOME, SANDBOXED

ROOT = Path(__file__).resolve().parents[1]


def _snapshot(folder: Path) -> dict[str, tuple[int, bytes]]:
    return {str(path.relative_to(folder)): (path.stat().st_mtime_ns, path.read_bytes())
            for path in sorted(folder.rglob("*")) if path.is_file()}


def _fake_home(tmp_path: Path) -> Path:
    """A HOME with a user's File > Open list in it, which no run may touch."""
    home = tmp_path / "home"
    (home / ".config" / "oim-viewer").mkdir(parents=True)
    (home / ".config" / "oim-viewer" / "recent.json").write_text(json.dumps(["/home/user/truck.glb"]))
    return home


def test_the_suite_runs_with_its_own_home_and_no_ambient_display():
    for name in SANDBOXED:
        value = os.environ[name]
        assert value != _REAL_HOME[name] and Path(value).is_dir() and "oim-tests-" in value, (name, value)
    assert "DISPLAY" not in os.environ and "WAYLAND_DISPLAY" not in os.environ
    from oim.core.cache_keys import cache_directory
    from oim.files import config_path

    assert config_path("recent.json").is_relative_to(os.environ["XDG_CONFIG_HOME"])
    assert cache_directory() == Path(os.environ["OIM_CACHE_DIR"])


def test_the_recent_files_follow_the_environment_of_the_moment(tmp_path, monkeypatch):
    """Looked up when written, not at import (when a test module's import would have fixed the user's path)."""
    from oim.viewer.jobs import ModelJobs

    home = _fake_home(tmp_path)
    before = _snapshot(home)
    monkeypatch.setenv("HOME", str(home))
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))
    jobs = ModelJobs.__new__(ModelJobs)  # only its recent list: no window, no worker
    jobs.recent = []
    jobs._remember(str(tmp_path / "model.ply"))
    assert json.loads((tmp_path / "config" / "oim-viewer" / "recent.json").read_text()) == [str(tmp_path / "model.ply")]
    assert _snapshot(home) == before


def test_a_shot_leaves_a_home_it_is_given_untouched(tmp_path):
    home = _fake_home(tmp_path)
    before = _snapshot(home)
    env = {**os.environ, "HOME": str(home), "PYTHONPATH": str(ROOT / "app")}
    run = subprocess.run([sys.executable, "-m", "oim", "shot", str(ROOT / "assets" / "bunny.ply"), "--size", "64x64",
                          "--out", str(tmp_path / "x.png")], capture_output=True, text=True, env=env, timeout=300, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert _snapshot(home) == before


def test_a_viewer_run_remembers_its_model_in_the_sandbox_not_in_home(display, tmp_path):
    home = _fake_home(tmp_path)
    before = _snapshot(home)
    model = tmp_path / "mine.ply"
    shutil.copy(ROOT / "assets" / "bunny.ply", model)
    env = {**os.environ, "HOME": str(home), "XDG_CONFIG_HOME": str(tmp_path / "config"), "DISPLAY": display,
           "PYTHONPATH": str(ROOT / "app")}
    run = subprocess.run([sys.executable, "-m", "oim", "view", str(model), "--benchmark", "2", "--window-size", "640x360"],
                         capture_output=True, text=True, env=env, timeout=300, cwd=tmp_path)
    assert run.returncode == 0, run.stderr[-3000:]
    assert json.loads((tmp_path / "config" / "oim-viewer" / "recent.json").read_text()) == [str(model)]
    assert _snapshot(home) == before
