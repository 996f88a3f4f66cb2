"""The interpolation study of docs/BENCHMARKS.md (issue 25): a point light passed per vertex, on the coarse
sphere and on a flat quad of two triangles. Run from the repository root: PYTHONPATH=app python docs/scripts/issue25_local_lights.py"""

import numpy as np

from oim.core.lighting.local_lights import interpolation_study
from oim.pipeline import prepare_model
from oim.resources import bundled_model

m = prepare_model(str(bundled_model("coarse_sphere.obj"))).model
d = np.array([0.3, 0.5, 0.8])
d /= np.linalg.norm(d)
print("sphere", len(m.faces), "faces; light at distance r (radius 1)")
for r in (1.1, 1.25, 1.5, 2, 3, 5, 10, 100):
    s = interpolation_study(m.positions, m.normals, m.faces, d * r)
    print(f"| {r} | {s.per_vertex_max:.1f} / {s.per_vertex_rmse:.2f} | {s.oim_max:.1f} / {s.oim_rmse:.2f} "
          f"| {s.normalised_max:.1f} / {s.normalised_rmse:.2f} |")
# a flat quad 2 x 2, two triangles, light above its centre at height h
pos = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float)
nor = np.tile([0, 0, 1.0], (4, 1))
faces = np.array([[0, 1, 2], [0, 2, 3]])
print("quad")
for h in (0.1, 0.25, 0.5, 1, 2, 5):
    s = interpolation_study(pos, nor, faces, (0, 0, h), samples=60)
    print(f"| {h} | {s.per_vertex_max:.1f} / {s.per_vertex_rmse:.2f} | {s.oim_max:.1f} / {s.oim_rmse:.2f} "
          f"| {s.normalised_max:.1f} / {s.normalised_rmse:.2f} |")
