"""An on-disk cache of numpy arrays: `.npz` files read without pickle, written atomically.

Used for the UV atlas, the prepared model and the baked maps. A corrupt or foreign entry is
deleted and reported as a miss, so the caller rebuilds it; a read-only cache only costs time.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path
from typing import Callable

import numpy as np


def cache_directory() -> Path:
    """`$OIM_CACHE_DIR`, else `$XDG_CACHE_HOME/oim-viewer`, else `~/.cache/oim-viewer`."""
    if os.environ.get("OIM_CACHE_DIR"):
        return Path(os.environ["OIM_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "oim-viewer"


def entry_path(kind: str, parts: list, cache_dir: Path | None = None) -> Path:
    """The file for this kind of entry and this key (arrays, strings and numbers, hashed in order)."""
    digest = hashlib.sha256()
    for part in parts:
        if isinstance(part, np.ndarray):
            digest.update(str((part.dtype.str, part.shape)).encode())
            digest.update(np.ascontiguousarray(part).tobytes())
        else:
            digest.update(repr(part).encode())
        digest.update(b"\0")
    return (cache_dir or cache_directory()) / f"{kind}-{digest.hexdigest()[:32]}.npz"


def read_entry(path: Path, valid: Callable[[dict[str, np.ndarray]], bool] = lambda entry: True) -> dict[str, np.ndarray] | None:
    """The arrays of an entry, or None when it is missing, unreadable or fails `valid`."""
    if not path.exists():
        return None
    try:
        with np.load(path, allow_pickle=False) as stored:
            entry = {name: stored[name] for name in stored.files}
        if valid(entry):
            return entry
    except Exception:  # a truncated or foreign file can fail in zipfile, numpy or `valid` alike
        pass
    path.unlink(missing_ok=True)
    return None


def write_entry(file: Path, **arrays) -> None:
    try:
        file.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=file.parent, suffix=".tmp", delete=False) as stream:
            np.savez(stream, **arrays)
        os.replace(stream.name, file)  # atomic: a reader never sees half an entry
    except OSError:
        pass
