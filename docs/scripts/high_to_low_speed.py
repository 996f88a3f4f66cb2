"""Time the high-to-low bake: a 100,000-face source onto a 5,000-face target at 1024 x 1024.

    python docs/scripts/high_to_low_speed.py [RUNS]

Makes the source (an 81,920-face icosphere with fine bumps, subdivided and decimated to exactly
100,000 irregular faces), then per run, with an empty cache: load, decimate, unwrap and bake (cold),
and the same again from the cache (warm). Prints the medians.
"""

import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import trimesh

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))


def make_source(path: Path) -> None:
    sphere = trimesh.creation.icosphere(subdivisions=6)
    v = np.asarray(sphere.vertices)
    radius = 1 + 0.02 * np.sin(40 * v[:, 0]) * np.sin(40 * v[:, 1]) * np.sin(40 * v[:, 2]) + 0.05 * np.sin(7 * v[:, 0] + 3 * v[:, 1])
    mesh = trimesh.Trimesh(v * radius[:, None], sphere.faces, process=False).subdivide()
    mesh = mesh.simplify_quadric_decimation(face_count=100_000)
    path.write_bytes(trimesh.exchange.ply.export_ply(mesh, include_attributes=False))


def main(runs: int) -> None:
    from oim.core.mesh.options import ModelOptions
    from oim.gl.bake import bake_oim_maps
    from oim.gl.context import create_headless_context
    from oim.pipeline import prepare_model

    source = Path(tempfile.mkdtemp()) / "source-100k.ply"
    make_source(source)
    ctx = create_headless_context()
    cold, warm = [], []
    for _ in range(runs):
        os.environ["OIM_CACHE_DIR"] = tempfile.mkdtemp()
        for times in (cold, warm):
            start = time.perf_counter()
            prepared = prepare_model(str(source), ModelOptions(simplify=5000))
            maps = bake_oim_maps(ctx, prepared.model, 1024, prepared.atlas.gutter_uv, source=prepared.source)
            times.append(time.perf_counter() - start)
    print(f"source {len(prepared.source.faces):,} faces -> {len(prepared.model.faces):,}; 1024 x 1024; "
          f"misses {maps.notes.get('transfer_misses')}")
    print(f"cold (load, decimate, unwrap, bake): median {statistics.median(cold):.2f} s over {runs} ({', '.join(f'{t:.2f}' for t in cold)})")
    print(f"from the cache: median {statistics.median(warm):.3f} s ({', '.join(f'{t:.3f}' for t in warm)})")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 5)
