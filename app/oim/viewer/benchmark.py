"""`oim view --benchmark`: frame times of a real window, with the frame's parts and the panes alone."""

from __future__ import annotations

import statistics
import time


def benchmark(viewer, frames: int) -> dict:
    """Frame times with the light sweeping (so every frame really draws), after the model is in.

    Three measurements, each a median: the whole frame as the user gets it; the same frames with
    each part finished and timed on its own (`parts_ms`: the overhead made visible); and the
    panes and the pass strip each drawn alone, which the frame is compared with (`overhead_ratio`).
    """
    deadline = time.perf_counter() + 120
    while viewer.panes.scene is None and time.perf_counter() < deadline:
        viewer.step(wait=False)
        if viewer.panes.scene is None and viewer.jobs.loading is None and viewer.jobs.baking is None and viewer.messages.error:
            viewer.close()  # the model did not load: its error is on stderr already
            raise SystemExit(2)
    viewer.state.sweep = True

    cpu_times: list[float] = []

    def timed_frames(count: int) -> list[float]:
        times = []
        for _ in range(count + 5):
            start, cpu_start = time.perf_counter(), time.process_time()
            viewer.step(wait=False)
            viewer.display.finish()
            times.append((time.perf_counter() - start) * 1e3)
            cpu_times.append((time.process_time() - cpu_start) * 1e3)
        return times[5:]

    median = statistics.median(timed_frames(frames))
    # CPU time of the whole process (llvmpipe's rasterising threads included) per frame: less
    # disturbed than the wall clock when other work shares the cores.
    cpu_median = statistics.median(cpu_times[5:])
    viewer.panes.parts.on, viewer.panes.parts.samples = True, {}
    profiled = timed_frames(frames)
    viewer.panes.parts.on = False
    # Parts that run on some frames only (the strip at most four times a second, the error figures
    # twice, the tour's when the picture settles) are averaged over every frame; the panes and the UI run each frame: their median.
    periodic = ("error figures", "pass strip", "tour figures")
    parts = {name: (sum(samples) / len(samples) if name in periodic else statistics.median(samples))
             for name, samples in viewer.panes.parts.samples.items()}
    parts["swap and events"] = max(statistics.median(profiled) - sum(parts.values()), 0.0)

    # Each pane's own cost, and the pass strip's, alone: wall clock to glFinish (llvmpipe's timer
    # query misses its deferred work), median of 21.
    from oim.gl.modes import ModeName

    def alone(draw) -> float:
        samples = []
        for _ in range(21):
            start = time.perf_counter()
            draw()
            viewer.display.finish()
            samples.append((time.perf_counter() - start) * 1e3)
        return statistics.median(samples)

    frame, _ = viewer.panes.current_frame()
    per_pane = {}
    for mode in viewer.state.visible_modes():
        if mode in ("vertex", "oim", "reference"):
            scene = (viewer.panes.reference_scene or viewer.panes.scene) if mode == "reference" else viewer.panes.scene
            per_pane[mode] = alone(lambda: scene.render(ModeName(mode), frame))
    strip = alone(lambda: viewer.panes.draw_thumbnails(frame.plan)) if viewer.state.show_pass_strip else 0.0
    budget = sum(per_pane.values()) + strip
    result = {"frames": frames, "median_ms": median, "fps": 1e3 / median, "size": viewer.window.buffer_size,
              "panes": viewer.state.pane_count, "pane_size": viewer.panes.scene.size, "pane_ms": per_pane, "pass_strip_ms": strip,
              "overhead_ratio": median / budget, "parts_ms": parts, "cpu_ms": cpu_median, "profiled_median_ms": statistics.median(profiled),
              "pane_gl_timer_ms": viewer.panes.pane_times, "gl_renderer": viewer.ctx.info["GL_RENDERER"],
              "strategy": viewer.state.strategy}
    viewer.close()
    return result


def benchmark_summary(result: dict) -> str:
    """The benchmark for a reader: the frame, its parts, and the panes and the strip alone."""
    lines = [f"frame {result['median_ms']:.2f} ms ({result['fps']:.0f} fps), strategy {result.get('strategy', 'blend')}, {result['panes']} panes of "
             f"{result['pane_size'][0]}x{result['pane_size'][1]} in {result['size'][0]}x{result['size'][1]}; "
             f"CPU time {result['cpu_ms']:.2f} ms a frame (all threads); each part finished and timed: "
             f"{result['profiled_median_ms']:.2f} ms"]
    lines += [f"  {name:>16}: {ms:6.2f} ms" for name, ms in result["parts_ms"].items()]
    alone = " + ".join(f"{mode} {ms:.2f}" for mode, ms in result["pane_ms"].items())
    lines.append(f"alone: {alone} + pass strip {result['pass_strip_ms']:.2f} ms; "
                 f"frame / (panes + strip) = {result['overhead_ratio']:.2f}")
    return "\n".join(lines)
