"""Convert the npm package `bunny` (Stanford bunny, 1,839 vertices, 3,674 triangles) to bunny.ply.

Usage:  npm pack bunny && tar xzf bunny-*.tgz && python assets/make_bunny.py package/index.js
        python assets/make_bunny.py assets/bunny.ply   (rewrite the bundled file, normals included)

`index.js` holds two JavaScript assignments, `exports.positions=[[x,y,z],...]` and
`exports.cells=[[i,j,k],...]`; both right-hand sides are valid JSON.
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path
from typing import Any

import numpy as np
import trimesh


def read_npm_bunny(index_js: Path) -> tuple[np.ndarray, np.ndarray]:
    text = index_js.read_text()
    arrays = dict(re.findall(r"exports\.(\w+)=(\[.*?\]\])", text, flags=re.S))
    positions = np.asarray(json.loads(arrays["positions"]), dtype=np.float32)
    cells = np.asarray(json.loads(arrays["cells"]), dtype=np.int64)
    return positions, cells


def write_bunny_ply(positions: np.ndarray, cells: np.ndarray, out: Path) -> None:
    """Binary PLY with smooth vertex normals: a scanned surface has no hard edges, so the normals
    travel with it and the loader's crease-angle split (meant for CAD parts) leaves it smooth."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from oim.core.mesh.model import angle_weighted_normals

    normals = angle_weighted_normals(positions.astype(np.float64), cells).astype(np.float32)
    mesh = trimesh.Trimesh(positions, cells, vertex_normals=normals, process=False)
    out.write_bytes(trimesh.exchange.ply.export_ply(mesh, encoding="binary", vertex_normal=True, include_attributes=False))
    print(f"{out}: {len(positions)} vertices, {len(cells)} triangles, smooth normals")


def main() -> None:
    source = Path(sys.argv[1])
    if source.suffix == ".ply":  # the bundled file itself: same positions and faces, normals (re)made
        mesh: Any = trimesh.load(source, process=False)  # a trimesh.Trimesh
        positions, cells = np.asarray(mesh.vertices, np.float32), np.asarray(mesh.faces, np.int64)
    else:
        positions, cells = read_npm_bunny(source)
    write_bunny_ply(positions, cells, Path(__file__).with_name("bunny.ply"))


if __name__ == "__main__":
    main()
