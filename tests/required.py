"""A test whose context cannot start (no EGL context, no Xvfb, no node, no Chromium): skipped with
the reason while working, a failure where every test must run. .ci/run sets OIM_REQUIRE_ALL=1, so
CI never passes with tests skipped because a context failed to start."""

from __future__ import annotations

import os
import shutil

import pytest

REQUIRE_ALL = os.environ.get("OIM_REQUIRE_ALL") == "1"


def unavailable(reason: str):
    """Skip the test, or fail it under OIM_REQUIRE_ALL=1; never returns."""
    if REQUIRE_ALL:
        pytest.fail(f"{reason} (OIM_REQUIRE_ALL=1: every test must run, none may be skipped for a missing context)", pytrace=False)
    pytest.skip(reason)


def program(name: str, *other_names: str, why: str) -> str:
    """The path of an installed program (the first of its names found), or unavailable."""
    for candidate in (name, *other_names):
        found = shutil.which(candidate)
        if found:
            return found
    unavailable(f"{name} is not installed: {why}")
