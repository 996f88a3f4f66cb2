"""An xatlas child started before the mesh is known (a cold `oim shot` overlaps its start with loading).

The child (`python -m app.core.unwrap_worker --stdin`) spends a quarter of a second starting
Python and importing numpy and xatlas; started first, that happens on the other core while this
process imports trimesh and reads the file. It then waits on its standard input for the request.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


class PrestartedUnwrap:
    """One child, used at most once (`run`), ended by `cancel` if it was not needed."""

    def __init__(self) -> None:
        from app.core.atlas import _worker_command  # one command line for every way xatlas runs

        self.process = subprocess.Popen(_worker_command("--stdin"), cwd=ROOT,
                                        stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)

    def run(self, request: Path, answer: Path, timeout_s: float) -> tuple[int, bytes]:
        """Unwrap `request` into `answer`: the child's exit status and standard error, as subprocess.run gives them.
        Raises subprocess.TimeoutExpired (the child killed) after `timeout_s`."""
        try:
            _, stderr = self.process.communicate(f"{request}\t{answer}\n".encode(), timeout=timeout_s)
        except subprocess.TimeoutExpired:
            self.cancel()
            raise
        return self.process.returncode, stderr

    def cancel(self) -> None:
        if self.process.poll() is None:
            self.process.kill()
        self.process.communicate()  # reap it and close the pipes
