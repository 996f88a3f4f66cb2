"""The banding table of docs/precision.md (issue 25): the coarse sphere's highlight per n, per-vertex and OIM
against the per-pixel reference, 400 x 400. Run from the repository root: PYTHONPATH=app python docs/scripts/issue25_specular_table.py"""

from oim.core.camera import OrbitCamera
from oim.core.lighting.light import Lighting
from oim.core.lighting.precision import PRECISIONS
from oim.core.lighting.specular import Specular, precision_bound_lsb
from oim.core.metrics import error_metrics
from oim.gl.bake import bake_oim_maps
from oim.gl.context import create_headless_context
from oim.gl.modes import ModeName
from oim.gl.scene import SceneRenderer
from oim.pipeline import prepare_model
from oim.resources import bundled_model

ctx = create_headless_context()
p = prepare_model(str(bundled_model("coarse_sphere.obj")))
maps = bake_oim_maps(ctx, p.model, 1024, p.atlas.gutter_uv)
print("| n | per-vertex max / RMSE | 8bit blend | 8bit shader | 16f blend | 32f blend | peak band 8bit (LSB) | 8bit bound |")
for n in (1, 2, 4, 8, 16, 32, 64, 128):
    row = []
    for prec, strat in (("8bit", "blend"), ("8bit", "shader"), ("16f", "blend"), ("32f", "blend")):
        scene = SceneRenderer(ctx, p.model, maps, PRECISIONS[prec], "bilinear", (400, 400))
        frame = scene.frame(OrbitCamera(), Lighting((0.3, 0.5, 0.8), material=(0.9, 0.85, 0.75), strategy=strat, specular=Specular((0.5,) * 3, n)))
        ref, mask = scene.reference_float(frame)
        o = error_metrics(scene.image(ModeName.OIM, frame), ref, mask)
        if not row:
            v = error_metrics(scene.image(ModeName.VERTEX, frame), ref, mask)
            row.append(f"{v.max_lsb:.1f} / {v.rmse_lsb:.2f}")
        scene.release()
        row.append(f"{o.max_lsb:.1f} / {o.rmse_lsb:.2f}")
    band = 0.5 * 255 * (1 - (254 / 255) ** n)
    print(f"| {n} | " + " | ".join(row) + f" | {band:.1f} | {precision_bound_lsb('8bit', n, 0.5):.0f} |")
