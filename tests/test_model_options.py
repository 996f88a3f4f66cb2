"""One ModelOptions from the command line to prepare_model and the cache key."""

from dataclasses import replace

import pytest

from oim.cli import model_options
from oim.cli_parser import build_parser
from oim.core.cache_keys import prepared_model_key
from oim.core.mesh.declared_sizes import LoadLimits
from oim.core.mesh.options import ModelOptions


@pytest.mark.parametrize("command", ["shot", "bake", "view"])
def test_the_command_line_builds_one_value_of_every_model_option(command):
    extra = ["--out-dir", "out"] if command == "bake" else []
    args = build_parser().parse_args([command, "--max-faces", "1000", "--max-file-mb", "3", "--max-texture-size", "512",
                                      "--unwrap-timeout", "5", "--simplify", "500", "--crease", "45", *extra])
    options = model_options(args)
    assert options == ModelOptions(max_faces=1000, unwrap_timeout_s=5.0, simplify=500, crease_deg=45.0, max_file_mb=3.0, max_texture_size=512)
    assert options.limits == LoadLimits(1000, 3.0, 512)


def test_what_changes_the_model_is_the_key_and_what_only_refuses_a_file_is_not(tmp_path, monkeypatch):
    monkeypatch.setenv("OIM_CACHE_DIR", str(tmp_path / "cache"))
    model = tmp_path / "m.obj"
    model.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    base = ModelOptions()
    key = prepared_model_key(model, base)
    assert key is not None
    for changed in (replace(base, crease_deg=45.0), replace(base, simplify=100), replace(base, max_faces=10)):
        assert prepared_model_key(model, changed) != key
    for same in (replace(base, unwrap_timeout_s=1.0), replace(base, max_file_mb=1.0), replace(base, max_texture_size=64)):
        assert prepared_model_key(model, same) == key
    assert prepared_model_key(tmp_path / "missing.obj", base) is None


def test_the_key_keeps_its_parts_so_caches_made_before_stay_valid():
    """The entry's name hashes (path, size, mtime, max_faces, simplify, crease as a float, format)."""
    assert ModelOptions(max_faces=7, simplify=None, crease_deg=30).key_parts == (7, None, 30.0)
