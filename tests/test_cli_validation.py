"""Every numeric option and output path is checked before any work."""

import subprocess
import sys

import pytest
from test_cli import ROOT, oim

from oim.cli import build_parser, main


@pytest.mark.parametrize("args, expected", [
    (["shot", "--intensity", "inf"], "from 0 to 16"),  # looped for ever in _scale_up_passes
    (["shot", "--intensity", "nan"], "from 0 to 16"),
    (["shot", "--intensity", "-1"], "from 0 to 16"),  # rendered black with a perfect score
    (["shot", "--light-colour", "nan,1,1"], "each from 0 to 16"),
    (["shot", "--light", "1,0,0@1,nan,1"], "each from 0 to 16"),
    (["shot", "--light", "nan,0,1"], "finite numbers"),
    (["shot", "--ambient", "nan,0,0"], "each from 0 to 1"),
    (["shot", "--ambient", "0,-0.1,0"], "each from 0 to 1"),
    (["shot", "--material-colour", "1,2,1"], "each from 0 to 1"),
    (["shot", "--simplify", "0"], "at least 4"),  # gave a 4-face model
    (["shot", "--simplify", "-5"], "at least 4"),
    (["bench", "--out-dir", "x", "--simplify", "2"], "at least 4"),
    (["shot", "--yaw", "nan"], "from -3600 to 3600"),
    (["shot", "--pitch", "95"], "from -89 to 89"),
    (["shot", "--max-faces", "0"], "at least 1"),
    (["bake", "--out-dir", "x", "--unwrap-timeout", "-3"], "from 0.01 to 86400"),
    (["view", "--benchmark", "-1"], "at least 0"),
])
def test_a_bad_number_is_refused_where_it_is_parsed_with_its_range(args, expected, capsys):
    with pytest.raises(SystemExit) as exited:
        build_parser().parse_args(args)
    assert exited.value.code == 2
    error, hint = capsys.readouterr().err.strip().splitlines()
    assert error.startswith(f"oim: error: {args[-2]}: ") and expected in error and "np.float64" not in error, error
    assert hint == f"see `oim {args[0]} --help`"


def test_good_numbers_still_parse():
    args = build_parser().parse_args(["shot", "--intensity", "1.5", "--ambient", "0.2,0.2,0.2", "--simplify", "500",
                                      "--light", "1,0,0@2,1,0.5", "--yaw", "-30", "--pitch", "0"])
    assert args.intensity == 1.5 and args.simplify == 500 and args.light == [((1.0, 0.0, 0.0), (2.0, 1.0, 0.5))]


@pytest.mark.parametrize("args, expected", [
    (["shot", "--out", "{tmp}"], "is a folder"),
    (["shot", "--out", "/proc/nope/o.png"], "does not exist"),
    (["shot", "--out", "{tmp}/no/such/dir/x.png"], "does not exist"),  # made the folders silently
    (["shot", "--out-dir", "{file}"], "existing file"),
    (["bake", "--out-dir", "{file}"], "existing file"),
    (["bench", "--out-dir", "{file}"], "existing file"),
    (["shot", "--out-dir", "{file}/below"], "cannot make the folder"),
])
def test_a_bad_output_path_is_one_line_before_any_work(args, expected, tmp_path, capsys):
    existing = tmp_path / "a-file.png"
    existing.write_bytes(b"mine")
    args = [a.format(tmp=tmp_path, file=existing) for a in args]
    assert main(args) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("oim: error: ") and expected in lines[0], lines
    assert existing.read_bytes() == b"mine" and not (tmp_path / "no").exists()


def test_a_failed_bench_leaves_no_empty_output_folder(tmp_path):
    result = oim("bench", tmp_path / "missing.obj", "--out-dir", tmp_path / "made" / "here", "--quick")
    assert result.returncode == 2 and "no such file" in result.stderr and "Traceback" not in result.stderr
    assert not (tmp_path / "made").exists()


def test_a_library_warning_does_not_reach_the_terminal(tmp_path):
    """An infinite coordinate printed numpy's RuntimeWarning (3 lines) before the error."""
    model = tmp_path / "inf.obj"
    model.write_text("v 0 0 0\nv 1 0 0\nv 0 inf 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 1 2 4\n")
    result = oim("shot", model, "--out", tmp_path / "x.png")
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2 and len(lines) == 1 and lines[0].startswith("oim: error: "), result.stderr
    assert "Warning" not in result.stderr and not (tmp_path / "x.png").exists()
    debug = oim("--debug", "shot", model, "--out", tmp_path / "x.png")
    assert "Traceback" in debug.stderr  # --debug still shows everything


def test_python_m_app_runs_the_same_checks():
    result = subprocess.run([sys.executable, "-m", "oim", "shot", "--intensity", "inf"], capture_output=True, text=True,
                            cwd=ROOT, timeout=60)
    assert result.returncode == 2 and "Traceback" not in result.stderr
