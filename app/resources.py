"""Where the shaders and bundled models are: beside the package in a wheel, at the top of a checkout."""

from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


def resource_dir(name: str) -> Path:
    """`shaders` or `assets`: inside the installed package (the wheel puts them there) or in the checkout."""
    for candidate in (_PACKAGE / name, _PACKAGE.parent / name):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(f"the {name}/ folder is missing from the installation ({_PACKAGE})")


def bundled_model(name: str = "bunny.ply") -> Path:
    return resource_dir("assets") / name


DEFAULT_MODEL = "bunny.ply"


def model_path(path: str | None) -> Path:
    """The user's path, or the bundled default model when none is given."""
    return Path(path) if path else bundled_model(DEFAULT_MODEL)
