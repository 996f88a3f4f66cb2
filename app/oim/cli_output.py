"""What every `oim` command shares about its output: the checks on output paths before any work, and
progress on stderr only when it is a terminal."""

from __future__ import annotations

import contextlib
import os
import sys
from pathlib import Path

from oim.errors import OimError

# Picture formats a user may ask for by name that shot does not write: refused rather than PNG bytes under their name.
OTHER_IMAGE_SUFFIXES = (".jpg", ".jpeg", ".webp", ".bmp", ".tif", ".tiff", ".tga", ".exr", ".hdr", ".avif", ".heic")


def check_output_file(path: Path) -> None:
    """Before any work: `path` can be written as a file, in a folder that exists (none is made for it),
    under a name whose suffix does not promise another format than the PNG (or GIF) written."""
    if path.suffix.lower() in OTHER_IMAGE_SUFFIXES:
        raise OimError(f"{path}: shot writes PNG (or an animated GIF), not {path.suffix.lstrip('.').upper()}: "
                       f"name it {path.with_suffix('.png')}")
    if path.is_dir():
        raise OimError(f"{path}: is a folder; --out wants a file name such as {path / 'oim-shot.png'}")
    folder = path.parent
    if not folder.is_dir():
        raise OimError(f"{path}: folder {folder} does not exist" if not folder.exists() else f"{path}: {folder} is not a folder")
    if not os.access(folder, os.W_OK):
        raise OimError(f"{path}: folder {folder} is not writable")


@contextlib.contextmanager
def output_folder(path: Path, option: str):
    """Make the output folder before any work (refusing a file or an unwritable place), and remove
    it again when the command fails and the folder was made here and is still empty."""
    if path.exists() and not path.is_dir():
        raise OimError(f"{path}: {option} names an existing file, not a folder")
    made = [parent for parent in [path, *path.parents] if not parent.exists()]
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise OimError(f"{path}: cannot make the folder ({error.strerror})") from None
    if not os.access(path, os.W_OK):
        raise OimError(f"{path}: folder is not writable")
    try:
        yield path
    except BaseException:
        for folder in made:  # innermost first
            with contextlib.suppress(OSError):
                folder.rmdir()  # only when empty: nothing the user had is removed
        raise


# The one rule for every command: stdout carries the results (what was written, the figures, the
# tables, JSON), so it can be piped or redirected; stderr carries progress, notes, warnings and
# errors. Progress is drawn only when stderr is a terminal, so a log or a pipe never holds a bar.


@contextlib.contextmanager
def _spinner(title: str):
    """rich's status line on a terminal; nothing (and no 0.1 s import of rich) elsewhere."""
    if not sys.stderr.isatty():
        yield lambda message: None
        return
    from rich.console import Console

    with Console(stderr=True).status(title) as status:
        yield lambda message: status.update(f"{title}: {message}")


@contextlib.contextmanager
def _progress_bar(title: str, total: int):
    """rich's progress bar on stderr when it is a terminal; a callable that does nothing elsewhere."""
    if not sys.stderr.isatty():
        yield lambda description: None
        return
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn())
    with Progress(*columns, console=Console(stderr=True), transient=True) as progress:
        task = progress.add_task(title, total=total)
        yield lambda description: progress.update(task, advance=1, description=description)


def print_shot_results(metrics: dict, options) -> None:
    """What `oim shot` prints once it is done: notes and the probe on stderr; each mode's errors,
    what was written and the verification on stdout."""
    for note in metrics.get("notes", ()):
        print(f"note: {note}", file=sys.stderr)
    if "probe" in metrics:
        from oim.core.lighting.probe import probe_lines

        print("\n".join(probe_lines(metrics["probe"], options.precision)), file=sys.stderr)
    written = [str(p) for p in ([options.out or Path("oim-shot.png")] if options.out or not options.out_dir else [])]
    if options.passes and written and not written[0].lower().endswith(".gif"):
        out = Path(written[0])
        written.append(str(out.with_name(out.stem + "-passes.png")))
    if options.out_dir:
        written.append(f"{options.out_dir}/")
    for name, values in metrics["modes"].items():  # empty for a plain screenshot
        print(f"{name:>9}: max {values['max_lsb']:6.2f}  RMSE {values['rmse_lsb']:5.2f}  "
              f"p99 {values['p99_lsb']:5.2f} LSB" + ("" if values["frame_ms"] is None else f"  {values['frame_ms']:6.2f} ms"))
        if "against_clamp_first_reference" in values:
            clamped = values["against_clamp_first_reference"]
            print(f"{'':>9}  against a reference clamped at 1 before the texture, as the 8-bit framebuffer is: "
                  f"max {clamped['max_lsb']:.2f}  RMSE {clamped['rmse_lsb']:.2f}")
    if metrics["model"]["uv_note"].startswith("the model's UVs are unusable"):  # the user may wonder why their UVs went
        print(f"note: {metrics['model']['uv_note']}", file=sys.stderr)
    skipped = metrics["oim"]["skipped"]
    print(f"wrote {', '.join(written)}  ({metrics['model']['uv_source']} UVs, "
          f"{len(metrics['oim']['passes'])} OIM {_drawn_as(metrics, len(metrics['oim']['passes']))} drawn, {len(skipped)} skipped)")
    if "verify" in metrics:
        print(f"verify: GPU against the {metrics['oim']['strategy']} CPU model: max {metrics['verify']['max_lsb']:.2f} LSB, "
              f"{100 * metrics['verify']['exact_fraction']:.3f} % of covered pixels exact")


def _drawn_as(metrics: dict, count: int) -> str:
    strategy = metrics["oim"].get("strategy", "blend")
    return ("pass" if count == 1 else "passes") if strategy == "blend" else f"{'draw' if count == 1 else 'draws'} ({strategy})"
