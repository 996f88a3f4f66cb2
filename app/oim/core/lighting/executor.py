"""One executor of the OIM pass plan, for every back end (GL-free).

The plan (passes.py) says what to draw; this module says in which order and into which target,
once: the lights grouped (each light's passes accumulate apart, so each is clamped at 0 on its
own), their sum, the passes after them (ambient, base colour) and the resolve to 8 bits.
A back end says only how; it knows nothing of lights:

    backend.target(fmt, role) -> target    a cleared target of this TargetFormat; role "image" (the
                                           one resolved) or "light" (one light's passes, cleared again
                                           for each light)
    backend.clear(target)                  back to zero (and no depth)
    backend.draw(steps, target)            one draw: the mesh with map x colour per PassStep, blended
                                           into the target as each step.blend says
    backend.add_clamped_at_zero(source, target)   target += max(0, source), a blend: rounded as a pass is
    backend.resolve(target)                the 8-bit image (the CPU back end returns it as k/255)

`Backend` below says these as a Protocol over the back end's own kind of target.

`draws` groups the passes of one target into draws: one pass a draw (the original's multipass)
by default; a strategy that draws 2 or 4 maps at once (multitexturing), or the whole plan in one
shader, is another `draws` and a back end whose draw() takes several steps: the strategies
(strategies.py) give Draw objects, whose .steps the recorder hears. A recorder hears
each operation before and after it (`Recorder`): the pixel probe records the CPU's values, the
viewer's pass strip copies the GL target after each pass.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol, TypeVar

from oim.core.lighting.passes import PassStep, drawn_passes, group_name, light_groups
from oim.core.lighting.precision import TargetFormat

Draws = Callable[[Sequence[PassStep]], list[Any]]  # tuples of PassSteps, or strategies' Draws (with .steps)
TargetT = TypeVar("TargetT")


class Backend(Protocol[TargetT]):
    """The five calls of a back end (the module's docstring), over its own kind of target: the CPU's
    CpuTarget, GL's GlTarget. `draw` takes one of what `draws` gives: a tuple of PassSteps or a Draw."""

    def target(self, fmt: TargetFormat, role: str) -> TargetT: ...

    def clear(self, target: TargetT) -> None: ...

    def draw(self, draw: Any, target: TargetT) -> None: ...

    def add_clamped_at_zero(self, source: TargetT, target: TargetT) -> None: ...

    def resolve(self, target: TargetT) -> Any: ...


def one_pass_per_draw(steps: Sequence[PassStep]) -> list[tuple[PassStep, ...]]:
    """The original's multipass: each pass draws the mesh once."""
    return [(step,) for step in steps]


@dataclass(frozen=True)
class Operation:
    """What the executor is about to do, or has done, told to a recorder."""

    kind: str  # "draw" or "add" (one light's result added, clamped at 0, into the sum)
    steps: tuple[PassStep, ...]  # the passes drawn, or the light's passes that were added
    target: Any  # the back end's target written
    target_name: str  # "framebuffer"; with several lights "light 1" ... and "sum of the lights"
    source: Any = None  # for "add": the light's target
    source_name: str = ""  # for "add": "light 1" ...
    draw: Any = None  # for "draw" by a strategy: its Draw (what kind of draw, its values); None for plain passes


class Recorder(Protocol):
    """Hears every operation: the probe's trace and the pass strips. A class that names Recorder as
    its base gets these, which do nothing, and overrides what it listens to."""

    def before(self, backend: Any, operation: Operation) -> None:
        """Called before the operation changes its target."""
        return None

    def after(self, backend: Any, operation: Operation) -> None:
        """Called once the operation is done."""
        return None


class SilentRecorder(Recorder):
    """The recorder of a frame nobody listens to."""


SUM_OF_THE_LIGHTS = "sum of the lights"


def execute(plan: Sequence[PassStep], backend: Backend[TargetT], fmt: TargetFormat, recorder: Recorder | None = None,
            draws: Draws = one_pass_per_draw) -> Any:
    """Run the drawn passes of `plan` on `backend` into a target of format `fmt`; its resolve.

    One light: every pass, in the order of the plan, into one framebuffer. Several lights: each
    light's passes into a light target of its own, which is added clamped at 0 into the image
    target (max(0, L1.N) + max(0, L2.N) is not max(0, L1.N + L2.N)); then the global passes.
    A light's specular highlight is a group of its own the same way ("specular 1", after the lights).
    """
    recorder = recorder or SilentRecorder()
    image = backend.target(fmt, "image")
    groups, tail = light_groups(plan)
    if len(groups) <= 1:
        _draw_all(drawn_passes(plan), image, "framebuffer", backend, recorder, draws)
        return backend.resolve(image)
    light = backend.target(fmt, "light")
    for group in groups:
        name = group_name(group[0].light)
        backend.clear(light)
        _draw_all(group, light, name, backend, recorder, draws)
        added = Operation("add", tuple(group), image, SUM_OF_THE_LIGHTS, light, name)
        recorder.before(backend, added)
        backend.add_clamped_at_zero(light, image)
        recorder.after(backend, added)
    _draw_all(tail, image, SUM_OF_THE_LIGHTS, backend, recorder, draws)
    return backend.resolve(image)


def _draw_all(steps: Sequence[PassStep], target: TargetT, name: str, backend: Backend[TargetT], recorder: Recorder, draws: Draws) -> None:
    for draw in draws(steps):
        strategy_draw = None if isinstance(draw, tuple) else draw
        operation = Operation("draw", tuple(draw.steps) if strategy_draw else draw, target, name, draw=strategy_draw)
        recorder.before(backend, operation)
        backend.draw(draw, target)
        recorder.after(backend, operation)
