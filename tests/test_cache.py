"""The on-disk cache: bounded by least-recent use, survives damage, shared by concurrent processes."""

import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from oim.core import cache
from oim.core.cache import CACHE_FORMAT, FORMAT_KEY, cached_files, clear_cache, enforce_limit, entry_path, finish_writes, read_entry, write_entry

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(autouse=True)
def _fresh_notes(monkeypatch):
    monkeypatch.setattr(cache, "_said", set())  # each test sees its own one-line notes


def _entry(folder: Path, name: str, kilobytes: int = 100, last_used: float | None = None) -> Path:
    path = entry_path("atlas", [name], folder)
    write_entry(path, data=np.full(kilobytes * 1024, 7, np.uint8))
    if last_used is not None:
        os.utime(path, (last_used, last_used))
    return path


def test_least_recently_used_entries_go_first_when_the_limit_is_passed(tmp_path, monkeypatch):
    now = time.time()
    a, b, c = (_entry(tmp_path, name, last_used=now - age) for name, age in (("a", 300), ("b", 200), ("c", 100)))
    assert read_entry(a) is not None  # a hit makes `a` the most recently used
    monkeypatch.setenv("OIM_CACHE_MAX_MB", "0.35")  # room for three of the four 100 kB entries
    d = _entry(tmp_path, "d")
    assert not b.exists() and a.exists() and c.exists() and d.exists()
    assert sum(f.stat().st_size for f in tmp_path.iterdir()) <= 0.35 * 2**20


def test_an_entry_larger_than_the_limit_is_the_only_one_kept(tmp_path, monkeypatch):
    old = _entry(tmp_path, "old", 10)
    monkeypatch.setenv("OIM_CACHE_MAX_MB", "0.05")
    big = _entry(tmp_path, "big", 200)
    assert big.exists() and not old.exists()


def test_a_bad_limit_is_said_once_and_the_default_used(monkeypatch, capsys):
    monkeypatch.setenv("OIM_CACHE_MAX_MB", "lots")
    assert cache.cache_limit_bytes() == cache.DEFAULT_MAX_MB * 2**20
    assert cache.cache_limit_bytes() == cache.DEFAULT_MAX_MB * 2**20
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "OIM_CACHE_MAX_MB" in lines[0]


def _other_version(path: Path) -> None:
    np.savez(path, data=np.zeros(10), **{FORMAT_KEY: np.int64(CACHE_FORMAT + 1)})


def _no_version(path: Path) -> None:
    with path.open("wb") as stream:  # as written before the format was stored
        np.savez(stream, data=np.zeros(10))


def _flip_a_data_byte(path: Path) -> None:
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF  # inside the array's bytes: only the zip CRC can tell
    path.write_bytes(bytes(data))


@pytest.mark.parametrize("damage, expected", [
    (lambda p: p.write_bytes(p.read_bytes()[: p.stat().st_size // 2]), "damaged"),
    (lambda p: p.write_bytes(b""), "empty file"),
    (_flip_a_data_byte, "damaged"),
    (lambda p: p.write_bytes(os.urandom(5000)), "damaged"),
    (_other_version, "another version"),
    (_no_version, "another version"),
], ids=["truncated", "zero bytes", "a flipped byte", "random bytes", "another version", "no version"])
def test_a_damaged_entry_is_a_miss_deleted_and_said_in_one_line(tmp_path, capsys, damage, expected):
    path = _entry(tmp_path, "x")
    assert read_entry(path) is not None
    damage(path)
    assert read_entry(path) is None
    assert not path.exists()  # deleted, so the caller's recomputed entry replaces it
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and expected in lines[0] and path.name in lines[0], lines
    _entry(tmp_path, "x")
    assert read_entry(path)["data"].sum() == 7 * 100 * 1024


def test_an_entry_that_fails_its_check_is_a_miss(tmp_path, capsys):
    path = _entry(tmp_path, "x")
    assert read_entry(path, lambda e: e["missing_name"].shape == ()) is None and not path.exists()
    assert "do not fit" in capsys.readouterr().err


def test_temporary_files_of_killed_processes_are_removed_after_an_hour(tmp_path):
    stale, fresh = tmp_path / "atlas-x.abc.tmp", tmp_path / "atlas-y.def.tmp"
    for leftover in (stale, fresh):
        leftover.write_bytes(b"half an entry")
    os.utime(stale, (time.time() - 3700,) * 2)
    _entry(tmp_path, "z")  # every write tidies up
    assert not stale.exists() and fresh.exists()  # a fresh one may be another process's write in progress


def test_a_cache_folder_that_cannot_be_written_costs_one_line_and_no_error(tmp_path, capsys):
    blocked = tmp_path / "a-file"
    blocked.write_text("not a folder")
    for name in ("a", "b"):
        write_entry(entry_path("atlas", [name], blocked / "cache"), data=np.zeros(3))
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "cannot write the cache" in lines[0] and "OIM_CACHE_DIR" in lines[0]


def test_clear_removes_entries_and_temporary_files_only(tmp_path):
    _entry(tmp_path, "a")
    (tmp_path / "atlas-q.1.tmp").write_bytes(b"x")
    (tmp_path / "notes.txt").write_text("the user's own file")
    assert clear_cache(tmp_path)[0] == 2
    assert [p.name for p in tmp_path.iterdir()] == ["notes.txt"]


def test_enforce_limit_with_nothing_to_do_frees_nothing(tmp_path):
    _entry(tmp_path, "a")
    assert enforce_limit(tmp_path, limit_bytes=2**30) == 0 and len(cached_files(tmp_path)) == 1


def _oim(*args, env):
    return subprocess.run([sys.executable, "-m", "oim", *map(str, args)], capture_output=True, text=True, timeout=300,
                          env={**os.environ, "PYTHONPATH": str(ROOT / "app"), **env})


def test_oim_cache_shows_where_how_big_and_what_and_clear_empties_it(tmp_path):
    _entry(tmp_path, "a")
    _entry(tmp_path, "b")
    write_entry(entry_path("bake", ["c"], tmp_path), data=np.zeros(10))
    shown = _oim("cache", env={"OIM_CACHE_DIR": str(tmp_path), "OIM_CACHE_MAX_MB": "300"})
    assert shown.returncode == 0 and shown.stderr == ""
    assert str(tmp_path) in shown.stdout and "limit 300 MB" in shown.stdout
    lines = {line.split()[0]: line.split()[1] for line in shown.stdout.splitlines()[2:]}
    assert lines == {"atlas": "2", "bake": "1"}
    cleared = _oim("cache", "clear", env={"OIM_CACHE_DIR": str(tmp_path)})
    assert cleared.returncode == 0 and "3 files" in cleared.stdout and not list(tmp_path.iterdir())


def test_damaged_bake_entries_are_recomputed_to_the_same_maps(gl_ctx, tmp_path, monkeypatch, capsys):
    from scenes import uv_sphere

    from oim.core.unwrap.atlas import OWN_UV_GUTTER
    from oim.gl.bake import bake_oim_maps

    monkeypatch.setenv("OIM_CACHE_DIR", str(tmp_path))
    model, gutter = uv_sphere(16, 8), OWN_UV_GUTTER
    fresh = bake_oim_maps(gl_ctx, model, 64, gutter).stored("f1")
    finish_writes()  # the bake stores its entries on a background thread
    assert len(list(tmp_path.glob("bake-*.npz"))) == 2
    for file in tmp_path.glob("bake-*.npz"):
        _flip_a_data_byte(file)
    again = bake_oim_maps(gl_ctx, model, 64, gutter)
    assert np.array_equal(again.stored("f1"), fresh) and np.array_equal(again.normals.shape, (64, 64, 3))
    assert "recomputing" in capsys.readouterr().err


def test_several_shots_on_an_empty_cache_all_succeed_and_leave_one_valid_entry_each(gl_ctx, tmp_path):
    import trimesh

    model = tmp_path / "capsule.ply"
    model.write_bytes(trimesh.creation.capsule(height=1.0, radius=0.5, count=(16, 16)).export(file_type="ply"))
    env = {**os.environ, "PYTHONPATH": str(ROOT / "app"), "OIM_CACHE_DIR": str(tmp_path / "cache")}
    runs = [subprocess.Popen([sys.executable, "-m", "oim", "shot", str(model), "--mode", "oim", "--size", "64x64", "--map-size", "64",
                              "--out", str(tmp_path / f"{k}.png")], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            for k in range(4)]
    outcomes = [(run.wait(timeout=300), run.stderr.read()) for run in runs]
    assert all(code == 0 for code, _ in outcomes), outcomes
    kinds = sorted(f.kind for f in cached_files(tmp_path / "cache"))
    assert kinds == ["atlas", "bake", "bake-normals", "model"]  # one of each, no temporary file
    assert all(read_entry(f.path) is not None for f in cached_files(tmp_path / "cache"))
    images = [(tmp_path / f"{k}.png").read_bytes() for k in range(4)]
    assert all(image == images[0] for image in images)


def test_a_damaged_normals_entry_beside_good_8_bit_maps_is_baked_again_when_the_normals_are_wanted(gl_ctx, tmp_path, monkeypatch, capsys):
    """The 8-bit maps are read at once and the normals only when a float precision asks: a damaged
    normals entry found then is baked again (it used to raise), and the entry is repaired."""
    from scenes import uv_sphere

    from oim.core.unwrap.atlas import OWN_UV_GUTTER
    from oim.gl.bake import bake_oim_maps

    monkeypatch.setenv("OIM_CACHE_DIR", str(tmp_path))
    model = uv_sphere(16, 8)
    fresh = bake_oim_maps(gl_ctx, model, 64, OWN_UV_GUTTER)
    expected = fresh.normals.copy()
    finish_writes()
    (normals_file,) = tmp_path.glob("bake-normals-*.npz")
    _flip_a_data_byte(normals_file)
    again = bake_oim_maps(gl_ctx, model, 64, OWN_UV_GUTTER)
    assert np.array_equal(again.stored("f4"), fresh.stored("f4")) and np.array_equal(again.normals, expected)
    assert "damaged" in capsys.readouterr().err
    finish_writes()
    assert read_entry(normals_file) is not None  # written again
