"""The GL-free preparation every command shares: load, validate, find or make the UV atlas, timed."""

from __future__ import annotations

import importlib
import threading
import time
from dataclasses import dataclass

import numpy as np

from oim.core.cache import read_entry, write_entry
from oim.core.cache_keys import prepared_model_key
from oim.core.mesh.model import Model, load_model
from oim.core.mesh.options import DEFAULT_MODEL_OPTIONS, ModelOptions
from oim.core.unwrap.atlas import AtlasInfo, prepare_atlas
from oim.errors import OimError
from oim.resources import model_path


@dataclass(frozen=True)
class PreparedModel:
    model: Model  # with the atlas UVs (the low-poly one when simplified)
    atlas: AtlasInfo
    load_s: float
    source: Model | None = None  # the original, when `model` is its simplification: the maps are baked from it
    model_matrix: np.ndarray | None = None  # object to world (the terrain is z-up); None: the identity

    @property
    def unwrap_s(self) -> float:
        return self.atlas.seconds


def prepare_model(path: str | None, options: ModelOptions = DEFAULT_MODEL_OPTIONS) -> PreparedModel:
    """Load and unwrap, or take both from the cache when the file has not changed since.

    The cache is keyed by the file's path, size and modification time, so a second `oim shot` of
    the same file skips trimesh and xatlas altogether, and by the options that change the result
    (ModelOptions.key_parts): the crease angle decides the normals, and with them where the atlas is cut.
    """
    start = time.perf_counter()
    file = model_path(path)
    key = prepared_model_key(file, options)
    cached = read_entry(key, _valid_prepared) if key is not None else None
    if cached is not None:
        return _prepared_from_entry(cached, time.perf_counter() - start)
    from oim.core.unwrap.prestarted import PrestartedUnwrap, take_early

    # The child `oim shot` started first of all, or one started now, while the file loads; ended if not needed.
    worker = take_early() or (PrestartedUnwrap() if file.is_file() else None)
    try:
        model = load_model(file, max_faces=options.max_faces, crease_deg=options.crease_deg, limits=options.limits)
        source = None
        if options.simplify is not None and options.simplify < len(model.faces):
            from oim.core.mesh.transfer import simplify as decimate

            source, model = model, decimate(model, options.simplify)
        load_s = time.perf_counter() - start
        # The bake that follows a cold start needs scipy.ndimage (0.2 s to import): import it
        # while this thread only waits for xatlas's child.
        threading.Thread(target=importlib.import_module, args=("scipy.ndimage",), daemon=True).start()
        model, atlas = prepare_atlas(model, timeout_s=options.unwrap_timeout_s, worker=worker)
    finally:
        if worker is not None:
            worker.cancel()
    if key is not None and atlas.final:
        high: dict[str, np.ndarray | None] = {}
        if source is not None:
            high = {"high_positions": source.positions, "high_normals": source.normals, "high_faces": source.faces}
        if model.base_colour is not None:
            high |= {"base_colour": model.base_colour, "texture_uvs": model.texture_uvs}
        write_entry(key, positions=model.positions, normals=model.normals, faces=model.faces, uvs=model.uvs,
                    source_path=np.str_(model.path), normals_source=np.str_(model.normals_source),
                    removed=np.array([model.degenerate_faces_removed, model.duplicate_faces_removed]),
                    atlas_source=np.str_(atlas.source), atlas_note=np.str_(atlas.note), gutter_uv=np.float64(atlas.gutter_uv),
                    model_notes=np.array(model_notes(PreparedModel(model, atlas, load_s, source)), dtype=np.str_), **high)
    return PreparedModel(model, atlas, load_s, source)


def model_notes(prepared: PreparedModel) -> tuple[str, ...]:
    """What loading repaired in the user's file (the original's, when simplified), one line each."""
    model = prepared.source if prepared.source is not None and prepared.source.notes else prepared.model
    return tuple(model.notes)


SCENES = ("terrain",)


def prepare_scene(name: str) -> PreparedModel:
    """A built-in scene: `terrain`, the original demo's (full-resolution maps over geometry subsampled by 16)."""
    from oim.core.mesh.terrain import Z_UP_TO_Y_UP, terrain_models
    from oim.core.unwrap.atlas import OWN_UV_GUTTER

    if name not in SCENES:
        raise OimError(f"unknown scene '{name}' (there is: {', '.join(SCENES)})")
    start = time.perf_counter()
    high, low = terrain_models()
    atlas = AtlasInfo("model", "the heightfield's own (x, y)", 0.0, False, OWN_UV_GUTTER)
    return PreparedModel(low, atlas, time.perf_counter() - start, high, Z_UP_TO_Y_UP)


def _valid_prepared(entry) -> bool:
    faces, count = entry["faces"], len(entry["positions"])
    return (entry["positions"].shape == entry["normals"].shape == (count, 3) and entry["uvs"].shape == (count, 2)
            and faces.ndim == 2 and faces.shape[1] == 3 and len(faces) > 0 and int(faces.max()) < count)


def _prepared_from_entry(entry, seconds: float) -> PreparedModel:
    degenerate, duplicate = (int(n) for n in entry["removed"])
    model = Model(str(entry["source_path"]), entry["positions"], entry["normals"], entry["faces"], entry["uvs"],
                  str(entry["normals_source"]), degenerate, duplicate, entry.get("base_colour"), entry.get("texture_uvs"),
                  tuple(str(note) for note in entry["model_notes"]) if "model_notes" in entry else ())
    atlas = AtlasInfo(str(entry["atlas_source"]), str(entry["atlas_note"]), 0.0, True, float(entry["gutter_uv"]))
    source = None
    if "high_positions" in entry:
        source = Model(model.path, entry["high_positions"], entry["high_normals"], entry["high_faces"], None, "file")
    return PreparedModel(model, atlas, seconds, source)
