"""The GL-free preparation every command shares: load, validate, find or make the UV atlas, timed."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from app.core.atlas import DEFAULT_UNWRAP_TIMEOUT_S, AtlasInfo, prepare_atlas
from app.core.model import DEFAULT_MAX_FACES, Model, load_model
from app.resources import DEFAULT_MODEL, bundled_model


@dataclass(frozen=True)
class PreparedModel:
    model: Model  # with the atlas UVs
    atlas: AtlasInfo
    load_s: float

    @property
    def unwrap_s(self) -> float:
        return self.atlas.seconds


def resolve_model_path(path: str | None) -> Path:
    """The user's path, or the bundled default model when none is given."""
    return Path(path) if path else bundled_model(DEFAULT_MODEL)


def prepare_model(path: str | None, *, max_faces: int = DEFAULT_MAX_FACES,
                  unwrap_timeout_s: float = DEFAULT_UNWRAP_TIMEOUT_S) -> PreparedModel:
    start = time.perf_counter()
    model = load_model(resolve_model_path(path), max_faces=max_faces)
    load_s = time.perf_counter() - start
    model, atlas = prepare_atlas(model, timeout_s=unwrap_timeout_s)
    return PreparedModel(model, atlas, load_s)
