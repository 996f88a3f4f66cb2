"""Child process that runs xatlas: `python -m app.core.unwrap_worker MESH.npz ATLAS.npz`.

Kept apart (and importing nothing but numpy and xatlas) so that a segfault in xatlas ends only
this process; `app.core.atlas.unwrap_with_xatlas` reads the exit status. With `--stdin` it is
started before the mesh exists (app/core/prestarted_unwrap.py) and reads "MESH.npz<TAB>ATLAS.npz"
from its standard input, so Python, numpy and xatlas load while the parent loads the model.
"""

import sys

import numpy as np
import xatlas


def main(request: str, answer: str) -> None:
    with np.load(request, allow_pickle=False) as mesh:
        atlas = xatlas.Atlas()
        atlas.add_mesh(mesh["positions"], mesh["faces"], mesh["normals"])
        pack = xatlas.PackOptions()
        pack.resolution = int(mesh["resolution"])
        pack.padding = int(mesh["padding"])
        pack.bilinear = True
        atlas.generate(xatlas.ChartOptions(), pack)
    vertex_map, faces, uvs = atlas[0]
    np.savez(answer, vertex_map=vertex_map.astype(np.uint32), faces=faces.astype(np.uint32), uvs=uvs.astype(np.float32))


if __name__ == "__main__":
    if sys.argv[1:] == ["--stdin"]:
        line = sys.stdin.readline().rstrip("\n")
        if line:  # nothing: the parent did not need an unwrap after all
            main(*line.split("\t"))
    else:
        main(sys.argv[1], sys.argv[2])
