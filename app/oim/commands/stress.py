"""`oim stress`: numerical stability of every precision model, light and geometry we can think of.

Each case checks invariants and reports its worst error; the command exits 1 when one fails.

- Light cases run the CPU emulator on many unit normals (GL-free), against the exact
  max(0, L.N) Cl Cd + Ca Cd clamped to [0, 1], within the bound of each precision model
  (docs/precision.md).
- Geometry cases run the GPU: no NaN or infinity in any mode; OIM within the arithmetic bound of
  maps-dot (the same maps, lit in one float pass); per-vertex at the vertices equal to N.L computed on the CPU.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from oim.core.lighting.emulate import emulate_oim, texels_from_normals
from oim.core.lighting.light import unit_light_direction
from oim.core.lighting.passes import plan_passes
from oim.core.lighting.precision import PRECISIONS, arithmetic_bound_lsb
from oim.defaults import PRECISION_NAMES
from oim.errors import OimError


@dataclass
class CaseResult:
    group: str
    name: str
    worst_lsb: dict[str, float] = field(default_factory=dict)  # precision -> worst error
    bound_lsb: dict[str, float] = field(default_factory=dict)
    failures: list[str] = field(default_factory=list)
    note: str = ""

    @property
    def passed(self) -> bool:
        return not self.failures


def unit_normals(count: int, seed: int = 11) -> np.ndarray:
    """Random unit normals plus the six axes and the eight octant diagonals."""
    rng = np.random.default_rng(seed)
    random = rng.normal(size=(count, 3))
    fixed = np.concatenate([np.eye(3), -np.eye(3), np.array(np.meshgrid(*[[-1, 1]] * 3)).reshape(3, -1).T / math.sqrt(3)])
    normals = np.concatenate([random, fixed])
    return normals / np.linalg.norm(normals, axis=1, keepdims=True)


def light_cases(quick: bool) -> list[tuple[str, str, np.ndarray]]:
    rng = np.random.default_rng(5)
    random = rng.normal(size=(1000 if quick else 10_000, 3))
    octants = np.array(np.meshgrid(*[[-1, 1]] * 3)).reshape(3, -1).T
    tiny = np.array([[1, 1e-8, 0], [1e-8, -1, 1e-8], [-1e-8, 1e-8, 1], [1, -1e-8, -1e-8]])
    cases = [("random on the sphere", f"{len(random):,} random directions", random),
             ("every octant", "(+-1, +-1, +-1)", octants.astype(float)),
             ("exactly on each axis", "+-x, +-y, +-z", np.concatenate([np.eye(3), -np.eye(3)])),
             ("1e-8 next to 1", "components of 1e-8 beside 1", tiny),
             ("not normalised", "(3, 4, 0), (0, 0, 1e-5), (1e6, 2e6, -3e6): normalised first", np.array([[3, 4, 0], [0, 0, 1e-5], [1e6, 2e6, -3e6]]))]
    return cases


def run_light_cases(quick: bool) -> list[CaseResult]:
    normals = unit_normals(300 if quick else 2000)
    results = []
    colour = np.array([1.0, 1.0, 1.0])
    for name, note, lights in light_cases(quick):
        result = CaseResult("light", name, note=note)
        for light in lights:
            _check_light(result, unit_light_direction(light), normals, colour, colour)
        results.append(result)

    for intensity in (1.5, 2.0, 4.0):
        result = CaseResult("intensity", f"light colour {intensity:g}", note="8bit scales the passes down and the framebuffer back up")
        for light in np.random.default_rng(int(intensity * 10)).normal(size=(60 if quick else 400, 3)):
            _check_light(result, unit_light_direction(light), normals, colour * intensity, colour)
        results.append(result)

    result = CaseResult("ambient", "ambient 0.25 after the subtractive passes", note="unlit side keeps Ca Cd")
    for light in np.random.default_rng(3).normal(size=(60 if quick else 400, 3)):
        _check_light(result, unit_light_direction(light), normals, colour, colour, ambient=np.full(3, 0.25))
    results.append(result)

    result = CaseResult("ambient", "ambient 0.3 and the base-colour texture",
                        note="8bit against a reference clamped at 1 before the texture, as its framebuffer is; "
                             "float targets against the exact one")
    cost = max(_check_texture_and_ambient(result, unit_light_direction(light), normals, ambient=0.3)
               for light in np.random.default_rng(4).normal(size=(40 if quick else 300, 3)))
    result.note += f" (8bit against the exact product: up to {cost:.1f} LSB)"
    results.append(result)

    results += run_specular_cases(quick)

    result = CaseResult("light", "zero length, NaN, infinity", note="must be refused with a clear error")
    for bad in ((0, 0, 0), (math.nan, 0, 1), (0, math.inf, 0)):
        try:
            unit_light_direction(bad)
            result.failures.append(f"{bad} was accepted")
        except OimError as error:
            if "\n" in str(error) or not str(error):
                result.failures.append(f"{bad}: unclear message {error!r}")
    results.append(result)
    return results


def _check_light(result: CaseResult, light, normals, light_colour, material, ambient=(0.0, 0.0, 0.0)) -> None:
    exact = np.clip(np.maximum(normals @ light, 0.0)[:, None] * light_colour * material + ambient * material, 0.0, 1.0)
    for name in PRECISION_NAMES:
        precision = PRECISIONS[name]
        plan = plan_passes(light, light_colour, material, ambient=ambient, target_clamps=precision.target.clamps)
        texels = texels_from_normals(normals, precision.map_dtype).reshape(6, -1)
        with np.errstate(all="ignore"):
            image = emulate_oim(plan, texels, precision)
        if not np.isfinite(image).all():
            result.failures.append(f"{name}: NaN or infinity for L={light}")
            continue
        error = float(np.abs(image - exact).max() * 255)
        bound = arithmetic_bound_lsb(name, plan)
        result.worst_lsb[name] = max(result.worst_lsb.get(name, 0.0), error)
        result.bound_lsb[name] = max(result.bound_lsb.get(name, 0.0), bound)
        if error > bound:
            result.failures.append(f"{name}: {error:.2f} LSB > bound {bound:.2f} for L={np.round(light, 4).tolist()}")


def specular_cases(quick: bool) -> list[tuple[str, str, list[tuple[np.ndarray, np.ndarray]]]]:
    """(name, note, [(light, viewer)]): the half vector random, grazing, and next to an axis."""
    rng = np.random.default_rng(9)
    count = 20 if quick else 120
    random = [(unit_light_direction(rng.normal(size=3)), unit_light_direction(rng.normal(size=3))) for _ in range(count)]
    grazing = []  # the light 88-89.9 degrees from the viewer's direction: H 44-45 degrees from both
    for angle in np.linspace(88.0, 89.9, max(4, count // 5)):
        viewer = unit_light_direction(rng.normal(size=3))
        side = unit_light_direction(np.cross(viewer, rng.normal(size=3)))
        grazing.append((unit_light_direction(math.cos(math.radians(angle)) * viewer + math.sin(math.radians(angle)) * side), viewer))
    axes = []  # L = V = an axis with 1e-8 beside it: H on the axis, the other two components 1e-8
    for axis in np.concatenate([np.eye(3), -np.eye(3)]):
        nudged = unit_light_direction(axis + 1e-8 * np.roll(axis, 1))
        axes.append((nudged, nudged))
    return [("half vector random", f"{count} random lights and viewers", random),
            ("grazing light", "the light 88-89.9 degrees from the viewer", grazing),
            ("half vector on an axis", "L = V = an axis, 1e-8 beside it", axes)]


def run_specular_cases(quick: bool) -> list[CaseResult]:
    """Blinn-Phong's highlight from the six maps (n = 1 ... 128) against the exact float one, within
    the precision bound of each n: each squaring doubles N.H's error (docs/precision.md)."""
    from oim.core.lighting.passes import plan_lights
    from oim.core.lighting.specular import SHININESS_VALUES, Specular, blinn_phong, half_vector, precision_bound_lsb

    normals = unit_normals(200 if quick else 1500)
    white, material, cs = (1.0, 1.0, 1.0), np.array([0.5, 0.5, 0.5]), (0.5, 0.5, 0.5)
    results = []
    for name, note, pairs in specular_cases(quick):
        for shininess in (SHININESS_VALUES[::2] + (128,) if quick else SHININESS_VALUES):
            specular = Specular(cs, shininess)
            result = CaseResult("specular", f"{name}, n = {shininess}", note=note)
            for light, viewer in pairs:
                exact = np.clip(blinn_phong(normals, [(tuple(light), white)], tuple(material), tuple(viewer), specular), 0.0, 1.0)
                for precision_name in PRECISION_NAMES:
                    precision = PRECISIONS[precision_name]
                    plan = plan_lights([(tuple(light), white)], tuple(material), target_clamps=precision.target.clamps,
                                       quantised_colour=precision.quantised_colour, specular=specular,
                                       half_vectors=[half_vector(tuple(light), tuple(viewer))])
                    with np.errstate(all="ignore"):
                        image = emulate_oim(plan, texels_from_normals(normals, precision.map_dtype).reshape(6, -1), precision)
                    if not np.isfinite(image).all():
                        result.failures.append(f"{precision_name}: NaN or infinity for L={light}, V={viewer}")
                        continue
                    error = float(np.abs(image - exact).max() * 255)
                    diffuse = [step for step in plan if step.light == 0]
                    bound = arithmetic_bound_lsb(precision_name, diffuse) + precision_bound_lsb(precision_name, shininess, max(cs))
                    result.worst_lsb[precision_name] = max(result.worst_lsb.get(precision_name, 0.0), error)
                    result.bound_lsb[precision_name] = max(result.bound_lsb.get(precision_name, 0.0), bound)
                    if error > bound:
                        result.failures.append(f"{precision_name}: {error:.2f} LSB > bound {bound:.2f} for n={shininess}, "
                                               f"L={np.round(light, 4).tolist()}, V={np.round(viewer, 4).tolist()}")
            results.append(result)
    return results


def _check_texture_and_ambient(result: CaseResult, light, normals, ambient: float) -> float:
    """The eighth pass after an ambient: A + L.N can exceed 1 before the texture multiplies it.

    An 8-bit framebuffer holds min(1, A + L.N) at that moment (as 1999 hardware did), so its bound
    holds against min(1, A + L.N) x texture, plus the multiply's own rounding (0.5 LSB); a float
    target clamps only at the end, so it is held to (A + L.N) x texture. The worst 8-bit error
    against the exact product is returned: what the clamp costs.
    """
    from oim.core.lighting.passes import plan_lights

    texture = np.random.default_rng(len(normals)).integers(0, 256, size=(3, len(normals))) / 255.0
    lit = ambient + np.maximum(normals @ light, 0.0)[:, None] * np.ones(3)
    exact = np.clip(lit * texture.T, 0.0, 1.0)
    clamp_first = np.minimum(lit, 1.0) * texture.T
    for name in PRECISION_NAMES:
        precision = PRECISIONS[name]
        plan = plan_lights([(light, (1.0, 1.0, 1.0))], ambient=(ambient,) * 3, target_clamps=precision.target.clamps,
                           colour_texture=True)
        texels = np.concatenate([texels_from_normals(normals, precision.map_dtype).reshape(6, -1), texture])
        with np.errstate(all="ignore"):
            image = emulate_oim(plan, texels, precision)
        wanted = clamp_first if precision.target.clamps else exact
        error = float(np.abs(image - wanted).max() * 255)
        bound = arithmetic_bound_lsb(name, plan) + 0.5
        result.worst_lsb[name] = max(result.worst_lsb.get(name, 0.0), error)
        result.bound_lsb[name] = max(result.bound_lsb.get(name, 0.0), bound)
        if error > bound:
            result.failures.append(f"{name}: {error:.2f} LSB > bound {bound:.2f} for L={np.round(light, 4).tolist()}")
        if precision.target.clamps:
            cost = float(np.abs(image - exact).max() * 255)
    return cost


def run_geometry_cases(quick: bool) -> list[CaseResult]:
    """GPU cases; an empty list and a note when no GL context can be made."""
    from oim.core.mesh.model import build_model
    from oim.core.unwrap.atlas import prepare_atlas
    from oim.gl.context import create_headless_context

    try:
        ctx = create_headless_context()
    except OimError as error:
        return [CaseResult("geometry", "GPU cases", failures=[str(error)])]
    try:
        import trimesh

        base = trimesh.creation.icosphere(subdivisions=3 if quick else 4)
        vertices, faces = np.asarray(base.vertices), np.asarray(base.faces)
        rng = np.random.default_rng(9)
        bumpy = vertices * (1 + 0.05 * np.sin(5 * vertices[:, :1]) * np.cos(4 * vertices[:, 1:2]))
        cases = {
            "sphere": (vertices, faces, vertices),
            "scaled to 1e-6": (vertices * 1e-6, faces, vertices),
            "scaled to 1e6": (vertices * 1e6, faces, vertices),
            "offset by 1e6": (vertices + 1e6, faces, vertices),
            "zero-area faces": (vertices, np.concatenate([faces, np.repeat(faces[:40, :1], 3, axis=1), faces[:20, [0, 1, 1]]]), vertices),
            "flipped normals": (vertices, faces, -vertices),
            "non-manifold edges": _non_manifold(vertices, faces),
            "duplicate vertices": (vertices[faces].reshape(-1, 3), np.arange(faces.size).reshape(-1, 3), None),
            "every face twice": (vertices, np.concatenate([faces, faces[:, ::-1]]), vertices),
            "bumpy, computed normals": (bumpy, faces, None),
        }
        results = []
        for name, (positions, case_faces, normals) in cases.items():
            result = CaseResult("geometry", name)
            try:
                model, atlas = prepare_atlas(build_model(name, positions, case_faces, normals), timeout_s=30)
                result.note = f"{len(model.faces):,} faces, {atlas.source} UVs"
                for precision in PRECISION_NAMES:
                    _check_geometry(ctx, result, model, atlas.gutter_uv, precision, rng)
            except OimError as error:
                result.failures.append(f"refused: {error}")
            results.append(result)
        results.append(_mipmap_case(ctx, cases["bumpy, computed normals"]))
        return results
    finally:
        ctx.release()


def _non_manifold(vertices, faces):
    """Three fins sharing one edge of the sphere with its two own faces: five faces on one edge.

    The fins point out at different angles (coplanar ones would z-fight, a different case)."""
    a, b = faces[0, 0], faces[0, 1]
    middle, along = vertices[[a, b]].mean(axis=0), vertices[b] - vertices[a]
    across = np.cross(middle, along)
    across /= np.linalg.norm(across)
    extra_points = np.array([middle * 1.4 + across * t for t in (-0.3, 0.0, 0.3)])
    positions = np.concatenate([vertices, extra_points])
    first = len(vertices)
    extra = np.array([[a, b, first], [b, a, first + 1], [a, b, first + 2]])
    normals = positions / np.linalg.norm(positions, axis=1, keepdims=True)
    return positions, np.concatenate([faces, extra]), normals


def _check_geometry(ctx, result: CaseResult, model, gutter_uv: float, precision: str, rng) -> None:
    from oim.core.camera import OrbitCamera
    from oim.core.lighting.light import Lighting
    from oim.gl.bake import bake_oim_maps
    from oim.gl.modes import MAPS_DOT, ModeName
    from oim.gl.scene import SceneRenderer

    maps = bake_oim_maps(ctx, model, 512, gutter_uv)
    scene = SceneRenderer(ctx, model, maps, PRECISIONS[precision], "bilinear", (192, 192))
    try:
        worst, bound = 0.0, 0.0
        for light in [rng.normal(size=3) for _ in range(3)] + [np.array([0.3, 0.5, 0.8])]:
            lighting = Lighting(tuple(unit_light_direction(light)))
            frame = scene.frame(OrbitCamera(), lighting)
            reference, mask = scene.reference_float(frame)
            images = {name: scene.image(name, frame) for name in (*ModeName, MAPS_DOT)}
            raw = scene.modes[ModeName.REFERENCE].float_target.read()
            if not all(np.isfinite(image).all() for image in images.values()) or not np.isfinite(raw).all():
                result.failures.append(f"{precision}: NaN or infinity in a render")
            if not mask.any():
                result.failures.append(f"{precision}: nothing covered")
                continue
            maps_dot = images[MAPS_DOT]
            error = float(np.abs(images[ModeName.OIM] - maps_dot)[mask].max() * 255)
            # maps-dot reads the same maps in float; its own output rounds once (0.5 LSB).
            limit = arithmetic_bound_lsb(precision, frame.plan) + 0.5
            worst, bound = max(worst, error), max(bound, limit)
            if error > limit:
                result.failures.append(f"{precision}: OIM differs from maps-dot by {error:.2f} LSB > {limit:.2f}")
            if precision == "32f":
                _check_vertices(ctx, scene, frame, result)
        result.worst_lsb[precision], result.bound_lsb[precision] = worst, bound
    finally:
        scene.release()


def _check_vertices(ctx, scene, frame, result: CaseResult) -> None:
    """Per-vertex lighting on the GPU, drawn as points, equals max(0, N.L) Cl Cd + Ca Cd computed
    on the CPU from the model's normals, at every pixel that exactly one vertex lands in.

    The two share no code (GLSL against numpy), so a wrong normal attribute, light uniform or
    vertex layout shows here; the reference and per-vertex programs share lighting.glsl and
    agreeing with each other at the vertices would prove nothing.
    """
    import moderngl

    from oim.core.lighting.precision import TargetFormat
    from oim.gl.modes import ModeName, set_light_uniforms
    from oim.gl.resources import RenderTarget

    mode = scene.modes[ModeName.VERTEX]
    target = RenderTarget(ctx, scene.size, TargetFormat.RGBA32F)
    try:
        target.use_and_clear()
        ctx.enable_only(moderngl.NOTHING)
        mode.program["model_view_projection"].write(frame.model_view_projection.to_bytes())
        set_light_uniforms(mode.program, frame)
        mode.vao.render(moderngl.POINTS)
        drawn = target.read()  # (H, W, 4), top row first
    finally:
        target.release()
    width, height = scene.size
    model = scene.model
    clip = np.hstack([model.positions, np.ones((len(model.positions), 1))]) @ np.array(frame.model_view_projection.to_list())
    inside = clip[:, 3] > 1e-9
    ndc = clip[:, :3] / np.where(inside, clip[:, 3], 1.0)[:, None]
    x, y = (ndc[:, 0] + 1) / 2 * width, (ndc[:, 1] + 1) / 2 * height
    used = np.zeros(len(model.positions), bool)
    used[model.faces.ravel()] = True  # the indexed draw reaches only vertices a face uses
    # Vertices repeated with the same normal (the seams of an atlas) draw the same colour: once.
    _, first = np.unique(np.hstack([model.positions, model.normals]), axis=0, return_index=True)
    used &= np.isin(np.arange(len(used)), first)
    drawn_here = inside & used & (np.abs(ndc) < 1).all(axis=1)
    # Every pixel a drawn vertex may land in (either neighbour, near a pixel edge) counts it once.
    counts = np.zeros(width * height, int)
    for dx, dy in ((-0.1, -0.1), (-0.1, 0.1), (0.1, -0.1), (0.1, 0.1)):
        column = np.clip(np.floor(x + dx).astype(int), 0, width - 1)
        row = np.clip(height - 1 - np.floor(y + dy).astype(int), 0, height - 1)
        pixel_near = row * width + column
        np.add.at(counts, pixel_near[drawn_here], 1)
    corners_same = np.floor(x - 0.1) == np.floor(x + 0.1)
    corners_same &= np.floor(y - 0.1) == np.floor(y + 0.1)
    pixel = (height - 1 - np.floor(y).astype(int)).clip(0, height - 1) * width + np.floor(x).astype(int).clip(0, width - 1)
    # Alone: no other vertex may land in its pixel, and it is not near a pixel edge itself.
    single = drawn_here & corners_same & (np.abs(ndc[:, :2]) < 0.999).all(axis=1) & (counts[pixel] == 4)
    if single.sum() < 10:
        result.failures.append(f"per-vertex at the vertices: only {int(single.sum())} vertices land alone in a pixel")
        return
    normals = model.normals[single].astype(np.float64)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    material, ambient = np.asarray(frame.material_colour), np.asarray(frame.ambient)
    expected = ambient * material + sum(np.maximum(normals @ np.asarray(direction), 0.0)[:, None] * np.asarray(colour) * material
                                        for direction, colour in frame.all_lights)
    gpu = drawn.reshape(-1, 4)[pixel[single], :3]
    difference = float(np.abs(gpu - expected).max())
    if difference > 1e-5:
        result.failures.append(f"per-vertex on the GPU and N.L on the CPU differ by {difference:.2e} at the vertices")


def _mipmap_case(ctx, case) -> CaseResult:
    """Mip-mapped maps: OIM then computes L.avg(N), not L.normalise(avg N). Measured, not bounded."""
    from oim.core.camera import OrbitCamera
    from oim.core.lighting.light import Lighting
    from oim.core.mesh.model import build_model
    from oim.core.metrics import error_metrics
    from oim.core.unwrap.atlas import prepare_atlas
    from oim.gl.bake import bake_oim_maps
    from oim.gl.modes import ModeName
    from oim.gl.scene import SceneRenderer

    positions, faces, normals = case
    model, atlas = prepare_atlas(build_model("bumpy sphere", positions, faces, normals))
    maps = bake_oim_maps(ctx, model, 1024, atlas.gutter_uv)
    result = CaseResult("filtering", "mip-mapped maps, far away", note="")
    measured = {}
    for filtering in ("bilinear", "mipmap"):
        scene = SceneRenderer(ctx, model, maps, PRECISIONS["32f"], filtering, (96, 96))  # small: coarse mip levels
        try:
            frame = scene.frame(OrbitCamera(), Lighting((0.3, 0.5, 0.8)))
            reference, mask = scene.reference_float(frame)
            image = scene.image(ModeName.OIM, frame)
            measured[filtering] = error_metrics(image, reference, mask)
            if not np.isfinite(image).all():
                result.failures.append(f"{filtering}: NaN or infinity")
        finally:
            scene.release()
    result.note = (f"32f against the reference: max {measured['bilinear'].max_lsb:.2f} / RMSE {measured['bilinear'].rmse_lsb:.2f} LSB "
                   f"bilinear, {measured['mipmap'].max_lsb:.2f} / {measured['mipmap'].rmse_lsb:.2f} mip-mapped (L.avg(N): shorter, darker)")
    return result


def run_stress(quick: bool) -> list[CaseResult]:
    return run_light_cases(quick) + run_geometry_cases(quick)
