"""What the interface (ui.py) needs of the viewer's shell (app.py's Viewer), declared: its parts,
the window, and the actions the panel shares with the keys. A Protocol, so that ui.py depends on
this list and not on app.py, which builds the interface (no import cycle)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Protocol

if TYPE_CHECKING:
    import moderngl

    from oim.session import ViewerState
    from oim.viewer.fit import FitCheck
    from oim.viewer.jobs import ModelJobs
    from oim.viewer.panes import PaneRenderer
    from oim.viewer.parts import Messages


class InterfaceFlags(Protocol):
    """The interface's own state that the panel reads and sets (ui.py's ViewerUI)."""

    show_help: bool
    close_popups: bool
    map_window_layout: tuple[Any, ...] | None
    fit: FitCheck | None


class ViewerShell(Protocol):
    @property
    def state(self) -> ViewerState: ...

    @property
    def panes(self) -> PaneRenderer: ...

    @property
    def jobs(self) -> ModelJobs: ...

    @property
    def messages(self) -> Messages: ...

    @property
    def ui(self) -> InterfaceFlags: ...

    @property
    def window(self) -> Any: ...  # moderngl-window's glfw Window: size, buffer_size

    @property
    def ctx(self) -> moderngl.Context: ...

    @property
    def frame_ms(self) -> float: ...

    @property
    def ui_scale(self) -> float: ...

    def pane_rects(self) -> list[tuple[int, int, int, int]]: ...

    def rebake(self) -> None: ...

    def reload_with_crease(self) -> None: ...
