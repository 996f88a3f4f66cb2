"""Test tiers: pure (always), GL on EGL (skipped with the reason when no context can be made)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))  # for tests/scenes.py

np.seterr(all="raise")  # a silent NaN or overflow anywhere fails the test that caused it


@pytest.fixture(autouse=True, scope="session")
def _private_cache(tmp_path_factory):
    """Every test run gets an empty atlas cache, so no test depends on what an earlier run left."""
    mp = pytest.MonkeyPatch()
    mp.setenv("OIM_CACHE_DIR", str(tmp_path_factory.mktemp("oim-cache")))
    yield
    mp.undo()


@pytest.fixture(scope="session")
def gl_ctx():
    from app.errors import OimError
    from app.gl.context import create_headless_context

    try:
        ctx = create_headless_context()
    except OimError as error:
        pytest.skip(f"no OpenGL context: {error}")
    yield ctx
    ctx.release()


@pytest.fixture(autouse=True)
def _gl_errors_clean(request):
    """GL tests must leave no GL error behind (as moderngl's own tests check)."""
    yield
    if "gl_ctx" in request.fixturenames:
        ctx = request.getfixturevalue("gl_ctx")
        assert ctx.error == "GL_NO_ERROR"
