"""Output files written whole or not at all: a temporary file beside the target, renamed over it.

Ctrl+C (or a crash) while writing leaves the previous file, or none, and no temporary file.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from pathlib import Path


@contextlib.contextmanager
def replacing(path: Path) -> Iterator[Path]:
    """Yields a temporary path to write; on success it becomes `path` (atomically), on any failure it is removed."""
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(f".{path.name}.{os.getpid()}.partial")
    try:
        yield temporary
        os.replace(temporary, path)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise


def write_text(path: Path, text: str) -> None:
    with replacing(path) as temporary:
        temporary.write_text(text)


def config_path(name: str) -> Path:
    """`$XDG_CONFIG_HOME/oim-viewer/NAME`, else `~/.config/oim-viewer/NAME`: looked up each time it is
    used, not once at import, so a changed environment (a test's sandbox HOME) is followed."""
    return Path(os.environ.get("XDG_CONFIG_HOME") or Path.home() / ".config") / "oim-viewer" / name
