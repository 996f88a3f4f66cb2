"""PyGLM's compiled module (`pyglm.glm`), loaded without the `pyglm` package's __init__.

That __init__ also imports pyglm.glm_typing, type aliases for editors built from `typing` unions
at import time: 40 to 80 ms of every `oim shot`'s start-up (python -X importtime), for names this
program never uses. The extension module itself needs nothing from the package, so it is loaded
from the package's folder directly and registered as `pyglm.glm`, where a later `import pyglm`
(moderngl-window's, in the viewer) finds it. Where the package is laid out otherwise, the plain
import is used.
"""

from __future__ import annotations

import importlib.machinery
import importlib.util
import sys
from pathlib import Path


def _load():
    loaded = sys.modules.get("pyglm.glm")
    if loaded is not None:
        return loaded
    package = importlib.util.find_spec("pyglm")  # finds the folder; runs nothing
    for folder in (package.submodule_search_locations or []) if package else []:
        for suffix in importlib.machinery.EXTENSION_SUFFIXES:
            path = Path(folder) / f"glm{suffix}"
            if not path.is_file():
                continue
            spec = importlib.util.spec_from_file_location("pyglm.glm", path)
            if spec is None or spec.loader is None:  # not for a file that is there; the types say it may be
                continue
            module = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(module)
            sys.modules["pyglm.glm"] = module
            return module
    from pyglm import glm as module

    return module


glm = _load()
