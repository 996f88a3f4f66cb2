"""The `oim` command. Heavy modules are imported inside each sub-command, so start-up stays short."""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
import warnings
from pathlib import Path

from oim import defaults
from oim.cli_options import (MAP_SIZES, MIN_SIMPLIFIED_FACES, OimParser, Version, _crease, _floats, _image_size, _int_range, _light,  # noqa: F401
                             _map_size, _number, _pixel, _precision, _shininess, _simplify_faces, _square_size, _triple, add_renamed, require)
from oim.cli_output import _progress_bar, _spinner, check_output_file, output_folder, print_shot_results  # noqa: F401
from oim.errors import OimError

MODES = ("vertex", "oim", "reference", "all")


def _add_crease_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--crease", type=_crease, default=defaults.CREASE_DEG, metavar="DEG",
                        help="for models without normals: split the computed normals where faces meet at more than DEG "
                             "degrees, so hard edges stay hard; 180 smooths everything (default %(default)g)")


def _add_model_options(parser: argparse.ArgumentParser, several: bool = False) -> None:
    if several:  # oim shot A B C --out-dir DIR: a batch in one process
        parser.add_argument("model", nargs="*", help="model files (OBJ, PLY, STL, OFF, GLB/glTF, 3MF, COLLADA .dae, ...); default: the bundled "
                            "Stanford bunny; several need --out-dir (one sub-folder each, and summary.md)")
    else:
        parser.add_argument("model", nargs="?",
                            help="model file (OBJ, PLY, STL, OFF, GLB/glTF, 3MF, COLLADA .dae, ...); default: the bundled Stanford bunny")
    parser.add_argument("--max-faces", type=_number(1, integer=True), default=defaults.MAX_FACES,
                        help="refuse models with more faces (default %(default)s)")
    parser.add_argument("--max-file-mb", type=_number(0.0, above=True), default=defaults.MAX_FILE_MB, metavar="MB",
                        help="refuse model files (and glTF buffers) larger than this (default %(default)s)")
    parser.add_argument("--max-texture-size", type=_number(1, integer=True), default=defaults.MAX_TEXTURE_SIZE, metavar="PIXELS",
                        help="refuse base-colour textures larger than this a side (default %(default)s)")
    parser.add_argument("--map-size", type=_map_size, default=None,
                        help=f"illumination map size, a power of two from 64 to 4096 (default {defaults.MAP_SIZE}, or larger, up to "
                             f"{defaults.MAX_AUTO_MAP_SIZE}, for a mesh whose faces are finer than its texels)")
    parser.add_argument("--unwrap-timeout", type=_number(0.01, 86400.0), default=defaults.UNWRAP_TIMEOUT_S, metavar="SECONDS",
                        help="give xatlas this long before falling back to a grid atlas (default %(default)s)")
    parser.add_argument("--supersample", action="store_true", help="bake at twice the map size and average 2 x 2 texels into each")
    _add_crease_option(parser)
    parser.add_argument("--simplify", type=_simplify_faces, metavar="FACES",
                        help="decimate the model to about FACES triangles, unwrap that, and bake the maps from the original "
                             "surface (high-to-low); the reference is then the original, lit per pixel (default: off)")


def add_look_options(parser: argparse.ArgumentParser) -> None:
    """The light, the camera and the rendering, the same options with the same checks on `shot` and `view`."""
    parser.add_argument("--light", type=_light, action="append", metavar="X,Y,Z[@R,G,B]",
                        help=f"direction towards a light in world space, normalised, with its colour after @ (default "
                               f"{','.join(map(str, defaults.LIGHT_WORLD))}, coloured by --light-colour); repeat for up to 4 lights")
    parser.add_argument("--light-colour", type=_floats(3, "--light-colour", 0.0, defaults.MAX_LIGHT_INTENSITY),
                        default=defaults.LIGHT_COLOUR, metavar="R,G,B",
                        help=f"colour Cl of the lights given without @R,G,B (default {_triple(defaults.LIGHT_COLOUR)})")
    parser.add_argument("--intensity", type=_number(0.0, defaults.MAX_LIGHT_INTENSITY), default=1.0,
                        help="multiplies the light colour; above 1 the 8-bit passes are scaled against saturation (default %(default)s)")
    parser.add_argument("--ambient", type=_floats(3, "--ambient", 0.0, 1.0), default=(0.0, 0.0, 0.0), metavar="R,G,B",
                        help="ambient light Ca, added as Ca Cd after the subtractive passes (default 0,0,0)")
    parser.add_argument("--precision", choices=("8bit", "16f", "32f"), default="8bit",
                        help="8bit: RGBA8 as in 1999 (default); 16f: RGBA16F accumulation; 32f: float maps and target")
    parser.add_argument("--filtering", choices=("nearest", "bilinear", "mipmap"), default="bilinear", help="map filtering (default bilinear)")
    parser.add_argument("--strategy", choices=defaults.STRATEGY_NAMES, default="blend", help="how the six terms reach the framebuffer: blending "
                        "(default), the accumulation buffer, 2 or 4 texture units, DOT3, one shader pass (docs/strategies.md)")
    parser.add_argument("--yaw", type=_number(-3600.0, 3600.0), default=defaults.CAMERA_YAW_DEG,
                        help="camera yaw in degrees around +Y (default %(default)s)")
    parser.add_argument("--pitch", type=_number(-89.0, 89.0), help=f"camera pitch in degrees (default {defaults.CAMERA_PITCH_DEG}; "
                        f"{defaults.TERRAIN_PITCH_DEG} for the terrain, looking across it)")
    parser.add_argument("--wireframe", action="store_true", help="draw the tessellation over the per-vertex and OIM pictures "
                          "(never in the measured renders; W in the viewer)")
    parser.add_argument("--two-sided", action="store_true", help="light back faces with the opposite normal, as OpenGL's two-sided "
                        "lighting: for open surfaces seen from behind (B in the viewer)")
    parser.add_argument("--specular-colour", type=_floats(3, "--specular-colour", 0.0, 1.0), default=(0.0, 0.0, 0.0), metavar="R,G,B",
                        help="specular colour Cs of Blinn-Phong's highlight max(0, N.H)^n Cl Cs, drawn from the same six maps "
                             "(default 0,0,0: off)")
    parser.add_argument("--shininess", type=_shininess, default=32, metavar="N",
                        help="the highlight's exponent n: a power of two from 1 to 128, one squaring pass per doubling (default %(default)s)")


def build_parser() -> argparse.ArgumentParser:
    parser = OimParser(prog="oim", description="Orthogonal Illumination Maps: bake, render and compare multipass lighting.",
                       epilog="`oim MODEL [options]` is `oim view MODEL [options]`; plain `oim` opens the viewer on the "
                              "bundled bunny. A file named like a command opens with `oim view NAME` or `oim ./NAME`.")
    parser.add_argument("--debug", action="store_true", help="show tracebacks")
    parser.add_argument("--version", action=Version, help="print the version and exit")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")

    view = commands.add_parser("view", help="interactive viewer (the default command)")
    _add_model_options(view)
    add_look_options(view)
    view.add_argument("--window-size", type=_image_size, default=(1280, 720), metavar="WxH", help="window size (default 1280x720)")
    add_renamed(view, "--size", "--window-size", "window_size", type=_image_size)
    view.add_argument("--scene", choices=("terrain",), help="a built-in scene instead of MODEL (the original demo's terrain; default: none)")
    view.add_argument("--tour", nargs="?", const="", metavar="FILE",
                      help="start the teaching tour: the bundled one, or FILE (TOML, docs/tour.md); T toggles it in the viewer "
                           "(default: no tour)")
    view.add_argument("--benchmark", type=_number(0, integer=True), default=0, metavar="FRAMES",
                      help="draw FRAMES frames with the light sweeping, print the frame time and exit (default 0: run the viewer)")

    shot = commands.add_parser("shot", help="render headless (EGL) to PNG, with error metrics")
    _add_model_options(shot, several=True)
    add_look_options(shot)
    shot.add_argument("--scene", choices=("terrain",), help="a built-in scene instead of MODEL: terrain is the original demo's "
                      "(a fractal heightfield, full-resolution maps over geometry subsampled by 16; default: none)")
    shot.add_argument("--material-colour", type=_floats(3, "--material-colour", 0.0, 1.0), default=defaults.MATERIAL_COLOUR, metavar="R,G,B",
                      help=f"diffuse material colour Cd (default {_triple(defaults.MATERIAL_COLOUR)})")
    shot.add_argument("--colour-texture", action="store_true",
                      help="the original's eighth pass: multiply by the model's base-colour texture (a procedural one if it has none)")
    shot.add_argument("--ambient-first", action="store_true",
                      help="the original's pass order, ambient first: shows how the subtractive passes eat into it")
    shot.add_argument("--no-skip", action="store_true", help="draw every pass, even those that cannot change a pixel")
    shot.add_argument("--mode", choices=MODES, default="all", help="which render to write to --out (default all, side by side)")
    shot.add_argument("--size", type=_image_size, default=(800, 800), metavar="WxH",
                      help="size of one pane, one mode's picture (default 800x800; --mode all puts three side by side)")
    shot.add_argument("--out", type=Path, help="PNG to write (default oim-shot.png unless --out-dir is given)")
    shot.add_argument("--out-dir", type=Path, help="write vertex.png, oim.png, reference.png, heatmap.png, mask.png, metrics.json "
                      "(with several models: one sub-folder each and summary.md; default: none)")
    shot.add_argument("--timing-frames", type=_number(0, integer=True), default=defaults.TIMING_FRAMES, metavar="N",
                      help="time each mode over N frames after one warm-up, the median goes into the captions and "
                           "metrics.json (default %(default)s: no timing runs, frame_ms is null; `oim bench` times frames)")
    shot.add_argument("--passes", action="store_true", help="also write a contact sheet of the framebuffer after each OIM pass "
                      "(with --out FILE.gif: an animated GIF of the passes accumulating, one frame per pass)")
    shot.add_argument("--probe", type=_pixel, metavar="X,Y",
                      help="explain pixel (X from the left, Y from the top of one pane) pass by pass: printed, and in metrics.json "
                           "(default: none)")
    shot.add_argument("--sweep", type=_int_range(2, 720, "--sweep"), metavar="N",
                      help="with --out FILE.gif: an animated GIF of the light orbiting the model in N frames, the three modes side by side "
                           "(default: none)")
    shot.add_argument("--frame-delay", type=_int_range(10, 60000, "--frame-delay"), metavar="MS",
                      help="GIF frame delay in milliseconds (default 80 for --sweep, 900 for --passes)")
    shot.add_argument("--verify", action="store_true", help="run the strategy's CPU model on the same maps and write its "
                      "difference from the GPU (max_lsb, exact_fraction) into metrics.json as verify")
    shot.add_argument("--order", choices=("additive-first", "subtractive-first"), default="additive-first",
                      help="OIM pass order; subtractive-first shows what the clamp does to a naive order (default %(default)s)")

    bake = commands.add_parser("bake", help="bake the six maps to PNGs plus an atlas preview")
    _add_model_options(bake)
    bake.add_argument("--out-dir", type=Path, metavar="DIR", help="folder to write the maps into (required)")
    add_renamed(bake, "--out", "--out-dir", "out_dir", type=Path)
    bake.add_argument("--precision", type=_precision, choices=("8bit", "16f", "32f"), default="8bit",
                      help="map storage, as shot --precision: 8bit: 8-bit PNG (default); 16f: 16-bit PNG; "
                           "32f: 16-bit PNG plus float32 maps.npz")
    add_renamed(bake, "--format", "--precision", "precision", type=_precision, choices=("8bit", "16f", "32f"))

    bench = commands.add_parser("bench", help="sweep run time against error; writes results.csv/json, pareto.png, summary.md")
    bench.add_argument("models", nargs="*", help="model files (default: the bundled bunny)")
    bench.add_argument("--out-dir", type=Path, metavar="DIR", help="folder for the results (required)")
    add_renamed(bench, "--out", "--out-dir", "out_dir", type=Path)
    bench.add_argument("--quick", action="store_true", help="a small sweep that finishes in under a minute")
    bench.add_argument("--simplify", type=_simplify_faces, action="append", metavar="FACES",
                       help="the 'OIM on simplified meshes' series at these face counts (repeat; default: 1/32, 1/8 and 1/2 of the faces)")
    bench.add_argument("--scene", choices=("terrain",), action="append", help="also bench a built-in scene (the terrain; default: none)")
    bench.add_argument("--hard-edges", action="store_true",
                       help="add the hard-edge series (a flat-shaded icosphere, a cube with its own UVs, a CAD-like part): "
                            "OIM with charts spanning hard edges against charts cut there (on by default without --quick)")
    _add_crease_option(bench)

    tour = commands.add_parser("tour", help="render every step of the teaching tour headless into DIR/index.html, a static page")
    tour.add_argument("--tour", type=Path, metavar="FILE", help="a tour file (TOML, docs/tour.md; default: the bundled tour)")
    tour.add_argument("--out-dir", type=Path, metavar="DIR",
                      help="folder for index.html and images/ (required); interrupted, the finished steps' images stay and "
                           "index.html, written last, is not there")
    add_renamed(tour, "--out", "--out-dir", "out_dir", type=Path)
    tour.add_argument("--size", type=_square_size(64, 2048), default=360, metavar="NxN",
                      help="size of one pane, a square (N alone is NxN; default %(default)sx%(default)s)")

    stress = commands.add_parser("stress", help="numerical stress test; exits 1 when an invariant fails")
    stress.add_argument("--quick", action="store_true", help="fewer random lights and cases")

    cache = commands.add_parser("cache", help="where the cache is, its size and entries by kind; `oim cache clear` empties it")
    cache.add_argument("action", nargs="?", choices=("show", "clear"), default="show",
                       help="show (default): where, how big, entries by kind; clear: delete every entry")
    return parser


COMMANDS = ("view", "shot", "bake", "bench", "stress", "tour", "cache")
GLOBAL_FLAGS = ("--debug",)


def with_view_command(argv: list[str]) -> list[str]:
    """`oim MODEL [options]` means `oim view MODEL [options]`, as `f3d MODEL` and `meshlab MODEL` do.

    The first word that is not an option decides: a command name is a command (so a file named
    `shot` opens with `oim view shot` or `oim ./shot`); any other word (a model, or an option's
    value as in `oim --map-size 512`) puts `view` in after the global flags. With no word at all
    (`oim`, `oim --debug`) main opens the viewer on the bundled bunny.
    """
    words = [arg for arg in argv if not arg.startswith("-")]
    if not words or words[0] in COMMANDS or any(arg in ("-h", "--help") for arg in argv[: argv.index(words[0])]):
        return argv
    first = next(index for index, arg in enumerate(argv) if arg not in GLOBAL_FLAGS)
    return [*argv[:first], "view", *argv[first:]]


def run() -> None:
    """The `oim` command (and `python -m app`): main, then out.

    A command that has finished leaves through os._exit once its output is flushed: Python's
    finalisation and the exit handlers of the GL libraries (LLVM's, under llvmpipe) took 35 ms,
    a tenth of a warm screenshot, and by then every file is written and closed and every thread
    and child joined. The viewer leaves the usual way, for its window toolkit's own clean-up.
    """
    code = main(exit_when_done=True)
    sys.exit(code)


def main(argv: list[str] | None = None, *, exit_when_done: bool = False) -> int:
    """Run one `oim` command line; returns the exit code. `exit_when_done`: see run."""
    code, command = _main(argv)
    cache = sys.modules.get("oim.core.cache")
    if cache is not None:  # cache entries written in the background are whole before the process leaves
        cache.finish_writes()
    if exit_when_done and command != "view":
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(OSError, ValueError):  # a reader that has gone (`| head`) loses nothing of ours
                stream.flush()
        os._exit(code)
    return code


def _main(argv: list[str] | None) -> tuple[int, str]:
    parser = build_parser()
    given = list(sys.argv[1:] if argv is None else argv)
    argv = with_view_command(given)
    args = parser.parse_args(argv)
    if args.command is None:  # plain `oim` (with global options only) opens the viewer
        args = parser.parse_args([*argv, "view"])
    args.view_implied = argv != given
    if args.command in ("bake", "bench", "tour"):
        require(parser.commands()[args.command], args, "out_dir", "--out-dir DIR")
    try:
        with warnings.catch_warnings():
            if not args.debug:  # a library's warning is not the user's business: the error says what went wrong
                warnings.simplefilter("ignore")
            commands = {"view": _view, "shot": _shot, "bake": _bake, "bench": _bench, "stress": _stress, "tour": _tour,
                        "cache": _cache}
            return commands[args.command](args), args.command
    except OimError as error:
        if args.debug:
            raise
        print(f"oim: error: {error}", file=sys.stderr)
        return 2, args.command
    except OSError as error:
        if args.debug or error.filename is None:
            raise
        # Writing an output failed after the checks (a full disk, a permission changed): one line.
        print(f"oim: error: {error.filename}: {error.strerror}", file=sys.stderr)
        return 2, args.command
    except KeyboardInterrupt:
        print("oim: interrupted", file=sys.stderr)
        return 130, args.command


def _view(args: argparse.Namespace) -> int:
    from oim.viewer.app import check_display, run_viewer

    if args.model and not Path(args.model).exists():  # `oim shto` is a typo, not a model to wait for
        typed_as_model = getattr(args, "view_implied", False)  # `oim shto`, not `oim view shto`
        raise OimError(f"{args.model}: no such file" + (f" (and not a command: {', '.join(COMMANDS)})" if typed_as_model else ""))
    tour = None
    if args.tour is not None:  # checked before a window opens: a bad tour file is one line and exit 2
        from oim.tour.steps import load_tour

        tour = load_tour(args.tour or None)
    check_display()  # before importing the window stack: say so in one line
    # The state multiplies by the intensity itself (its slider): the lights go in at intensity 1.
    look = {"lights": look_lights(argparse.Namespace(**{**vars(args), "intensity": 1.0})), "intensity": args.intensity,
            "ambient": args.ambient, "yaw_deg": args.yaw, "pitch_deg": _pitch(args),
            "precision": args.precision, "filtering": args.filtering, "wireframe": args.wireframe,
            "two_sided": args.two_sided, "strategy": args.strategy, "specular": look_specular(args)}
    result = run_viewer(args.model, map_size=args.map_size, benchmark_frames=args.benchmark, size=args.window_size,
                        simplify=args.simplify, scene=args.scene, tour=tour, crease_deg=args.crease, max_faces=args.max_faces,
                        unwrap_timeout_s=args.unwrap_timeout, supersample=args.supersample, look=look)
    if result:
        print(json.dumps(result))
    return 0


def _shot(args: argparse.Namespace) -> int:
    from oim.core.unwrap.prestarted import cancel_early, start_early
    from oim.gl.context import EarlyContext
    from oim.resources import model_path

    if not args.scene:  # a cold start: xatlas's child loads on the other core while this process imports
        start_early(model_path((args.model or [None])[0]), max_faces=args.max_faces, simplify=args.simplify,
                    crease_deg=args.crease)
    early = EarlyContext()  # EGL starts on another thread while the modules below load
    try:
        return _shot_with(args, early)
    finally:
        early.release()
        cancel_early()


def _shot_with(args: argparse.Namespace, early) -> int:
    from oim.core.camera import OrbitCamera
    from oim.core.lighting.passes import PassOrder
    from oim.core.lighting.light import Lighting
    from oim.commands.shot import ShotOptions, run_shot


    lights = look_lights(args)
    models = args.model or [None]
    if len(models) > 1 and (args.out_dir is None or args.out is not None):
        raise OimError(f"{len(models)} models need --out-dir DIR (one sub-folder each) and no --out")
    _check_animation_and_probe(args)
    options = ShotOptions(
        model=models[0],
        lighting=Lighting(lights[0][0], lights[0][1], args.material_colour, PassOrder(args.order),
                          ambient=args.ambient, skip_passes=not args.no_skip, extra_lights=tuple(lights[1:]),
                          colour_texture=args.colour_texture, ambient_first=args.ambient_first, two_sided=args.two_sided, strategy=args.strategy,
                          specular=look_specular(args)),
        mode=args.mode, size=args.size, out=args.out, out_dir=args.out_dir, passes=args.passes,
        map_size=args.map_size or defaults.MAP_SIZE, map_size_by_need=args.map_size is None, precision=args.precision, filtering=args.filtering,
        camera=OrbitCamera(yaw_deg=args.yaw, pitch_deg=_pitch(args)), max_faces=args.max_faces,
        unwrap_timeout_s=args.unwrap_timeout, simplify=args.simplify, scene=args.scene, supersample=args.supersample,
        probe=args.probe, sweep=args.sweep, frame_delay_ms=args.frame_delay, crease_deg=args.crease,
        timing_frames=args.timing_frames, wireframe=args.wireframe, verify=args.verify,
        limits=_load_limits(args),
    )
    if len(models) > 1:
        with output_folder(options.out_dir, "--out-dir"):
            return _shot_batch(models, options, early.take())
    if options.out or not options.out_dir:
        check_output_file(options.out or Path("oim-shot.png"))
    with contextlib.ExitStack() as stack:
        if options.out_dir:
            stack.enter_context(output_folder(options.out_dir, "--out-dir"))
        with _spinner("oim shot") as status:
            metrics = run_shot(options, status=status, ctx=early.take())
    print_shot_results(metrics, options)
    return 0


def look_lights(args: argparse.Namespace) -> list[tuple[tuple[float, ...], tuple[float, ...]]]:
    """The --light options (or the default light) as (unit direction, colour times --intensity), for `shot` and `view`."""
    from oim.core.lighting.light import unit_light_direction
    from oim.core.lighting.passes import MAX_LIGHTS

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
    return lights


def look_specular(args: argparse.Namespace):
    """--specular-colour and --shininess as the Specular of `shot` and `view` (off while Cs is 0)."""
    from oim.core.lighting.specular import Specular

    return Specular(tuple(args.specular_colour), args.shininess)


def _check_animation_and_probe(args: argparse.Namespace) -> None:
    gif = args.out is not None and args.out.suffix.lower() == ".gif"
    if args.sweep and not gif:
        raise OimError("--sweep writes an animated GIF: give --out FILE.gif")
    if gif and not (args.sweep or args.passes):
        raise OimError(f"{args.out}: a GIF is an animation: add --sweep N (the light orbiting) or --passes (the passes accumulating)")
    if gif and args.sweep and args.passes:
        raise OimError("--sweep and --passes each make their own GIF: give one of them")
    if args.frame_delay and not gif:
        raise OimError("--frame-delay is for an animated GIF (--out FILE.gif with --sweep or --passes)")
    if args.probe is not None:
        x, y = args.probe
        width, height = args.size
        if not (0 <= x < width and 0 <= y < height):
            raise OimError(f"--probe {x},{y} is outside the {width}x{height} image (X from 0 to {width - 1}, Y from 0 to {height - 1})")


def _shot_batch(models: list[str], options, ctx) -> int:
    """Several models in one process and one GL context; exit 2 when any of them failed."""
    from oim.commands.shot import batch_summary, run_batch

    with _spinner("oim shot") as status:
        entries = run_batch(models, options, status=status, ctx=ctx)
    print(batch_summary(entries))  # the results: stdout, as summary.md has them
    failed = [entry for entry in entries if entry.error is not None]
    for entry in failed:
        print(f"oim: error: {entry.error}", file=sys.stderr)
    print(f"wrote {options.out_dir}/ (one sub-folder a model, summary.md)")
    return 2 if failed else 0


def _load_limits(args: argparse.Namespace):
    from oim.core.mesh.declared_sizes import LoadLimits

    return LoadLimits(args.max_faces, args.max_file_mb, args.max_texture_size)


def _pitch(args: argparse.Namespace) -> float:
    if args.pitch is not None:
        return args.pitch
    return defaults.TERRAIN_PITCH_DEG if args.scene == "terrain" else defaults.CAMERA_PITCH_DEG


def _bake(args: argparse.Namespace) -> int:
    from oim.commands.bake import run_bake

    with output_folder(args.out_dir, "--out-dir"), _spinner("oim bake") as status:
        report = run_bake(args.model, args.out_dir, map_size=args.map_size or defaults.MAP_SIZE, size_by_need=args.map_size is None,
                          storage=args.precision, max_faces=args.max_faces, unwrap_timeout_s=args.unwrap_timeout, simplify=args.simplify,
                          supersample=args.supersample, crease_deg=args.crease, limits=_load_limits(args), status=status)
    print(f"wrote {args.out_dir}/ ({len(report['maps'])} maps, atlas.png, maps.json; bake {report['timings']['bake_s']:.3f} s, "
          f"{report['uv_source']} UVs)")
    return 0


def _stress(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.table import Table

    from oim.commands.stress import PRECISION_NAMES, run_stress

    console = Console(width=max(Console().width, 150))  # stdout: the table is the result
    with _spinner("oim stress"):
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


def _tour(args: argparse.Namespace) -> int:
    import time

    from oim.tour.steps import load_tour
    from oim.commands.tour import export_tour

    tour = load_tour(args.tour)
    start = time.perf_counter()
    with output_folder(args.out_dir, "--out-dir"), _progress_bar(f"oim tour: {len(tour.steps)} steps", len(tour.steps)) as advance:
        rendered = export_tour(tour, args.out_dir, args.size, progress=lambda number, title: advance(f"step {number}: {title}"))
    print(f"wrote {args.out_dir / 'index.html'} ({len(rendered)} steps, {time.perf_counter() - start:.1f} s)")
    return 0


def _bench(args: argparse.Namespace) -> int:
    from importlib.util import find_spec

    if find_spec("matplotlib") is None:  # before the sweep, not after it
        raise OimError("oim bench plots pareto.png with matplotlib, not installed: pip install 'oim-viewer[bench]'")
    from oim.commands.bench import BenchPlan, run_bench

    from dataclasses import replace

    plan = BenchPlan.quick() if args.quick else BenchPlan.full()
    if args.simplify:
        plan = replace(plan, simplified=tuple(float(faces) for faces in args.simplify))
    if args.hard_edges and not plan.hard_edge_map_sizes:
        plan = replace(plan, hard_edge_map_sizes=(1024,))
    scenes = tuple(args.scene or ())
    models = args.models or ([] if scenes else [None])
    with output_folder(args.out_dir, "--out-dir"), _progress_bar("oim bench", plan.count(len(models) + len(scenes))) as advance:
        results = run_bench(models, args.out_dir, plan, advance, scenes, crease_deg=args.crease)
    for ratio in results["oim_pass_ratio"]:
        print(f"{ratio['model']}: OIM frame {ratio['oim_frame_ms']:.2f} ms = {ratio['ratio']:.3f} x "
              f"({ratio['passes']} passes x {ratio['one_textured_pass_ms']:.2f} ms)")
    print(f"wrote {args.out_dir}/results.csv, results.json, pareto.png, summary.md")
    return 0


def _cache(args: argparse.Namespace) -> int:
    from oim.core.cache import cache_directory, cache_limit_bytes, cached_files, clear_cache

    folder = cache_directory()
    if args.action == "clear":
        count, freed = clear_cache(folder)
        print(f"cleared {folder}: {count} files, {freed / 2**20:.1f} MB")
        return 0
    files = cached_files(folder)
    total = sum(f.size for f in files)
    print(f"cache: {folder}{'' if folder.is_dir() else ' (not made yet)'}")
    print(f"size: {total / 2**20:.1f} MB in {len(files)} files, limit {cache_limit_bytes() / 2**20:.0f} MB "
          f"(OIM_CACHE_MAX_MB; least recently used entries go first)")
    kinds: dict[str, list] = {}
    for cached in files:
        kinds.setdefault(cached.kind, []).append(cached)
    for kind, members in sorted(kinds.items()):
        print(f"  {kind:<14} {len(members):4d} {'file' if len(members) == 1 else 'files'}  {sum(m.size for m in members) / 2**20:9.1f} MB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
