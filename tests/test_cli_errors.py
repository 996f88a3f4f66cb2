"""The command line's manners: one line per mistake, a suggestion for a typo, negative vectors,
`--version`, one prefix, results on stdout, and one meaning per option name."""

import argparse
import subprocess
import sys

import pytest
from test_cli import ROOT, oim

from oim.cli import build_parser, main
from oim.cli_options import unrecognized


def _refused(args, capsys) -> list[str]:
    with pytest.raises(SystemExit) as exited:
        build_parser().parse_args(args)
    assert exited.value.code == 2
    return capsys.readouterr().err.strip().splitlines()


def _commands() -> dict[str, argparse.ArgumentParser]:
    return build_parser().commands()


@pytest.mark.parametrize("command, args", [
    ("shot", ["--size", "banana"]), ("view", ["--map-size", "1000"]), ("bake", ["--out-dir", "x", "--crease", "200"]),
    ("bench", ["--out-dir", "x", "--simplify", "1"]), ("tour", ["--out-dir", "x", "--size", "10"]), ("stress", ["--nope"]),
    ("cache", ["sweep"]),
])
def test_every_command_refuses_a_bad_value_in_one_line_and_one_hint_without_the_usage_block(command, args, capsys):
    lines = _refused([command, *args], capsys)
    assert len(lines) == 2, lines  # not argparse's usage block of 15 lines
    assert lines[0].startswith("oim: error: ") and "usage:" not in lines[0] and f"oim {command}:" not in lines[0]
    assert lines[1] == f"see `oim {command} --help`"


def test_a_range_is_named_in_the_error(capsys):
    error = _refused(["shot", "--intensity", "20"], capsys)[0]
    assert error == "oim: error: --intensity: must be a finite number from 0 to 16, got '20'"


@pytest.mark.parametrize("typo, meant", [("--ligth", "--light"), ("--map-sise", "--map-size"), ("--out-dri", "--out-dir")])
def test_an_unknown_option_gets_the_nearest_known_one(typo, meant, capsys):
    error = _refused(["shot", typo, "1,2,3"], capsys)[0]
    # The value goes with the option it was typed for, not after the suggestion as a stray word.
    assert error == f"oim: error: unrecognized argument {typo} 1,2,3 (did you mean {meant} 1,2,3?)", error


@pytest.mark.parametrize("typo, meant", [("--ligth=-0.6,0.2,0.4@0.8,0.6,0.4", "--light"), ("--sise=320x200", "--size")])
def test_a_mistyped_option_with_its_value_after_an_equals_sign_gets_the_nearest_known_one(typo, meant, capsys):
    """The name is matched without its value: `--ligth=...` is near --light, the whole word is not."""
    assert unrecognized([typo], ["--light", "--size"]) == f"unrecognized argument {typo} (did you mean {meant}?)"
    error = _refused(["shot", typo], capsys)[0]
    assert error == f"oim: error: unrecognized argument {typo} (did you mean {meant}?)", error


def test_a_word_far_from_every_option_gets_no_suggestion():
    assert unrecognized(["--zzzzzz"], ["--light", "--size"]) == "unrecognized argument --zzzzzz"
    assert unrecognized(["a", "--sise"], ["--light", "--size"]) == "unrecognized arguments a --sise (did you mean --size?)"


@pytest.mark.parametrize("args, field, expected", [
    (["shot", "--light", "-1,0,0"], "light", [((-1.0, 0.0, 0.0), None)]),
    (["shot", "--light", "-1,0,0@1,1,1", "--light", "-.5,-2e1,1"], "light", [((-1.0, 0.0, 0.0), (1.0, 1.0, 1.0)), ((-0.5, -20.0, 1.0), None)]),
    (["shot", "--yaw", "-30"], "yaw", -30.0),
    (["shot", "--light=-1,0,0"], "light", [((-1.0, 0.0, 0.0), None)]),  # the README's old advice still works
])
def test_a_vector_with_a_leading_minus_is_a_value_not_an_option(args, field, expected):
    assert getattr(build_parser().parse_args(args), field) == expected


def test_a_negative_vector_out_of_range_is_still_refused(capsys):
    error = _refused(["shot", "--ambient", "-0.1,0,0"], capsys)[0]
    assert error == "oim: error: --ambient: must be 3 finite numbers separated by commas, each from 0 to 1, got '-0.1,0,0'"


@pytest.mark.parametrize("args, expected", [
    (["--max-file-mb", "nan"], "oim: error: --max-file-mb: must be a finite number above 0, got 'nan'"),
    (["--max-file-mb", "-5"], "oim: error: --max-file-mb: must be a finite number above 0, got '-5'"),
    (["--max-file-mb", "0"], "oim: error: --max-file-mb: must be a finite number above 0, got '0'"),
    (["--max-texture-size", "-1"], "oim: error: --max-texture-size: must be an integer at least 1, got '-1'"),
    (["--max-texture-size", "1.5"], "oim: error: --max-texture-size: must be an integer at least 1, got '1.5'"),
    (["--timing-frames", "-1"], "oim: error: --timing-frames: must be an integer at least 0, got '-1'"),
])
def test_the_load_limits_are_validated_as_the_other_numbers(args, expected, capsys):
    assert _refused(["shot", *args], capsys)[0] == expected


def test_good_load_limits_parse():
    args = build_parser().parse_args(["bake", "--out-dir", "x", "--max-file-mb", "0.5", "--max-texture-size", "64"])
    assert args.max_file_mb == 0.5 and args.max_texture_size == 64


def test_version_prints_the_distribution_version():
    from importlib.metadata import version

    run = oim("--version")
    assert run.returncode == 0 and run.stdout.strip() == f"oim {version('oim-viewer')}" and run.stderr == ""


def test_an_explicit_view_of_a_missing_file_does_not_talk_of_commands(tmp_path, capsys):
    assert main(["view", str(tmp_path / "missing.obj")]) == 2
    assert capsys.readouterr().err.strip() == f"oim: error: {tmp_path / 'missing.obj'}: no such file"
    assert main([str(tmp_path / "missing.obj")]) == 2  # `oim FILE`: the word may have been a mistyped command
    assert "(and not a command: view, shot" in capsys.readouterr().err


def test_every_error_has_one_prefix(tmp_path):
    for args in (["shot", "--intensity", "x"], ["shot", str(tmp_path / "missing.obj")], ["bake"], ["--nope"]):
        run = oim(*args, cwd=tmp_path)
        first = run.stderr.splitlines()[0]
        assert run.returncode == 2 and first.startswith("oim: error: ") and not first.startswith("oim: error: oim"), run.stderr
        assert "oim shot: " not in run.stderr and "oim bake: " not in run.stderr and "Traceback" not in run.stderr


@pytest.mark.parametrize("command, old, new, value, field", [
    ("bake", "--out", "--out-dir", "maps", "out_dir"),
    ("bench", "--out", "--out-dir", "res", "out_dir"),
    ("tour", "--out", "--out-dir", "page", "out_dir"),
    ("bake", "--format", "--precision", "16f", "precision"),
    ("view", "--size", "--window-size", "640x480", "window_size"),
])
def test_an_old_spelling_still_works_with_a_note_and_is_not_in_the_help(command, old, new, value, field, capsys):
    rest = [] if command == "view" or old == "--out" else ["--out-dir", "x"]
    old_args = build_parser().parse_args([command, old, value, *rest])
    new_args = build_parser().parse_args([command, new, value, *rest])
    assert getattr(old_args, field) == getattr(new_args, field) and getattr(new_args, field) is not None
    notes = capsys.readouterr().err.strip().splitlines()
    assert notes == [f"oim: note: oim {command} {old} is now {new} (the old spelling still works, for now)"]
    help_text = _commands()[command].format_help()
    assert new in help_text and f"{old} " not in help_text.replace(f"{old}-", "")


def test_one_name_one_meaning_across_commands():
    """--out is a file wherever it is an option, --out-dir a folder, --precision the storage, --size one pane."""
    for name, parser in _commands().items():
        for action in parser._actions:
            if action.help == argparse.SUPPRESS:
                continue
            if "--out" in action.option_strings:
                assert action.metavar in (None, "FILE") and "PNG" in action.help, name
            if "--out-dir" in action.option_strings:
                assert action.metavar == "DIR" and "(required)" in action.help or name == "shot", name
            if "--size" in action.option_strings:
                assert "one pane" in action.help, (name, action.help)
            if "--format" in action.option_strings:
                raise AssertionError(f"oim {name} --format: the storage is --precision")


def test_a_batch_prints_its_table_and_wrote_line_on_stdout(gl_ctx, tmp_path):
    bunny = ROOT / "assets" / "bunny.ply"
    run = oim("shot", bunny, tmp_path / "missing.obj", "--out-dir", tmp_path / "out", "--size", "48x48", "--map-size", "64")
    assert run.returncode == 2
    assert run.stdout.splitlines()[0].startswith("| model |") and run.stdout.splitlines()[-1].startswith(f"wrote {tmp_path / 'out'}/")
    assert "| model |" not in run.stderr and "wrote" not in run.stderr
    assert run.stderr.strip().splitlines() == [f"oim: error: {tmp_path / 'missing.obj'}: no such file"]


def test_passes_names_its_contact_sheet_in_the_wrote_line_on_stdout(gl_ctx, tmp_path):
    run = oim("shot", "--passes", "--mode", "oim", "--size", "48x48", "--map-size", "64", "--out", tmp_path / "a.png")
    assert run.returncode == 0 and run.stderr == "", run.stderr
    assert f"wrote {tmp_path / 'a.png'}, {tmp_path / 'a-passes.png'}" in run.stdout and (tmp_path / "a-passes.png").is_file()


def test_python_m_app_version_is_the_same_command():
    run = subprocess.run([sys.executable, "-m", "oim", "--version"], capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert run.returncode == 0 and run.stdout.startswith("oim ")


@pytest.fixture
def progress_messages(monkeypatch):
    """What the terminal's status line would show, recorded instead of drawn."""
    import contextlib

    import oim.cli

    heard = []

    @contextlib.contextmanager
    def recorder(title):
        yield lambda message: heard.append(message)

    monkeypatch.setattr(oim.cli, "_spinner", recorder)
    return heard


def test_a_batch_and_a_sweep_say_how_far_they_are(gl_ctx, tmp_path, progress_messages, capsys):
    bunny = str(ROOT / "assets" / "bunny.ply")
    assert main(["shot", bunny, bunny, "--out-dir", str(tmp_path / "b"), "--size", "48x48", "--map-size", "64"]) == 0
    assert any(m.startswith("model 1 of 2, ") for m in progress_messages) and any(m.startswith("model 2 of 2, ") for m in progress_messages)
    progress_messages.clear()
    assert main(["shot", "--sweep", "3", "--size", "48x48", "--map-size", "64", "--out", str(tmp_path / "s.gif")]) == 0
    assert [m for m in progress_messages if m.startswith("sweep")] == [f"sweep: frame {k} of 3" for k in (1, 2, 3)]


def test_a_mistyped_command_is_blamed_not_the_model(tmp_path, capsys):
    """`oim shto model.glb`: the command is wrong, not the model (which need not exist yet)."""
    with pytest.raises(SystemExit) as exited:
        main(["shto", str(tmp_path / "model.glb")])
    assert exited.value.code == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert lines == ["oim: error: shto: not a command (did you mean `oim shot`?)", "see `oim --help`"], lines
    (tmp_path / "shto").write_text("v 0 0 0\n")  # a file of that name is a model after all: not a typo
    assert "not a command" not in _mistyped_or_none(tmp_path / "shto")


def _mistyped_or_none(path) -> str:
    from oim.cli import _mistyped_command

    return _mistyped_command([str(path)]) or ""


@pytest.mark.parametrize("suffix", [".jpg", ".JPEG", ".webp", ".tif"])
def test_a_picture_suffix_shot_does_not_write_is_refused_before_any_work(tmp_path, suffix, capsys):
    out = tmp_path / f"x{suffix}"
    assert main(["shot", "--out", str(out)]) == 2
    error = capsys.readouterr().err.strip()
    assert error == (f"oim: error: {out}: shot writes PNG (or an animated GIF), not {suffix.lstrip('.').upper()}: "
                     f"name it {out.with_suffix('.png')}"), error
    assert not out.exists()  # no PNG bytes under a JPEG name


def test_the_help_says_what_the_tour_page_is_and_what_out_dir_writes(capsys):
    with pytest.raises(SystemExit):
        build_parser().parse_args(["--help"])
    top = " ".join(capsys.readouterr().out.split())
    assert "static page" not in top and "live WebGL2 canvas" in top
    with pytest.raises(SystemExit):
        build_parser().parse_args(["shot", "--help"])
    shot = " ".join(capsys.readouterr().out.split())
    out_dir = shot[shot.index("--out-dir OUT_DIR"):]
    for name in ("vertex.png", "oim.png", "reference.png", "heatmap.png", "heatmap_vertex.png", "mask.png", "all.png",
                 "metrics.json", "passes.png"):
        assert name in out_dir, name
