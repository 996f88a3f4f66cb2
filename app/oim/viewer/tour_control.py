"""The tour as the viewer runs it: the player, the keys' actions, and what a step needs from the viewer."""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

from oim.errors import OimError

if TYPE_CHECKING:
    from oim.gl.modes import Frame
    from oim.pipeline import PreparedModel
    from oim.session import ViewerState
    from oim.tour.player import TourPlayer
    from oim.tour.steps import Tour
    from oim.viewer.panes import PaneRenderer
    from oim.viewer.parts import Messages, Redraw


class TourJobs(Protocol):
    """What a step that loads or bakes asks of the jobs (jobs.py's ModelJobs)."""

    def open_model(self, path: str | None) -> None: ...

    def open_scene(self, name: str, keep_pitch: bool = False) -> None: ...

    def rebake(self, shown: PreparedModel | None) -> None: ...


class ViewerTour:
    """The tour's part of the viewer, given what a step acts on: the state, the messages, the redraw,
    the jobs (a step that loads or bakes) and the panes (what the step measures)."""

    def __init__(self, state: ViewerState, messages: Messages, redraw: Redraw, jobs: TourJobs, panes: PaneRenderer):
        self.state, self.messages, self.redraw, self.jobs, self.panes = state, messages, redraw, jobs, panes
        self.player: TourPlayer | None = None  # while a tour is on
        # The step's figures beyond the pane errors, measured on the live frame (tour_values.py),
        # and the maps and state version they were measured with.
        self.measured: dict[str, str] = {}
        self.measured_for: tuple[object, int] = (None, -1)

    @property
    def moving(self) -> bool:
        return self.player is not None and self.player.transition is not None

    def start(self, tour: Tour | None = None) -> None:
        """Start a tour (the bundled one by default) at its first step; a bad file is a message."""
        from oim.tour.player import TourPlayer
        from oim.tour.steps import load_tour

        try:
            tour = tour if tour is not None else load_tour()
        except OimError as error:
            self.messages.error = str(error)  # the viewer keeps running, with the tour it had
            return
        self.player = TourPlayer(tour, self.state, self._do_effects, self._drawn_pass_count)
        self.player.go_to(0)
        self.redraw.request()

    def open_file(self, path: str) -> None:
        from oim.tour.steps import load_tour

        try:
            self.start(load_tour(path))
        except OimError as error:
            self.messages.error = str(error)

    def stop(self) -> None:
        """Leave the tour: the view the user had before it comes back (model, camera, lights, options)."""
        if self.player is not None:
            effects = self.player.leave()
            self.player = None
            self._do_effects(effects)
        self.state.changed()

    def _playing(self) -> TourPlayer:
        """The player, for the keys and buttons that are offered only while a tour is on."""
        assert self.player is not None, "no tour is on"
        return self.player

    def next(self) -> None:
        self._playing().next()
        self.redraw.request()

    def back(self) -> None:
        self._playing().back()
        self.redraw.request()

    def go_to(self, index: int) -> None:
        self._playing().go_to(index)
        self.redraw.request()

    def advance(self, seconds: float) -> None:
        if self.player is not None:
            self.player.advance(seconds)

    def _do_effects(self, effects: set[str]) -> None:
        """What a step's settings need beyond the state: load, bake, swap the maps' storage."""
        from oim.tour.player import REBAKE, RELOAD, RESTORE_MAPS

        state = self.state
        if RELOAD in effects:  # the new model is baked at the state's size, precision and filtering
            # The camera is the step's (or the user's), as on the exported page: the scene's default pitch is not imposed.
            self.jobs.open_scene(state.scene, keep_pitch=True) if state.scene else self.jobs.open_model(state.model_path)
        elif REBAKE in effects:
            self.jobs.rebake(self.panes.prepared)
        elif RESTORE_MAPS in effects:
            self.panes.apply_precision_and_filtering()

    def _drawn_pass_count(self) -> int:
        if self.panes.scene is None:
            return 6
        return len([step for step in self.panes.current_frame()[1] if step.drawn])

    def measure(self, frame: Frame, rendered: dict) -> None:
        """The figures the step's equation asks for that this frame can give, once the picture settles."""
        from oim.viewer.tour_values import frame_values, needed_values

        panes = self.panes
        step = self.player.step if self.player is not None else None
        needed = needed_values(step)
        maps, version = self.measured_for
        if not needed or (maps is panes.maps and version == self.state.version):
            return
        if self.redraw.settling():  # moving: measured when it stops, as the pane errors
            self.redraw.request(1)
            return
        self.measured = frame_values(panes, frame, rendered, needed)
        self.measured_for = (panes.maps, self.state.version)
