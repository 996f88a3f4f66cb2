"""`oim shot A B C --out-dir DIR`: a batch of models in one process and one GL context, each into
its own sub-folder, and summary.md."""

from __future__ import annotations

import time
from collections import Counter
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path

from oim.commands.shot import DrawnShot, ShotOptions, draw_shot, finish_shot
from oim.errors import OimError
from oim.gl.context import create_headless_context


@dataclass(frozen=True)
class BatchEntry:
    """One model of a batch: its sub-folder, and its metrics or the one line that says why it failed."""

    model: str  # as given ("the bundled bunny" for none)
    folder: Path
    seconds: float
    metrics: dict | None = None
    error: str | None = None


def run_batch(models: list[str | None], options: ShotOptions, status=lambda message: None, ctx=None) -> list[BatchEntry]:
    """Shoot each model into its own sub-folder of `options.out_dir`, in this process and one GL
    context (imports and the context are paid once), and write summary.md there. Three threads
    share the work: this one draws model k + 1 while a second measures model k and paints its
    heatmaps, and a third makes the sheets and deflates the pictures of k and k - 1 (numpy and
    ISA-L let go of the GIL; moderngl does not, but glFinish is waited for without it). A model
    that fails gets its error in the summary and the others still run. `ctx`: as for run_shot."""
    entries: list[BatchEntry] = []
    assert options.out_dir is not None  # a batch is written into a folder (the CLI requires --out-dir)
    own_context = ctx is None
    ctx = create_headless_context() if own_context else ctx
    unwritten: list[tuple[int, list]] = []  # (entry index, PNG futures), oldest first

    def failure(name: str, error: BaseException) -> str:
        if isinstance(error, OimError):
            return str(error)
        if isinstance(error, OSError) and error.filename is not None:  # writing failed: a full disk, a permission
            return f"{error.filename2 or error.filename}: {error.strerror}"  # os.replace's second name is the output
        return f"{name}: unexpected {type(error).__name__}: {error}"  # a bug shown for this model; the batch goes on

    def settle(pending) -> None:
        name, folder, start, future = pending
        try:
            metrics, writes = future.result()
        except Exception as error:
            entries.append(BatchEntry(name, folder, time.perf_counter() - start, error=failure(name, error)))
        else:
            entries.append(BatchEntry(name, folder, time.perf_counter() - start, metrics))
            unwritten.append((len(entries) - 1, writes))

    def written(keep: int) -> None:
        """Wait until at most `keep` models' pictures are still to be written (each holds its
        images); a failed write fails its own model."""
        while len(unwritten) > keep:
            index, writes = unwritten.pop(0)
            for done in writes:
                try:
                    done.result()
                except Exception as error:
                    entries[index] = replace(entries[index], metrics=None, error=failure(entries[index].model, error))
                    break

    try:
        with ThreadPoolExecutor(max_workers=1, thread_name_prefix="oim-measure") as measuring, \
                ThreadPoolExecutor(max_workers=1, thread_name_prefix="oim-png") as png:
            pending = None  # the model being measured while the next is drawn
            for number, (model, folder) in enumerate(zip(models, batch_folders(models)), start=1):
                name = model or "the bundled bunny"
                shown = f"model {number} of {len(models)}, {name}"
                start = time.perf_counter()
                shot = replace(options, model=model, out=None, out_dir=options.out_dir / folder)
                drawn: DrawnShot | dict | Exception
                try:
                    drawn = draw_shot(shot, lambda message: status(f"{shown}: {message}"), ctx)
                except Exception as error:
                    drawn = error
                failed_after = time.perf_counter() - start  # not counting the wait for the model before
                if pending is not None:
                    settle(pending)
                    pending = None
                    written(keep=1)
                if isinstance(drawn, Exception):
                    entries.append(BatchEntry(name, options.out_dir / folder, failed_after, error=failure(name, drawn)))
                else:
                    assert isinstance(drawn, DrawnShot)  # a shot with out_dir is measured, not only a picture
                    pending = (name, options.out_dir / folder, start, measuring.submit(finish_shot, drawn, png))
            if pending is not None:
                settle(pending)
            written(keep=0)
    finally:
        if own_context:
            ctx.release()
    options.out_dir.mkdir(parents=True, exist_ok=True)
    (options.out_dir / "summary.md").write_text(batch_summary(entries) + "\n")
    return entries


def batch_folders(models: list[str | None]) -> list[str]:
    """One sub-folder a model, named after its file; a name given twice gets -2, -3, ..."""
    stems = [Path(model).stem if model else "bunny" for model in models]
    seen: Counter = Counter()
    folders = []
    for stem in stems:
        seen[stem] += 1
        folders.append(stem if seen[stem] == 1 else f"{stem}-{seen[stem]}")
    return folders


def batch_summary(entries: list[BatchEntry]) -> str:
    """The batch as one Markdown table: each model's errors against the reference, or its error."""
    lines = ["| model | folder | faces | UVs | OIM passes | per-vertex max / RMSE | OIM max / RMSE | seconds | result |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for entry in entries:
        if entry.metrics is None:
            lines.append(f"| {entry.model} | {entry.folder.name}/ | | | | | | {entry.seconds:.2f} | failed: {entry.error} |")
            continue
        m = entry.metrics
        vertex, oim = m["modes"]["vertex"], m["modes"]["oim"]
        lines.append(f"| {entry.model} | {entry.folder.name}/ | {m['model']['faces']:,} | {m['model']['uv_source']} | "
                     f"{len(m['oim']['passes'])} drawn, {len(m['oim']['skipped'])} skipped | "
                     f"{vertex['max_lsb']:.2f} / {vertex['rmse_lsb']:.2f} | {oim['max_lsb']:.2f} / {oim['rmse_lsb']:.2f} | "
                     f"{entry.seconds:.2f} | ok |")
    failed = sum(entry.metrics is None for entry in entries)
    lines.append("")
    lines.append(f"{len(entries) - failed} of {len(entries)} models shot" + (f", {failed} failed" if failed else "")
                 + "; errors in LSB of 8 bits against the float reference")
    return "\n".join(lines)
