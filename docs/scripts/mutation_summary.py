"""Summarise a mutmut 3 run: mutants per file and verdict, the kill rate, and the survivors.

    python docs/scripts/mutation_summary.py [MUTANTS_DIR] [FILE ...]

MUTANTS_DIR: build/mutation/mutants by default (docs/scripts/mutation.sh runs mutmut in that
staging tree). FILE: only these files (executor.py, maps.py ...), for a run of some files only.
mutmut records each mutant's exit code in mutants/oim/core/.../<file>.meta: 1 the tests failed (killed),
0 they passed (survived), a negative signal number or 36 the time limit (an infinite loop: counted
as killed, as mutmut does), 33 no test reaches the function.
"""

from __future__ import annotations

import json
import sys
from collections import Counter
from pathlib import Path

VERDICTS = {1: "killed", 0: "survived", 33: "no tests", 34: "skipped", 36: "timeout", -24: "timeout", -9: "timeout",
            24: "timeout", 152: "timeout", None: "not run"}


def metas(mutants: Path, files: list[str] | None = None) -> list[Path]:
    """The .meta files of the mutated files under mutants/oim (every one, or those named)."""
    found = sorted(mutants.glob("oim/**/*.py.meta"))
    return [meta for meta in found if not files or meta.name[:-5] in files]


def summarise(mutants: Path, files: list[str] | None = None) -> int:
    total: Counter = Counter()
    survivors = []
    for meta in metas(mutants, files):
        codes = json.loads(meta.read_text())["exit_code_by_key"]
        verdicts = Counter(VERDICTS.get(code, f"exit {code}") for code in codes.values())
        total += verdicts
        print(f"{meta.name[:-5]:<14} {len(codes):4} mutants  " + "  ".join(f"{k} {v}" for k, v in sorted(verdicts.items())))
        survivors += [name for name, code in codes.items() if code == 0]
    tested = total["killed"] + total["timeout"] + total["survived"]
    rate = 100.0 * (total["killed"] + total["timeout"]) / tested if tested else 0.0
    print(f"all            {sum(total.values()):4} mutants  killed {total['killed']}  timeout {total['timeout']}  "
          f"survived {total['survived']}  not reached {total['no tests']}  kill rate {rate:.1f} %")
    for name in survivors:
        print("survived:", name)
    return 0


if __name__ == "__main__":
    sys.exit(summarise(Path(sys.argv[1] if len(sys.argv) > 1 else "build/mutation/mutants"), sys.argv[2:]))
