"""`oim bake`: the six maps as PNG files, an atlas preview and the per-map statistics."""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

from oim.compose import save_png
from oim.core.lighting.passes import MAP_NAMES
from oim.core.mesh.options import DEFAULT_MODEL_OPTIONS, ModelOptions
from oim.core.unwrap.atlas import fallback_notice, map_size_for_atlas
from oim.core.unwrap.checks import chart_statistics
from oim.files import replacing, write_text
from oim.gl.bake import MAP_FORMATS, atlas_preview, bake_oim_maps
from oim.gl.context import create_headless_context
from oim.pipeline import prepare_model

MAP_FILE_NAMES = tuple(name.replace("+", "pos").replace("-", "neg") for name in MAP_NAMES)  # Nxpos.png, ...


def run_bake(model: str | None, out: Path, *, map_size: int, storage: str, size_by_need: bool = False,
             model_options: ModelOptions = DEFAULT_MODEL_OPTIONS, supersample: bool = False,
             status=lambda message: None) -> dict:
    """Bake and write the maps; `status` hears each step (the CLI shows it on a terminal only)."""
    dtype = MAP_FORMATS[storage]
    status("loading and unwrapping")
    prepared = prepare_model(model, model_options)
    by_need = prepared.model if size_by_need and prepared.source is None else None  # high-to-low: the maps hold the original
    map_size, size_note = map_size_for_atlas(prepared.atlas, map_size, prepared.model.path, by_need)
    for note in (fallback_notice(prepared.atlas), size_note):
        if note:
            print(f"note: {note}", file=sys.stderr)
    status(f"baking {map_size}x{map_size}")
    ctx = create_headless_context()
    try:
        start = time.perf_counter()
        maps = bake_oim_maps(ctx, prepared.model, map_size, prepared.atlas.gutter_uv, source=prepared.source,
                             supersample=supersample)
        bake_s = time.perf_counter() - start
    finally:
        ctx.release()
    status("writing maps")
    stored = maps.stored(dtype)
    for name, plane in zip(MAP_FILE_NAMES, stored):
        image = plane[::-1]  # PNG rows go top down; v = 1 is at the top
        if dtype != "f1":  # PNG holds no floats: 16-bit unorm keeps 1/65535 steps
            image = np.round(np.clip(image.astype(np.float64), 0, 1) * 65535).astype(np.uint16)
        save_png(out / f"{name}.png", image)
    if dtype == "f4":
        with replacing(out / "maps.npz") as temporary, temporary.open("wb") as stream:
            np.savez_compressed(stream, **{name: plane for name, plane in zip(MAP_FILE_NAMES, stored)})
    status("writing atlas preview")
    save_png(out / "atlas.png", atlas_preview(maps))
    report = {
        "model": prepared.model.path, "faces": int(len(prepared.model.faces)), "map_size": map_size, "storage": storage,
        "uv_source": prepared.atlas.source, "uv_note": prepared.atlas.note,
        "timings": {"load_s": prepared.load_s, "unwrap_s": prepared.unwrap_s, "bake_s": bake_s},
        "texels_covered": float(maps.covered.mean()),
        "atlas": chart_statistics(prepared.model, map_size).as_json(),
        "source_faces": None if prepared.source is None else int(len(prepared.source.faces)),
        "transfer_misses": maps.notes.get("transfer_misses"),
        "maps": {stat.name: {"max": stat.max_value, "mean": stat.mean_value} for stat in maps.statistics(dtype)},
    }
    write_text(out / "maps.json", json.dumps(report, indent=2) + "\n")
    return report
