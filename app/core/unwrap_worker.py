"""Child process that runs xatlas: `python -m app.core.unwrap_worker MESH.npz ATLAS.npz`.

Kept apart (and importing nothing but numpy and xatlas) so that a segfault in xatlas ends only
this process; `app.core.atlas.unwrap_with_xatlas` reads the exit status.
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
        charts = xatlas.ChartOptions()
        charts.normal_seam_weight = float(mesh["normal_seam_weight"])
        atlas.generate(charts, pack)
    vertex_map, faces, uvs = atlas[0]
    np.savez(answer, vertex_map=vertex_map.astype(np.uint32), faces=faces.astype(np.uint32), uvs=uvs.astype(np.float32))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
