"""The `oim` command. Heavy modules are imported inside each sub-command, so start-up stays short."""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import sys
import warnings
from pathlib import Path

from app import defaults
from app.errors import OimError

MODES = ("vertex", "oim", "reference", "all")


def _range_text(low: float, high: float) -> str:
    return f"from {low:g} to {high:g}" if math.isfinite(high) else f"at least {low:g}"


def _floats(count: int, what: str, low: float = -math.inf, high: float = math.inf):
    """Parse `count` comma-separated finite numbers, each in [low, high] (the message says the range)."""
    rule = f"{count} finite numbers separated by commas" + (f", each {_range_text(low, high)}" if math.isfinite(low) else "")
    what = "" if what.startswith("--") else f"{what} "  # argparse names the option already

    def parse(text: str) -> tuple[float, ...]:
        try:
            values = tuple(float(part) for part in text.replace(" ", "").split(","))
        except ValueError:
            raise argparse.ArgumentTypeError(f"{what}must be {rule}, got '{text}'") from None
        if len(values) != count or not all(math.isfinite(v) and low <= v <= high for v in values):
            raise argparse.ArgumentTypeError(f"{what}must be {rule}, got '{text}'")
        return values

    return parse


def _number(low: float, high: float = math.inf, integer: bool = False):
    """Parse one finite number (an integer if asked) in [low, high]; NaN and infinity are refused."""
    rule = f"must be {'an integer' if integer else 'a finite number'} {_range_text(low, high)}, got"

    def parse(text: str) -> float | int:
        try:
            value = int(text) if integer else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{rule} '{text}'") from None
        if not (math.isfinite(value) and low <= value <= high):
            raise argparse.ArgumentTypeError(f"{rule} '{text}'")
        return value

    return parse


def _light(text: str) -> tuple[tuple[float, ...], tuple[float, ...] | None]:
    direction, _, colour = text.partition("@")
    colour_of = _floats(3, "the light colour after @", 0.0, defaults.MAX_LIGHT_INTENSITY)
    return _floats(3, "--light")(direction), (colour_of(colour) if colour else None)


def _image_size(text: str) -> tuple[int, int]:
    try:
        width, height = (int(part) for part in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"size must look like 800x600, got '{text}'") from None
    if not (16 <= width <= 8192 and 16 <= height <= 8192):
        raise argparse.ArgumentTypeError(f"size must be from 16 to 8192 pixels a side, got '{text}'")
    return width, height


MIN_SIMPLIFIED_FACES = 4  # quadric decimation keeps at least a tetrahedron
_simplify_faces = _number(MIN_SIMPLIFIED_FACES, integer=True)

MAP_SIZES = tuple(2**k for k in range(6, 13))  # 64 ... 4096


def _map_size(text: str) -> int:
    try:
        size = int(text)
    except ValueError:
        size = -1
    if size not in MAP_SIZES:
        raise argparse.ArgumentTypeError(f"map size must be one of {', '.join(map(str, MAP_SIZES))}, got '{text}'")
    return size


def _add_model_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("model", nargs="?", help="model file (OBJ, PLY, STL, OFF, GLB/glTF, ...); default: the bundled Stanford bunny")
    parser.add_argument("--max-faces", type=_number(1, integer=True), default=defaults.MAX_FACES, help="refuse models with more faces (default %(default)s)")
    parser.add_argument("--map-size", type=_map_size, default=defaults.MAP_SIZE,
                        help="illumination map size, a power of two from 64 to 4096 (default %(default)s)")
    parser.add_argument("--unwrap-timeout", type=_number(0.01, 86400.0), default=defaults.UNWRAP_TIMEOUT_S, metavar="SECONDS",
                        help="give xatlas this long before falling back to a grid atlas (default %(default)s)")
    parser.add_argument("--supersample", action="store_true", help="bake at twice the map size and average 2 x 2 texels into each")
    parser.add_argument("--simplify", type=_simplify_faces, metavar="FACES",
                        help="decimate the model to about FACES triangles, unwrap that, and bake the maps from the original "
                             "surface (high-to-low); the reference is then the original, lit per pixel")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="oim", description="Orthogonal Illumination Maps: bake, render and compare multipass lighting.")
    parser.add_argument("--debug", action="store_true", help="show tracebacks")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")

    view = commands.add_parser("view", help="interactive viewer (the default command)")
    _add_model_options(view)
    view.add_argument("--size", type=_image_size, default=(1280, 720), metavar="WxH", help="window size (default 1280x720)")
    view.add_argument("--scene", choices=("terrain",), help="a built-in scene instead of MODEL (the original demo's terrain)")
    view.add_argument("--benchmark", type=_number(0, integer=True), default=0, metavar="FRAMES",
                      help="draw FRAMES frames with the light sweeping, print the frame time and exit")

    shot = commands.add_parser("shot", help="render headless (EGL) to PNG, with error metrics")
    _add_model_options(shot)
    shot.add_argument("--scene", choices=("terrain",), help="a built-in scene instead of MODEL: terrain is the original demo's "
                      "(a fractal heightfield, full-resolution maps over geometry subsampled by 16)")
    shot.add_argument("--light", type=_light, action="append", metavar="X,Y,Z[@R,G,B]",
                      help=f"direction towards a light in world space, normalised, with its colour after @ (default "
                           f"{','.join(map(str, defaults.LIGHT_WORLD))}, coloured by --light-colour); repeat for up to 4 lights")
    shot.add_argument("--light-colour", type=_floats(3, "--light-colour", 0.0, defaults.MAX_LIGHT_INTENSITY), default=defaults.LIGHT_COLOUR, metavar="R,G,B")
    shot.add_argument("--material-colour", type=_floats(3, "--material-colour", 0.0, 1.0), default=defaults.MATERIAL_COLOUR, metavar="R,G,B")
    shot.add_argument("--intensity", type=_number(0.0, defaults.MAX_LIGHT_INTENSITY), default=1.0, help="multiplies the light colour; above 1 the 8-bit passes are scaled against saturation")
    shot.add_argument("--ambient", type=_floats(3, "--ambient", 0.0, 1.0), default=(0.0, 0.0, 0.0), metavar="R,G,B",
                      help="ambient light Ca, added as Ca Cd after the subtractive passes (default 0,0,0)")
    shot.add_argument("--colour-texture", action="store_true",
                      help="the original's eighth pass: multiply by the model's base-colour texture (a procedural one if it has none)")
    shot.add_argument("--ambient-first", action="store_true",
                      help="the original's pass order, ambient first: shows how the subtractive passes eat into it")
    shot.add_argument("--no-skip", action="store_true", help="draw every pass, even those that cannot change a pixel")
    shot.add_argument("--mode", choices=MODES, default="all", help="which render to write to --out (default all, side by side)")
    shot.add_argument("--size", type=_image_size, default=(800, 800), metavar="WxH", help="image size (default 800x800)")
    shot.add_argument("--out", type=Path, help="PNG to write (default oim-shot.png unless --out-dir is given)")
    shot.add_argument("--out-dir", type=Path, help="write vertex.png, oim.png, reference.png, heatmap.png, mask.png, metrics.json")
    shot.add_argument("--passes", action="store_true", help="also write a contact sheet of the framebuffer after each OIM pass")
    shot.add_argument("--precision", choices=("8bit", "16f", "32f"), default="8bit",
                      help="8bit: RGBA8 as in 1999 (default); 16f: RGBA16F accumulation; 32f: float maps and target")
    shot.add_argument("--filtering", choices=("nearest", "bilinear", "mipmap"), default="bilinear", help="map filtering (default bilinear)")
    shot.add_argument("--order", choices=("additive-first", "subtractive-first"), default="additive-first",
                      help="OIM pass order; subtractive-first shows what the clamp does to a naive order")
    shot.add_argument("--yaw", type=_number(-3600.0, 3600.0), default=defaults.CAMERA_YAW_DEG, help="camera yaw in degrees around +Y (default %(default)s)")
    shot.add_argument("--pitch", type=_number(-89.0, 89.0), help=f"camera pitch in degrees (default {defaults.CAMERA_PITCH_DEG}; "
                      f"{defaults.TERRAIN_PITCH_DEG} for the terrain, looking across it)")

    bake = commands.add_parser("bake", help="bake the six maps to PNGs plus an atlas preview")
    _add_model_options(bake)
    bake.add_argument("--out", type=Path, required=True, metavar="DIR", help="folder to write the maps into")
    bake.add_argument("--format", choices=("8", "16f", "32f"), default="8",
                      help="map storage: 8-bit PNG (default); 16f: 16-bit PNG; 32f: 16-bit PNG plus float32 maps.npz")

    bench = commands.add_parser("bench", help="sweep run time against error; writes results.csv/json, pareto.png, summary.md")
    bench.add_argument("models", nargs="*", help="model files (default: the bundled bunny)")
    bench.add_argument("--out", type=Path, required=True, metavar="DIR")
    bench.add_argument("--quick", action="store_true", help="a small sweep that finishes in under a minute")
    bench.add_argument("--simplify", type=_simplify_faces, action="append", metavar="FACES",
                       help="the 'OIM on simplified meshes' series at these face counts (repeat; default: 1/32, 1/8 and 1/2 of the faces)")
    bench.add_argument("--scene", choices=("terrain",), action="append", help="also bench a built-in scene (the terrain)")

    stress = commands.add_parser("stress", help="numerical stress test; exits 1 when an invariant fails")
    stress.add_argument("--quick", action="store_true", help="fewer random lights and cases")
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:  # plain `oim` (with global options only) opens the viewer
        args = parser.parse_args([*(sys.argv[1:] if argv is None else argv), "view"])
    try:
        with warnings.catch_warnings():
            if not args.debug:  # a library's warning is not the user's business: the error says what went wrong
                warnings.simplefilter("ignore")
            commands = {"view": _view, "shot": _shot, "bake": _bake, "bench": _bench, "stress": _stress}
            return commands[args.command](args)
    except OimError as error:
        if args.debug:
            raise
        print(f"oim: error: {error}", file=sys.stderr)
        return 2
    except OSError as error:
        if args.debug or error.filename is None:
            raise
        # Writing an output failed after the checks (a full disk, a permission changed): one line.
        print(f"oim: error: {error.filename}: {error.strerror}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("oim: interrupted", file=sys.stderr)
        return 130


def check_output_file(path: Path) -> None:
    """Before any work: `path` can be written as a file, in a folder that exists (none is made for it)."""
    if path.is_dir():
        raise OimError(f"{path}: is a folder; --out wants a file name such as {path / 'oim-shot.png'}")
    folder = path.parent
    if not folder.is_dir():
        raise OimError(f"{path}: folder {folder} does not exist" if not folder.exists() else f"{path}: {folder} is not a folder")
    if not os.access(folder, os.W_OK):
        raise OimError(f"{path}: folder {folder} is not writable")


@contextlib.contextmanager
def output_folder(path: Path, option: str):
    """Make the output folder before any work (refusing a file or an unwritable place), and remove
    it again when the command fails and the folder was made here and is still empty."""
    if path.exists() and not path.is_dir():
        raise OimError(f"{path}: {option} names an existing file, not a folder")
    made = [parent for parent in [path, *path.parents] if not parent.exists()]
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise OimError(f"{path}: cannot make the folder ({error.strerror})") from None
    if not os.access(path, os.W_OK):
        raise OimError(f"{path}: folder is not writable")
    try:
        yield path
    except BaseException:
        for folder in made:  # innermost first
            with contextlib.suppress(OSError):
                folder.rmdir()  # only when empty: nothing the user had is removed
        raise


def _view(args: argparse.Namespace) -> int:
    from app.viewer.app import check_display, run_viewer

    check_display()  # before importing the window stack: say so in one line
    result = run_viewer(args.model, map_size=args.map_size, benchmark_frames=args.benchmark, size=args.size,
                        simplify=args.simplify, scene=args.scene, max_faces=args.max_faces,
                        unwrap_timeout_s=args.unwrap_timeout, supersample=args.supersample)
    if result:
        print(json.dumps(result))
    return 0


def _shot(args: argparse.Namespace) -> int:
    from app.core.camera import OrbitCamera
    from app.core.light import unit_light_direction
    from app.core.passes import PassOrder
    from app.gl.scene import Lighting
    from app.shot import ShotOptions, run_shot

    from app.core.passes import MAX_LIGHTS

    given = args.light or [(defaults.LIGHT_WORLD, None)]
    if len(given) > MAX_LIGHTS:
        raise OimError(f"at most {MAX_LIGHTS} lights, got {len(given)} --light options")
    lights = []
    for direction, colour in given:
        length = sum(c * c for c in direction) ** 0.5
        unit = tuple(unit_light_direction(direction))
        if abs(length - 1.0) > 1e-6 and tuple(direction) != defaults.LIGHT_WORLD:  # the default is documented as normalised
            print(f"note: light direction {direction} normalised (its length was {length:.6g})", file=sys.stderr)
        lights.append((unit, tuple(c * args.intensity for c in (colour or args.light_colour))))
    options = ShotOptions(
        model=args.model,
        lighting=Lighting(lights[0][0], lights[0][1], args.material_colour, PassOrder(args.order),
                          ambient=args.ambient, skip_passes=not args.no_skip, extra_lights=tuple(lights[1:]),
                          colour_texture=args.colour_texture, ambient_first=args.ambient_first),
        mode=args.mode, size=args.size, out=args.out, out_dir=args.out_dir, passes=args.passes,
        map_size=args.map_size, precision=args.precision, filtering=args.filtering,
        camera=OrbitCamera(yaw_deg=args.yaw, pitch_deg=_pitch(args)), max_faces=args.max_faces,
        unwrap_timeout_s=args.unwrap_timeout, simplify=args.simplify, scene=args.scene, supersample=args.supersample,
    )
    if options.out or not options.out_dir:
        check_output_file(options.out or Path("oim-shot.png"))
    with contextlib.ExitStack() as stack:
        if options.out_dir:
            stack.enter_context(output_folder(options.out_dir, "--out-dir"))
        with _spinner("oim shot") as status:
            metrics = run_shot(options, status=status)
    written = [str(p) for p in ([options.out or Path("oim-shot.png")] if options.out or not options.out_dir else [])]
    if options.out_dir:
        written.append(f"{options.out_dir}/")
    for name, values in metrics["modes"].items():  # empty for a plain screenshot
        print(f"{name:>9}: max {values['max_lsb']:6.2f}  RMSE {values['rmse_lsb']:5.2f}  "
              f"p99 {values['p99_lsb']:5.2f} LSB  {values['frame_ms']:6.2f} ms", file=sys.stderr)
        if "against_clamp_first_reference" in values:
            clamped = values["against_clamp_first_reference"]
            print(f"{'':>9}  against a reference clamped at 1 before the texture, as the 8-bit framebuffer is: "
                  f"max {clamped['max_lsb']:.2f}  RMSE {clamped['rmse_lsb']:.2f}", file=sys.stderr)
    skipped = metrics["oim"]["skipped"]
    print(f"wrote {', '.join(written)}  ({metrics['model']['uv_source']} UVs, "
          f"{len(metrics['oim']['passes'])} OIM passes drawn, {len(skipped)} skipped)", file=sys.stderr)
    return 0


def _pitch(args: argparse.Namespace) -> float:
    if args.pitch is not None:
        return args.pitch
    return defaults.TERRAIN_PITCH_DEG if args.scene == "terrain" else defaults.CAMERA_PITCH_DEG


@contextlib.contextmanager
def _spinner(title: str):
    """rich's status line on a terminal; nothing (and no 0.1 s import of rich) elsewhere."""
    if not sys.stderr.isatty():
        yield lambda message: None
        return
    from rich.console import Console

    with Console(stderr=True).status(title) as status:
        yield lambda message: status.update(f"{title}: {message}")


def _bake(args: argparse.Namespace) -> int:
    from app.bake_command import run_bake

    with output_folder(args.out, "--out"):
        run_bake(args.model, args.out, map_size=args.map_size, storage=args.format,
                 max_faces=args.max_faces, unwrap_timeout_s=args.unwrap_timeout, simplify=args.simplify, supersample=args.supersample)
    return 0


def _stress(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.table import Table

    from app.stress import PRECISION_NAMES, run_stress

    console = Console(width=max(Console().width, 150))
    with console.status("oim stress"):
        results = run_stress(args.quick)
    table = Table(title="oim stress: worst error / its bound, in LSB")
    for column in ("group", "case", *PRECISION_NAMES, "result", "note"):
        table.add_column(column, overflow="fold")
    for result in results:
        cells = [f"{result.worst_lsb[p]:.2f} / {result.bound_lsb[p]:.2f}" if p in result.bound_lsb else "" for p in PRECISION_NAMES]
        table.add_row(result.group, result.name, *cells, "ok" if result.passed else "[red]FAIL[/red]", result.note)
    console.print(table)
    failed = [r for r in results if not r.passed]
    for result in failed:
        for failure in result.failures[:5]:
            console.print(f"FAIL {result.group} / {result.name}: {failure}", highlight=False)
    console.print(f"{len(results) - len(failed)} passed, {len(failed)} failed", highlight=False)
    return 1 if failed else 0


def _bench(args: argparse.Namespace) -> int:
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from app.bench import BenchPlan, run_bench

    from dataclasses import replace

    plan = BenchPlan.quick() if args.quick else BenchPlan.full()
    if args.simplify:
        plan = replace(plan, simplified=tuple(float(faces) for faces in args.simplify))
    scenes = tuple(args.scene or ())
    models = args.models or ([] if scenes else [None])
    with output_folder(args.out, "--out"), \
            Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn()) as progress:
        task = progress.add_task("oim bench", total=plan.count(len(models) + len(scenes)))
        results = run_bench(models, args.out, plan, lambda text: progress.update(task, advance=1, description=text), scenes)
    for ratio in results["oim_pass_ratio"]:
        print(f"{ratio['model']}: OIM frame {ratio['oim_frame_ms']:.2f} ms = {ratio['ratio']:.3f} x "
              f"({ratio['passes']} passes x {ratio['one_textured_pass_ms']:.2f} ms)")
    print(f"wrote {args.out}/results.csv, results.json, pareto.png, summary.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
