"""The viewer under a long session and under faults, in a real window (Xvfb); prints JSON.

    python tests/viewer_soak.py soak SECONDS [SECONDS_PER_ACTION [WxH [CYCLES]]]  # the light sweeping, a cycle of changes repeating
    python tests/viewer_soak.py faults [OUT.png]  # tiny and minimised window, open while baking, a failing bake

The soak cycles through pane counts and modes, precisions, filterings, map sizes (rebaked), the
eighth pass, one to three lights, and opens good and bad models in turn. At the end of every
cycle (the same state each time) it samples the resident memory (RSS) and the live GL objects.
tests/test_viewer_soak.py runs a short form; the 10-minute form is

    nice -n 19 xvfb-run -a -s "-screen 0 1600x1000x24" .venv/bin/python tests/viewer_soak.py soak 600
"""

from __future__ import annotations

import gc
import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from viewer_driver import settle  # noqa: E402

from oim.resources import bundled_model  # noqa: E402
from oim.viewer.app import Viewer  # noqa: E402

ASSETS = bundled_model().parent


def resident_mb() -> float:
    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[1]) * 4096 / 2**20


def live_gl_objects() -> int:
    """moderngl objects not yet released (a released one's handle becomes an InvalidObject)."""
    import moderngl

    kinds = tuple(getattr(moderngl, name) for name in ("Buffer", "Texture", "Framebuffer", "Renderbuffer", "VertexArray",
                                                     "Program", "Query", "Sampler", "TextureArray", "TextureCube", "Texture3D")
                  if hasattr(moderngl, name))
    gc.collect()
    return sum(1 for obj in gc.get_objects() if isinstance(obj, kinds) and type(obj.mglo).__name__ != "InvalidObject")


def run_frames(viewer: Viewer, seconds: float) -> None:
    end = time.perf_counter() + seconds
    while time.perf_counter() < end:
        viewer.step(wait=False)


def cycle_actions(viewer: Viewer, bad_file: Path):
    """One cycle of changes, each a callable; the cycle ends in the state it began with."""
    state = viewer.state

    def set_panes(count, modes):
        def act():
            state.pane_count, state.pane_modes[:len(modes)] = count, list(modes)
            state.changed()
        return act

    def set_precision(precision, filtering):
        def act():
            state.precision, state.filtering = precision, filtering
            viewer.panes.apply_precision_and_filtering()
        return act

    def set_map_size(size):
        def act():
            state.pick_map_size(size)
            viewer.rebake()
            settle(viewer, 2)
        return act

    def toggle(name):
        def act():
            setattr(state, name, not getattr(state, name))
            state.changed()
        return act

    def open_model(path):
        def act():
            viewer.open_model(None if path is None else str(path))
            settle(viewer, 2)
        return act

    def lights(add: bool):
        def act():
            (state.add_light if add else state.remove_light)()
            state.changed()
        return act

    return [
        set_panes(4, ("vertex", "oim", "reference", "heatmap")), set_panes(1, ("oim",)), set_panes(2, ("heatmap", "reference")),
        set_precision("16f", "nearest"), set_precision("32f", "mipmap"), set_precision("8bit", "bilinear"),
        set_map_size(128), set_map_size(256),
        toggle("colour_texture"), toggle("ambient_first"), lights(True), lights(True),
        open_model(ASSETS / "noisy_sphere.ply"), open_model(bad_file), open_model(ASSETS / "ridged_torus.obj"),
        lights(False), lights(False), toggle("colour_texture"), toggle("ambient_first"),
        open_model(None), set_panes(3, ("vertex", "oim", "reference")),
    ]


def steady_growth_mb(samples: list[dict], warm_up: int = 1) -> float:
    """The resident memory's growth per cycle after the warm-up cycles: the median of the cycle-to-cycle
    increments. A leak adds to every increment, so the median grows with it; a one-off step (an
    allocator arena, a cache filled under a loaded machine) moves one increment and not the median."""
    rss = [sample["rss_mb"] for sample in samples[warm_up:]]
    increments = sorted(later - earlier for earlier, later in zip(rss, rss[1:]))
    if not increments:
        raise ValueError(f"need at least {warm_up + 2} cycles, got {len(samples)}")
    middle = len(increments) // 2
    return increments[middle] if len(increments) % 2 else (increments[middle - 1] + increments[middle]) / 2


def soak(seconds: float, seconds_per_action: float = 0.15, size: tuple[int, int] = (1280, 720), min_cycles: int = 3) -> dict:
    bad_file = Path(tempfile.mkdtemp(prefix="oim-soak-")) / "bad.ply"
    bad_file.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 3\nend_header\n1 2")
    viewer = Viewer(None, size=size)
    samples, errors = [], []
    start = time.perf_counter()
    try:
        settle(viewer)
        viewer.state.pick_map_size(256)  # where each cycle ends
        viewer.rebake()
        settle(viewer)
        viewer.state.sweep = True
        actions = cycle_actions(viewer, bad_file)
        cycles = 0
        while True:
            for action in actions:
                action()
                run_frames(viewer, seconds_per_action)
                if viewer.ctx.error != "GL_NO_ERROR":
                    errors.append(f"{viewer.ctx.error} after {action.__qualname__}")
            cycles += 1
            settle(viewer)  # sampled when the cycle's last load and bake are done: a loaded machine must not leave one in flight
            samples.append({"cycle": cycles, "seconds": round(time.perf_counter() - start, 1), "rss_mb": round(resident_mb(), 1),
                            "gl_objects": live_gl_objects(), "ui_textures": len(viewer.ui_renderer._textures),
                            "model": viewer.panes.prepared.model.name})
            print(json.dumps(samples[-1]), file=sys.stderr, flush=True)
            if time.perf_counter() - start >= seconds and cycles >= min_cycles:
                break
    finally:
        viewer.close()
    return {"samples": samples, "gl_errors": errors, "last_error_message": viewer.messages.error}


def faults(screenshot: str | None = None) -> dict:
    import oim.viewer.jobs as viewer_jobs

    result: dict = {}
    viewer = Viewer(None, size=(1280, 720))
    glfw = viewer.glfw
    try:
        settle(viewer)
        bunny_faces = len(viewer.panes.prepared.model.faces)
        # Tiny and minimised: draw through them, then back to the normal size.
        seen = []
        for size in ((1, 1), (7, 3), (200, 1), (1, 300)):
            glfw.set_window_size(viewer.window._window, *size)
            run_frames(viewer, 0.3)
            seen.append(list(viewer.window.buffer_size))
        glfw.iconify_window(viewer.window._window)
        run_frames(viewer, 0.5)
        seen.append(list(viewer.window.buffer_size))
        glfw.restore_window(viewer.window._window)
        glfw.set_window_size(viewer.window._window, 1280, 720)
        settle(viewer)
        result["after_resizes"] = {"sizes_seen": seen, "gl_error": viewer.ctx.error, "faces": len(viewer.panes.prepared.model.faces),
                                   "error_message": viewer.messages.error}

        # A model opened while a bake still runs: the torus's 128 maps are in the cache, the
        # bunny's are not; the torus is opened while the bunny's bake runs. The bunny's maps must
        # not end up on the torus.
        viewer.state.pick_map_size(128)
        viewer.open_model(str(ASSETS / "ridged_torus.obj"))
        settle(viewer)
        viewer.open_model(None)
        deadline = time.perf_counter() + 60
        while viewer.jobs.baking is None and time.perf_counter() < deadline:
            viewer.step(wait=False)
        baking_when_opened = viewer.jobs.baking is not None
        viewer.open_model(str(ASSETS / "ridged_torus.obj"))
        # The worker runs one job at a time: when the load is done the bake is too, and the next
        # step sees both at once (the order in which the bunny's maps used to land on the torus).
        viewer.jobs.loading.result(timeout=60)
        settle(viewer)
        maps_size = viewer.panes.maps.size
        from oim.gl.bake import read_cached_bake

        prepared = viewer.panes.prepared
        own = read_cached_bake(prepared.model, 128, prepared.atlas.gutter_uv, prepared.source)
        result["maps_are_the_models_own"] = own is not None and bool((own.stored("f1") == viewer.panes.maps.stored("f1")).all())
        result["open_while_baking"] = {"baking_when_opened": baking_when_opened, "model": viewer.panes.prepared.model.name,
                                       "maps_size": maps_size, "scene_faces": viewer.panes.scene.model.faces.shape[0]
                                       if hasattr(viewer.panes.scene, "model") else None, "gl_error": viewer.ctx.error,
                                       "error_message": viewer.messages.error}

        # A bake that fails half-way (its CPU half raises): the model on screen stays.
        shown = viewer.panes.prepared.model.name
        original = viewer_jobs.finish_bake_off_thread

        def failing(*args, **kwargs):
            time.sleep(0.3)
            raise RuntimeError("simulated failure half-way through the bake")

        viewer_jobs.finish_bake_off_thread = failing
        viewer.state.pick_map_size(64)
        viewer.rebake()
        settle(viewer)
        viewer_jobs.finish_bake_off_thread = original
        if screenshot:
            from oim.compose import save_png

            save_png(Path(screenshot), viewer.screenshot_pixels(include_ui=True))
        result["failing_bake"] = {"error_message": viewer.messages.error, "model": viewer.panes.prepared.model.name, "shown_before": shown,
                                  "maps_size": viewer.panes.maps.size, "gl_error": viewer.ctx.error}
        viewer.rebake()  # the same size again, now working
        settle(viewer)
        result["after_failing_bake"] = {"maps_size": viewer.panes.maps.size, "error_message": viewer.messages.error}
        result["bunny_faces"] = bunny_faces
    finally:
        viewer.close()
    return result


if __name__ == "__main__":
    if sys.argv[1] == "soak":
        size = tuple(int(n) for n in sys.argv[4].split("x")) if len(sys.argv) > 4 else (1280, 720)
        cycles = int(sys.argv[5]) if len(sys.argv) > 5 else 3
        print(json.dumps(soak(float(sys.argv[2]), float(sys.argv[3]) if len(sys.argv) > 3 else 0.15, size, cycles)))
    else:
        print(json.dumps(faults(*sys.argv[2:3])))
