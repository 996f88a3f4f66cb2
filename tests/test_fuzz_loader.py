"""The loader survives any bytes: hypothesis mutates valid files of every format; size bombs are refused.

A few hundred inputs here; the 10,000-input run is `nice -n 19 .venv/bin/python tests/fuzz_loader.py`.
"""

import os
import random
import signal
import tempfile
from pathlib import Path

import pytest
from bombs import write_bombs
from fuzz_loader import SECONDS_PER_INPUT, check_input, corpus_files, keep_in_corpus, mutate, seed_files
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from oim.core.mesh.declared_sizes import LoadLimits
from oim.core.mesh.model import load_model
from oim.errors import OimError

EXAMPLES = int(os.environ.get("OIM_FUZZ_EXAMPLES", "300"))


class _TimeLimit:
    """SIGALRM after SECONDS_PER_INPUT: a loop in Python (the parsers) cannot run on for ever."""

    def __enter__(self):
        def expire(*_):
            raise TimeoutError(f"the loader took more than {SECONDS_PER_INPUT} s")

        self.previous = signal.signal(signal.SIGALRM, expire)
        signal.alarm(SECONDS_PER_INPUT)

    def __exit__(self, *_):
        signal.alarm(0)
        signal.signal(signal.SIGALRM, self.previous)


@pytest.mark.parametrize("name", sorted(seed_files()))
def test_every_seed_file_loads(tmp_path, name):
    path = tmp_path / name
    path.write_bytes(seed_files()[name])
    assert check_input(path) == "loaded"


@settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(name=st.sampled_from(sorted(seed_files())), rnd=st.randoms(use_true_random=False))
def test_mutated_files_load_or_are_refused_in_one_line(tmp_path, name, rnd: random.Random):
    data = mutate(seed_files()[name], rnd)
    path = tmp_path / f"input{os.path.splitext(name)[1]}"
    path.write_bytes(data)
    try:
        with _TimeLimit():
            check_input(path)
    except BaseException as error:
        # Kept outside the source tree; copied into tests/fuzz_corpus/ it is replayed by every run.
        kept = keep_in_corpus(data, path.suffix, Path(tempfile.gettempdir()) / "oim-fuzz-failures")
        raise AssertionError(f"{error!r}: the input is {kept} (copy it into tests/fuzz_corpus/ to keep it)") from error


@pytest.mark.parametrize("path", corpus_files(), ids=lambda p: p.name)
def test_the_regression_corpus_loads_or_is_refused_in_one_line(tmp_path, path):
    copy = tmp_path / path.name  # read-only checkout or not, the loader gets its own copy
    copy.write_bytes(path.read_bytes())
    with _TimeLimit():
        check_input(copy)


BOMBS = ["PLY of 2^31 vertices", "PLY larger than its file", "GLB of a 6 GB buffer", "glTF texture of 50,000 x 50,000",
         "OBJ over --max-faces 100", "OFF of 3e9 faces", "binary STL over --max-faces 100"]


@pytest.mark.parametrize("bomb", BOMBS)
def test_size_bombs_are_refused_before_memory_is_spent(tmp_path, bomb):
    import resource

    path, option = write_bombs(tmp_path)[bomb]
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    with pytest.raises(OimError) as caught:
        load_model(path, max_faces=100 if "100" in bomb else 4_000_000)
    message = str(caught.value)
    assert option in message and str(path) in message and "\n" not in message, message
    # Peak memory grew by less than 50 MB: nothing of the declared size was allocated.
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before < 50 * 1024


def test_a_huge_texture_is_never_decoded_even_when_the_header_check_is_passed(tmp_path, monkeypatch):
    import resource

    import oim.core.mesh.model as model_module

    path, _ = write_bombs(tmp_path)["glTF texture of 50,000 x 50,000"]
    monkeypatch.setattr(model_module, "check_declared_sizes", lambda *_: None)  # the later lines of defence alone
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    try:
        model = load_model(path)
    except OimError as error:
        assert "--max-texture-size" in str(error)
    else:  # PIL's own decompression-bomb check made trimesh drop the texture
        assert model.base_colour is None
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before < 100 * 1024  # not 7.5 GB of RGB


def test_a_file_over_the_size_limit_is_refused_naming_the_option(tmp_path):
    path = tmp_path / "sphere.obj"
    path.write_bytes(seed_files()["sphere.obj"])
    with pytest.raises(OimError, match=r"more than the limit of 0\.001 MB \(raise it with --max-file-mb\)"):
        load_model(path, limits=LoadLimits(max_file_mb=0.001))
    assert len(load_model(path, limits=LoadLimits(max_file_mb=1)).faces) == 80


@pytest.mark.parametrize("content", [b"", b"\xff\xfe\x00", b"42", b'{"a": 1}', b'[1, null, "kept.ply"]', b"[" * 100_000,
                                     b'"a string"'], ids=["empty", "not UTF-8", "a number", "an object", "mixed", "deep", "string"])
def test_a_damaged_recent_files_list_is_ignored(tmp_path, monkeypatch, content):
    import oim.viewer.jobs as viewer_jobs

    recent = tmp_path / "oim-viewer" / viewer_jobs.RECENT_FILE_NAME
    recent.parent.mkdir()
    recent.write_bytes(content)
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path))
    assert viewer_jobs.read_recent() == (["kept.ply"] if b"kept" in content else [])
