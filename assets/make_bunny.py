"""Convert the npm package `bunny` (Stanford bunny, 1,839 vertices, 3,674 triangles) to bunny.ply.

Usage:  npm pack bunny && tar xzf bunny-*.tgz && python assets/make_bunny.py package/index.js

`index.js` holds two JavaScript assignments, `exports.positions=[[x,y,z],...]` and
`exports.cells=[[i,j,k],...]`; both right-hand sides are valid JSON.
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import numpy as np
import trimesh


def read_npm_bunny(index_js: Path) -> tuple[np.ndarray, np.ndarray]:
    text = index_js.read_text()
    arrays = dict(re.findall(r"exports\.(\w+)=(\[.*?\]\])", text, flags=re.S))
    positions = np.asarray(json.loads(arrays["positions"]), dtype=np.float32)
    cells = np.asarray(json.loads(arrays["cells"]), dtype=np.int64)
    return positions, cells


def main() -> None:
    source = Path(sys.argv[1])
    positions, cells = read_npm_bunny(source)
    mesh = trimesh.Trimesh(positions, cells, process=False)
    out = Path(__file__).with_name("bunny.ply")
    out.write_bytes(trimesh.exchange.ply.export_ply(mesh, encoding="binary", include_attributes=False))
    print(f"{out}: {len(positions)} vertices, {len(cells)} triangles")


if __name__ == "__main__":
    main()
