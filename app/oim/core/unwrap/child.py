"""How the xatlas child is started: one command line for the unwrap (atlas.py) and the prestarted child."""

from __future__ import annotations

import sys


def worker_command(*arguments) -> list[str]:
    """The xatlas child's command line: `MESH.npz ATLAS.npz`, or `--stdin` for a prestarted one."""
    return [sys.executable, "-m", "oim.core.unwrap.worker", *map(str, arguments)]
