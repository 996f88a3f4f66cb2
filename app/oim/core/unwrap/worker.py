"""Child process that runs xatlas: `python -m oim.core.unwrap.worker MESH.npz ATLAS.npz`.

Kept apart (and importing nothing but numpy and xatlas) so that a segfault in xatlas ends only
this process; `oim.core.unwrap.atlas.unwrap_with_xatlas` reads the exit status.

The request says how to split the work (`piece`, one index per face, and `max_chart_area`, 0 for
no limit; chosen by `oim.core.unwrap.atlas.xatlas_work_split`): each piece is added to the atlas as a
mesh of its own, so xatlas's own task scheduler segments the pieces on all cores and packs the
charts of every piece into one atlas. With `--stdin` it is started before the mesh exists
(app/oim/core/unwrap/prestarted.py) and reads "MESH.npz<TAB>ATLAS.npz" from its standard input, so
Python, numpy and xatlas load while the parent loads the model.
"""

import sys

import numpy as np
import xatlas


def main(request: str, answer: str) -> None:
    with np.load(request, allow_pickle=False) as mesh:
        positions, normals, faces, piece = mesh["positions"], mesh["normals"], mesh["faces"], mesh["piece"]
        atlas = xatlas.Atlas()
        pieces = []
        for index in range(int(piece.max()) + 1):
            chosen = np.flatnonzero(piece == index)
            used, local = np.unique(faces[chosen], return_inverse=True)
            atlas.add_mesh(positions[used], local.reshape(-1, 3).astype(np.uint32), normals[used])
            pieces.append((chosen, used))
        charts = xatlas.ChartOptions()
        charts.max_chart_area = float(mesh["max_chart_area"])
        charts.normal_seam_weight = float(mesh["normal_seam_weight"])  # high: charts end at hard edges
        pack = xatlas.PackOptions()
        pack.resolution = int(mesh["resolution"])
        pack.padding = int(mesh["padding"])
        pack.bilinear = True
        atlas.generate(charts, pack)
    # Reassemble one mesh, faces in their original order, vertex_map into the original vertices.
    vertex_maps, uv_parts, new_faces = [], [], np.empty((len(faces), 3), np.int64)
    offset = 0
    for index, (chosen, used) in enumerate(pieces):
        vertex_map, piece_faces, uvs = atlas[index]
        vertex_maps.append(used[vertex_map])
        uv_parts.append(uvs)
        new_faces[chosen] = piece_faces.astype(np.int64) + offset
        offset += len(vertex_map)
    np.savez(answer, vertex_map=np.concatenate(vertex_maps).astype(np.uint32), faces=new_faces.astype(np.uint32),
             uvs=np.concatenate(uv_parts).astype(np.float32),
             atlas_size=np.array([atlas.width, atlas.height]), chart_count=np.int64(atlas.chart_count),
             atlas_count=np.int64(atlas.atlas_count))


if __name__ == "__main__":
    if sys.argv[1:] == ["--stdin"]:
        line = sys.stdin.readline().rstrip("\n")
        if line:  # nothing: the parent did not need an unwrap after all
            main(*line.split("\t"))
    else:
        main(sys.argv[1], sys.argv[2])
