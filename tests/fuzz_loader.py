"""Loader fuzzing: valid files of every format, mutated, must load into a valid model or raise OimError.

The mutations (tests/test_fuzz_loader.py draws them with hypothesis) work on the bytes and, for
the text formats, on the numbers. An input that ever failed is kept in tests/fuzz_corpus/ and
replayed by every test run.

The long run, at least 10,000 inputs in a child process limited to 1 GiB more memory than it
starts with and 10 s per input (a hang or a crash is caught from outside and its input kept):

    nice -n 19 .venv/bin/python tests/fuzz_loader.py --examples 10000
"""

from __future__ import annotations

import argparse
import hashlib
import os
import random
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from functools import lru_cache
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CORPUS = Path(__file__).resolve().parent / "fuzz_corpus"
SECONDS_PER_INPUT = 10
EXTRA_MEMORY_BYTES = 2**30

EXTREME_NUMBERS = [b"nan", b"inf", b"-inf", b"-1", b"0", b"-0", b"1e309", b"1e-320", b"4294967295", b"2147483648",
                   b"99999999999999999999", b"3.4e38", b"0x10", b"1,5", b""]
EXTREME_WORDS = [0xFFFFFFFF, 0x80000000, 0x7FFFFFFF, 0, 1, 0x10000]


@lru_cache(maxsize=1)
def seed_files() -> dict[str, bytes]:
    """Small valid files, one per format and encoding: name -> bytes (the suffix is the format)."""
    import trimesh
    from PIL import Image

    mesh = trimesh.creation.icosphere(subdivisions=1)
    textured = trimesh.creation.box()
    textured.visual = trimesh.visual.TextureVisuals(uv=np.random.default_rng(0).random((len(textured.vertices), 2)),
                                                    image=Image.fromarray(np.full((8, 8, 3), 200, np.uint8)))

    def export(item, file_type, **options) -> bytes:
        data = item.export(file_type=file_type, **options)
        return data if isinstance(data, bytes) else data.encode()

    return {
        "sphere.obj": export(mesh, "obj"),
        "sphere-ascii.ply": export(mesh, "ply", encoding="ascii"),
        "sphere-binary.ply": export(mesh, "ply", encoding="binary"),
        "sphere-ascii.stl": export(mesh, "stl_ascii"),
        "sphere-binary.stl": export(mesh, "stl"),
        "sphere.off": export(mesh, "off"),
        "sphere.glb": export(mesh, "glb"),
        "textured-box.glb": export(textured, "glb"),
    }


def mutate(data: bytes, rnd: random.Random) -> bytes:
    """One to three random edits: bytes changed, inserted, deleted, repeated, cut, numbers or words made extreme."""
    data = bytearray(data)
    for _ in range(rnd.choice((1, 1, 1, 2, 3))):  # mostly one edit, so many inputs get deep into the parser
        if not data:
            data += rnd.randbytes(rnd.randint(1, 64))
        kind = rnd.randrange(8)
        at = rnd.randrange(len(data))
        if kind == 0:  # change a few bytes
            for _ in range(rnd.randint(1, 8)):
                data[rnd.randrange(len(data))] = rnd.randrange(256)
        elif kind == 1:  # insert random bytes
            data[at:at] = rnd.randbytes(rnd.randint(1, 32))
        elif kind == 2:  # delete a slice
            del data[at: at + rnd.randint(1, max(1, len(data) // 4))]
        elif kind == 3:  # repeat a slice
            piece = data[at: at + rnd.randint(1, 256)]
            data[at:at] = piece * rnd.randint(1, 8)
        elif kind == 4:  # cut the file short
            del data[at:]
        elif kind in (5, 6):  # a number made extreme (the text formats, and the glb's JSON)
            numbers = list(re.finditer(rb"-?\d+(\.\d+)?([eE][-+]?\d+)?", bytes(data)))
            if numbers:
                number = rnd.choice(numbers)
                data[number.start(): number.end()] = rnd.choice(EXTREME_NUMBERS)
        else:  # a 32-bit word made extreme (counts and offsets of the binary formats)
            at -= at % 4
            data[at: at + 4] = rnd.choice(EXTREME_WORDS).to_bytes(4, "little")
    return bytes(data)


class UnexpectedFailure(AssertionError):
    pass


def check_input(path: Path) -> str:
    """Load `path`: "loaded" or "refused" when all is well; UnexpectedFailure otherwise."""
    from oim.core.mesh.model import load_model
    from oim.errors import OimError

    try:
        model = load_model(path)
    except OimError as error:
        message = str(error)
        if "\n" in message or str(path) not in message:
            raise UnexpectedFailure(f"the message is not one line naming the file: {message!r}") from None
        return "refused"
    except Exception as error:
        raise UnexpectedFailure(f"{type(error).__name__}: {error}") from error
    problems = []
    with np.errstate(under="ignore"):
        unit_normals = np.allclose(np.linalg.norm(model.normals, axis=1), 1.0, atol=1e-3)
    if not (np.isfinite(model.positions).all() and np.abs(model.positions).max() <= 1 + 1e-5):
        problems.append("positions outside the unit sphere or not finite")
    if len(model.faces) == 0 or model.faces.max() >= len(model.positions):
        problems.append("face indices out of range")
    if not unit_normals:
        problems.append("normals not unit length")
    if problems:
        raise UnexpectedFailure(f"loaded an invalid model: {', '.join(problems)}")
    return "loaded"


def keep_in_corpus(data: bytes, suffix: str, folder: Path = CORPUS) -> Path:
    """The long run keeps a failing input in the corpus; the test suite passes a folder of its own
    (it never writes into the source tree) and names the file in its failure."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{hashlib.sha256(data).hexdigest()[:16]}{suffix}"
    path.write_bytes(data)
    return path


def corpus_files() -> list[Path]:
    return sorted(p for p in CORPUS.glob("*") if p.is_file() and p.suffix and not p.name.startswith("."))


def worker(first: int, count: int, seed: int, current: Path) -> int:
    """Run inputs first .. first+count-1 (each from its own random seed); print one line per failure."""
    import faulthandler

    np.seterr(all="raise")  # as in the test suite: a silent NaN or overflow is a failure too
    names = sorted(seed_files())
    folder = Path(tempfile.mkdtemp(prefix="oim-fuzz-"))
    outcomes = {"loaded": 0, "refused": 0}
    for index in range(first, first + count):
        rnd = random.Random(f"{seed}-{index}")
        name = rnd.choice(names)
        data = mutate(seed_files()[name], rnd)
        path = folder / f"input{Path(name).suffix}"
        path.write_bytes(data)
        shutil.copyfile(path, current.with_suffix(path.suffix))  # what the parent keeps if this process dies
        current.write_text(f"{index} {path.suffix}")
        faulthandler.dump_traceback_later(SECONDS_PER_INPUT, exit=True)  # a hang in C code too
        try:
            outcomes[check_input(path)] += 1
        except UnexpectedFailure as failure:
            kept = keep_in_corpus(data, path.suffix)
            print(f"FAIL input {index} ({name}): {failure} -> {kept.name}", flush=True)
        except MemoryError:
            kept = keep_in_corpus(data, path.suffix)
            print(f"FAIL input {index} ({name}): more than 1 GiB of memory -> {kept.name}", flush=True)
        finally:
            faulthandler.cancel_dump_traceback_later()
    shutil.rmtree(folder, ignore_errors=True)
    print(f"OUTCOMES {outcomes['loaded']} {outcomes['refused']}", flush=True)
    return 0


def _limit_memory() -> None:
    with open("/proc/self/status") as status:
        size = next(int(line.split()[1]) * 1024 for line in status if line.startswith("VmSize"))
    resource.setrlimit(resource.RLIMIT_AS, (size + EXTRA_MEMORY_BYTES + 2**30, resource.RLIM_INFINITY))


def campaign(examples: int, seed: int) -> int:
    """Run `examples` inputs in child processes; a child that dies or hangs loses only its current input."""
    current = Path(tempfile.mkdtemp(prefix="oim-fuzz-current-")) / "current"
    start, failures, index, loaded, refused = time.time(), 0, 0, 0, 0
    env = {**os.environ, "PYTHONPATH": str(ROOT / "app")}
    while index < examples:
        run = subprocess.run([sys.executable, __file__, "--worker", str(index), str(examples - index), str(seed), str(current)],
                             env=env, capture_output=True, text=True)
        failed_lines = [line for line in run.stdout.splitlines() if line.startswith("FAIL")]
        for line in failed_lines:
            print(line, flush=True)
        failures += len(failed_lines)
        for line in run.stdout.splitlines():
            if line.startswith("OUTCOMES"):
                loaded, refused = loaded + int(line.split()[1]), refused + int(line.split()[2])
        if run.returncode == 0:
            break
        # The child died (a crash, the time limit, the memory limit): keep the input it was on.
        died_on, suffix = current.read_text().split()
        data = current.with_suffix(suffix).read_bytes()
        kept = keep_in_corpus(data, suffix)
        last = run.stderr.strip().splitlines()[-1:] or [f"exit code {run.returncode}"]
        print(f"FAIL input {died_on}: the process died or hung ({last[0]}) -> {kept.name}", flush=True)
        failures += 1
        index = int(died_on) + 1
    print(f"{examples} inputs ({loaded} loaded, {refused} refused with one line), {failures} failures, "
          f"{time.time() - start:.0f} s, corpus {len(corpus_files())} files, "
          f"seed {seed}", flush=True)
    return 1 if failures else 0


def main() -> int:
    parser = argparse.ArgumentParser(description="fuzz the model loader with mutated valid files")
    parser.add_argument("--examples", type=int, default=10_000, help="inputs to run (default %(default)s)")
    parser.add_argument("--seed", type=int, default=int(time.time()), help="random seed (default: the time)")
    parser.add_argument("--worker", nargs=4, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        first, count, seed, current = args.worker
        _limit_memory()
        return worker(int(first), int(count), int(seed), Path(current))
    return campaign(args.examples, args.seed)


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    sys.exit(main())
