"""The viewer's background jobs: loading a model (a worker thread; xatlas in its own child
process, as always) and baking its maps (the GPU half on the window's thread, where its GL context
is current; the CPU half on the worker), the recent files, and putting new maps on screen.

ModelJobs is given what it needs (app.py): the GL context (the GPU half of a bake), the state (what
to load, at which size), the messages, the redraw, and `show(prepared, maps)`, which puts the
finished maps on screen (the panes). It keeps only what is in flight.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Any

from oim.errors import OimError
from oim.files import config_path

if TYPE_CHECKING:
    import moderngl

    from oim.gl.bake import OimMaps
    from oim.pipeline import PreparedModel
    from oim.session import ViewerState
    from oim.viewer.parts import Messages, Redraw

RECENT_FILE_NAME = "recent.json"  # File > Open's recent models, in the config folder (oim.files.config_path)


def window_title(model_name: str) -> str:
    """The window names the model, as F3D's and MeshLab's do: in the task bar, among other windows."""
    return f"{model_name} - OIM viewer"


class ModelJobs:
    def __init__(self, ctx: moderngl.Context, state: ViewerState, messages: Messages, redraw: Redraw,
                 show: Callable[[PreparedModel, OimMaps], None], set_title: Callable[[str], None],
                 load_options: dict[str, Any], supersample: bool = False):
        self.ctx, self.state, self.messages, self.redraw = ctx, state, messages, redraw
        self.show, self.set_title = show, set_title
        self.load_options = load_options  # the model options of `oim view`, as `oim shot` takes them
        self.supersample = supersample
        self.worker = ThreadPoolExecutor(max_workers=1, thread_name_prefix="oim-load")
        self.loading: Future[PreparedModel] | None = None
        self.loading_path: str | None = None
        self.baking: Future[OimMaps] | None = None
        self.baking_model: PreparedModel | None = None  # the prepared model whose maps are being baked
        self.queued_open: Callable[[], None] | None = None  # open_model or open_scene, called when the current load ends
        self.recent = read_recent()
        self.colour_for_model = False  # the last model's own base colours turned the eighth pass on

    @property
    def busy(self) -> bool:
        return self.loading is not None or self.baking is not None

    # --- model loading -----------------------------------------------------------------------

    def open_model(self, path: str | None) -> None:
        """Load in the background; the current model stays on screen until the new one is ready."""
        from oim.pipeline import prepare_model

        if self.loading is not None and not self.loading.done():
            self.queued_open = partial(self.open_model, path)  # the newest wish wins; the current load finishes first
            self.messages.status = f"{path or 'the bundled bunny'} opens when the current load is done"
            return
        self.state.model_path, self.state.scene = path, None
        self.loading_path = path or "the bundled bunny"
        self.messages.status = f"loading {self.loading_path}..."
        self.loading = self.worker.submit(prepare_model, path, self.state.model_options(**self.load_options))
        self.redraw.request()

    def open_scene(self, name: str, keep_pitch: bool = False) -> None:
        """keep_pitch: the camera's pitch was chosen for this scene (`oim view --pitch`, a tour step)
        and stays; otherwise the terrain is seen from its own default pitch."""
        from dataclasses import replace as with_fields

        from oim import defaults
        from oim.pipeline import prepare_scene

        if self.loading is not None and not self.loading.done():
            self.queued_open = partial(self.open_scene, name, keep_pitch)
            return
        self.state.scene = name
        self.loading_path = f"the {name} scene"
        self.messages.status = f"making {self.loading_path}..."
        self.loading = self.worker.submit(prepare_scene, name)
        if name == "terrain" and not keep_pitch:  # looking across it, as the original demo did
            self.state.camera = with_fields(self.state.camera, pitch_deg=defaults.TERRAIN_PITCH_DEG)
        self.redraw.request()

    def poll(self) -> None:
        if self.loading is not None and self.loading.done():
            future, self.loading = self.loading, None
            try:
                prepared = future.result()
            except OimError as error:
                self.messages.error = str(error)  # the previous model stays loaded
                self.messages.status = ""
                print(f"oim: error: {error}", file=sys.stderr)  # the terminal hears it too
            except Exception as error:  # a bug, not the user's mistake: still no crash, and it is shown
                self.messages.error = f"{self.loading_path}: unexpected {type(error).__name__}: {error}"
                self.messages.status = ""
            else:
                self.messages.error = ""
                self._remember(prepared.model.path)
                # A model's own base colours are shown as it comes (the eighth pass's checkbox turns them off);
                # what was turned on for the last model's colours goes off again, a choice of the user's or a tour's stays.
                own = prepared.model.base_colour is not None
                if own or self.colour_for_model:
                    self.state.colour_texture = own
                self.colour_for_model = own
                self._start_bake(prepared)
            if self.queued_open is not None:
                queued, self.queued_open = self.queued_open, None
                queued()
            self.redraw.request()
        if self.baking is not None and self.baking.done():
            baked, self.baking = self.baking, None
            try:
                maps = baked.result()
            except Exception as error:
                self.messages.error = f"bake failed: {error}"
            else:
                self._use_maps(self.baking_model, maps)  # the model these maps were baked for
                if self.messages.error.startswith("bake failed"):
                    self.messages.error = ""
            self.messages.status = ""
            self.redraw.request()

    def _start_bake(self, prepared) -> None:
        from oim.core.unwrap.atlas import fallback_notice, map_size_for_atlas
        from oim.gl.bake import rasterise_surface, read_cached_bake
        from oim.pipeline import model_notes

        size, gutter, source = self.state.map_size, prepared.atlas.gutter_uv, prepared.source
        try:
            by_need = prepared.model if self.state.map_size_by_need and source is None else None  # high-to-low: the maps hold the original
            size, size_note = map_size_for_atlas(prepared.atlas, size, prepared.model.path, by_need)
        except OimError as error:
            self.messages.error = str(error)  # the previous model stays loaded
            return
        # What `oim shot` prints as note: lines, in its order: the loader's repairs, the atlas, the map size.
        self.messages.notice = "\n".join((*model_notes(prepared), *(note for note in (fallback_notice(prepared.atlas), size_note) if note)))
        self.messages.facing_note = ""  # measured again on the new model's first settled frame
        cached = read_cached_bake(prepared.model, size, gutter, source, supersample=self.supersample)
        if cached is not None:
            # A bake still running for the model shown before is forgotten: its maps must not
            # arrive later and be put on this model.
            self.baking = None
            self._use_maps(prepared, cached)
            return
        self.messages.status = f"baking {size}x{size} maps" + (" from the original surface..." if source is not None else "...")
        texels, positions = rasterise_surface(self.ctx, prepared.model, size * (2 if self.supersample else 1),
                                              positions=source is not None)  # GPU: this thread
        self.baking_model = prepared
        self.baking = self.worker.submit(finish_bake_off_thread, texels, positions, prepared.model, gutter, source, self.supersample)

    def _use_maps(self, prepared, maps) -> None:
        self.show(prepared, maps)
        self.messages.status = f"{prepared.model.name}: {len(prepared.model.faces):,} faces, {prepared.atlas.source} UVs"
        self.set_title(window_title(prepared.model.name))

    def reload_with_crease(self, shown) -> None:
        """The crease angle decides the normals, hence the atlas and the maps: load the model `shown` again."""
        if shown is not None and shown.model_matrix is None:  # not a built-in scene: it has a file
            self.open_model(shown.model.path)

    def rebake(self, shown) -> None:
        """Bake the maps of the model `shown` again (a new map size)."""
        if shown is not None and self.baking is None:
            self._start_bake(shown)

    def close(self) -> None:
        self.worker.shutdown(wait=False, cancel_futures=True)

    def _remember(self, path: str) -> None:
        if "assets" in Path(path).parts and Path(path).name == "bunny.ply":
            return
        self.recent = [path] + [p for p in self.recent if p != path][:9]
        try:
            recent_file = config_path(RECENT_FILE_NAME)
            recent_file.parent.mkdir(parents=True, exist_ok=True)
            recent_file.write_text(json.dumps(self.recent))
        except OSError:
            pass


def read_recent() -> list[str]:
    try:
        recent = json.loads(config_path(RECENT_FILE_NAME).read_text())
        return [p for p in recent if isinstance(p, str)][:10] if isinstance(recent, list) else []
    except (OSError, ValueError, RecursionError):  # unreadable, not UTF-8, not JSON, nested too deep
        return []


def finish_bake_off_thread(texels, positions, model, gutter_uv, source, supersample=False):
    """The CPU half of a bake, on the worker: the rays of a high-to-low transfer, the 2 x 2 average
    of a supersampled bake, dilation, cache."""
    from oim.gl.bake import average_2x2, finish_bake, transfer_rasterised

    misses = None
    if source is not None:
        texels, misses = transfer_rasterised(texels, positions, model, source)
    if supersample:
        texels = average_2x2(texels)
    return finish_bake(texels, model, gutter_uv, True, source, transfer_misses=misses, supersample=supersample)
