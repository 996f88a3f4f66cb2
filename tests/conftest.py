"""Test tiers: pure (always), GL on EGL (skipped with the reason when no context can be made, a
failure under OIM_REQUIRE_ALL=1 as .ci/run sets it: tests/required.py)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))  # for tests/scenes.py

from required import program, unavailable  # noqa: E402 (tests/ is on the path from the line above)

np.seterr(all="raise")  # a silent NaN or overflow anywhere fails the test that caused it


@pytest.fixture(autouse=True, scope="session")
def _private_cache(tmp_path_factory):
    """Every test run gets an empty atlas cache, so no test depends on what an earlier run left."""
    mp = pytest.MonkeyPatch()
    mp.setenv("OIM_CACHE_DIR", str(tmp_path_factory.mktemp("oim-cache")))
    yield
    mp.undo()


_SESSION_CONTEXT = []  # gl_ctx's context, once made


@pytest.fixture(scope="session")
def gl_ctx():
    from oim.errors import OimError
    from oim.gl.context import create_headless_context

    try:
        ctx = create_headless_context()
    except OimError as error:
        unavailable(f"no OpenGL context: {error}")
    _SESSION_CONTEXT.append(ctx)
    yield ctx
    _SESSION_CONTEXT.clear()
    ctx.release()


@pytest.fixture(autouse=True)
def _session_context_current_again():
    """A test that runs `oim` in this process makes and releases a context of its own, and EGL
    keeps a released context alive while it is current: later tests drew into that one, and the
    programs gl_ctx keeps (oim.gl.programs) are not there. gl_ctx's is made current again."""
    yield
    for ctx in _SESSION_CONTEXT:
        ctx.__enter__()  # eglMakeCurrent; moderngl keeps no stack to undo


@pytest.fixture(autouse=True)
def _gl_errors_clean(request):
    """GL tests must leave no GL error behind (as moderngl's own tests check)."""
    yield
    if "gl_ctx" in request.fixturenames:
        ctx = request.getfixturevalue("gl_ctx")
        assert ctx.error == "GL_NO_ERROR"


@pytest.fixture(scope="session")
def node():
    return program("node", why="plan.js, the live page's plan, is checked in node (apt-get install nodejs)")


@pytest.fixture(scope="session")
def chromium():
    return program("chromium", "chromium-browser", why="the live page's canvas is checked in a real browser (apt-get install chromium)")


def pytest_collection_modifyitems(items):
    """A test in a real window (the Xvfb `display` fixture) or a real browser (`chromium`) is slow:
    seconds each, out of the quick lane."""
    for item in items:
        if {"display", "chromium"} & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.slow)
