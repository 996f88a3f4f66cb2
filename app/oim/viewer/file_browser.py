"""File > Open without zenity or kdialog: a small file browser drawn with plain imgui widgets.

imgui-bundle's portable file dialogs only drive the desktop's own tools (zenity, kdialog, ...), and
its ImFileDialog binding (`im_file_dialog`) needs texture callbacks for its icons that the Python
binding does not expose for a custom renderer such as ours, so the fallback is this browser:
folders first, then the model files the loader reads, a recent-files list, and the folder it was
last in, remembered across runs. The listing (`FileBrowser.listing`) is GL-free and tested apart.
"""

from __future__ import annotations

import json
import shutil
from dataclasses import dataclass, field
from pathlib import Path

from oim.core.mesh.model import MODEL_EXTENSIONS
from oim.files import config_path

NATIVE_DIALOG_TOOLS = ("zenity", "kdialog", "matedialog", "qarma")  # what portable_file_dialogs runs on Linux
STATE_FILE_NAME = "file-browser.json"  # the folder it was last in, in the config folder (oim.files.config_path)
WINDOW_TITLE = "Open a model"


def native_dialog_available() -> bool:
    return any(shutil.which(tool) for tool in NATIVE_DIALOG_TOOLS)


@dataclass
class FileBrowser:
    folder: Path = field(default_factory=Path.cwd)
    is_open: bool = False
    show_all_files: bool = False
    selected: Path | None = None
    problem: str = ""  # why the folder cannot be listed, shown in the window
    state_file: Path = field(default_factory=lambda: config_path(STATE_FILE_NAME))
    extensions: tuple[str, ...] = MODEL_EXTENSIONS  # what it lists: models, or "toml" for a tour
    for_tour: bool = False

    @classmethod
    def remembered(cls, state_file: Path | None = None) -> FileBrowser:
        """The browser in the folder it was last in (the current folder the first time)."""
        state_file = state_file or config_path(STATE_FILE_NAME)
        try:
            folder = Path(json.loads(state_file.read_text())["folder"])
        except (OSError, ValueError, KeyError, TypeError):
            folder = Path.cwd()
        return cls(folder=folder if folder.is_dir() else Path.cwd(), state_file=state_file)

    def open(self, extensions: tuple[str, ...] = MODEL_EXTENSIONS, for_tour: bool = False) -> None:
        self.is_open, self.selected, self.extensions, self.for_tour = True, None, tuple(extensions), for_tour

    def enter(self, folder: Path) -> None:
        self.folder, self.selected = folder.resolve(), None
        try:
            self.state_file.parent.mkdir(parents=True, exist_ok=True)
            self.state_file.write_text(json.dumps({"folder": str(self.folder)}))
        except OSError:
            pass  # a read-only config folder only costs the memory of the folder

    def listing(self) -> tuple[list[Path], list[Path]]:
        """Sub-folders and model files of the current folder, each sorted by name (hidden ones left out)."""
        try:
            entries = [entry for entry in self.folder.iterdir() if not entry.name.startswith(".")]
            self.problem = ""
        except OSError as error:
            self.problem = f"{self.folder}: {error.strerror or error}"
            return [], []
        folders = sorted((e for e in entries if e.is_dir()), key=lambda e: e.name.lower())
        files = sorted((e for e in entries if e.is_file() and (self.show_all_files or e.suffix.lower().lstrip(".") in self.extensions)),
                       key=lambda e: e.name.lower())
        return folders, files

    def choose(self, path: Path) -> str:
        self.is_open = False
        self.enter(path.parent)
        return str(path)


def draw_file_browser(viewer) -> None:
    """The browser's window, when open; a chosen file is opened in the viewer (one call from ui.draw)."""
    from imgui_bundle import imgui

    browser: FileBrowser = viewer.file_browser
    if not browser.is_open:
        return
    scale = viewer.ui_scale
    imgui.set_next_window_size((620 * scale, 460 * scale), imgui.Cond_.first_use_ever)
    title = "Open a tour" if browser.for_tour else WINDOW_TITLE
    visible, is_open = imgui.begin(f"{title}###file-browser", browser.is_open)
    browser.is_open = bool(is_open)
    chosen = None
    if visible:
        if imgui.button("Up") and browser.folder.parent != browser.folder:
            browser.enter(browser.folder.parent)
        imgui.same_line()
        imgui.text(str(browser.folder))
        _, browser.show_all_files = imgui.checkbox("show all files", browser.show_all_files)
        imgui.same_line()
        imgui.text_disabled(("tours: " if browser.for_tour else "models: ") + " ".join(f".{ext}" for ext in browser.extensions))
        folders, files = browser.listing()
        if browser.problem:
            imgui.text_colored((1.0, 0.45, 0.4, 1.0), browser.problem)
        recent = [] if browser.for_tour else [Path(p) for p in viewer.jobs.recent]
        list_height = imgui.get_content_region_avail()[1] - (imgui.get_frame_height_with_spacing() * (2 + min(len(recent), 5)))
        imgui.begin_child("entries", (0, max(list_height, 80 * scale)), imgui.ChildFlags_.borders)
        for folder in folders:
            if imgui.selectable(f"[{folder.name}]", False, imgui.SelectableFlags_.allow_double_click)[0]:
                browser.enter(folder)
        for file in files:
            clicked = imgui.selectable(file.name, browser.selected == file, imgui.SelectableFlags_.allow_double_click)[0]
            if clicked:
                browser.selected = file
                if imgui.is_mouse_double_clicked(0):
                    chosen = browser.choose(file)
        imgui.end_child()
        if imgui.button("Open") and browser.selected is not None:
            chosen = browser.choose(browser.selected)
        imgui.same_line()
        if imgui.button("Cancel"):
            browser.is_open = False
        if recent:
            imgui.text_disabled("recent files")
            for path in recent[:5]:
                if imgui.selectable(str(path), False)[0]:
                    chosen = browser.choose(path)
    imgui.end()
    if chosen is not None:
        (viewer.tour.open_file if browser.for_tour else viewer.open_model)(chosen)
