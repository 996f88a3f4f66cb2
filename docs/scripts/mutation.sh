#!/usr/bin/env bash
# Mutation testing of the GL-free core that decides and checks the OIM arithmetic:
# app/oim/core/lighting/passes.py, emulate.py, precision.py, executor.py, sampling.py, maps.py, probe.py
# app/oim/core/lighting/draw_kinds.py, app/oim/core/metrics.py and the viewer's GL-free fit.py, parts.py, keymap.py,
# tour_values.py (configuration: [tool.mutmut] in pyproject.toml). mutmut mutates those files
# one change at a time and runs only the tests that reach the changed function, chosen from the
# fast pure tests. Survivors and why they are left: docs/mutation.md. Two tiers: mutmut runs every
# mutant against the fast pure tests, then docs/scripts/mutation_gl_tier.py runs the survivors
# against the GL tests that cover these files (with them in mutmut's own selection every mutant
# of the plan renders, which took hours). Not in .ci/run.
#
# mutmut names a mutant after its file's path (app/oim/core/... gives app.oim.core...) and activates it
# only in a module of that __name__, but the tests import the package as oim. So it runs in a
# staging tree, build/mutation/, where the package folder is oim/ (a copy of app/oim/) and
# mutmut's mutants/ are imported before the
# editable install. The stage is copied afresh each time (times kept, so a resumed run is not
# made anew); its mutants/ are kept.
#
#   docs/scripts/mutation.sh                                  # every file (resumes an interrupted run)
#   docs/scripts/mutation.sh "oim.core.lighting.executor*"    # the mutants of one file (mutmut's selection)
#   GL_TIER=0 docs/scripts/mutation.sh ...                    # tier 1 only
#   .venv/bin/mutmut show NAME                                # the diff of one mutant (in build/mutation/)
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$PWD
.venv/bin/pip install -q 'mutmut>=3.3'
stage=build/mutation
rm -rf "$stage/oim" "$stage/tests"
mkdir -p "$stage"
cp -a app/oim "$stage/oim"
cp -a tests "$stage/tests"
cp -a pyproject.toml README.md "$stage/"  # README.md: tests/test_project.py checks the key map against its table
find "$stage/oim" "$stage/tests" -name __pycache__ -prune -exec rm -rf {} +
cd "$stage"
# llvmpipe on one thread: mutmut's time limit counts CPU seconds, and a rasteriser thread per core
# would spend them several times as fast as the wall clock.
export LP_NUM_THREADS=1
export OIM_CACHE_DIR="$PWD/mutants/.oim-cache"
nice -n 10 "$root/.venv/bin/mutmut" run --max-children "${JOBS:-1}" "$@" > mutants-run.log 2>&1 || { tail -c 2000 mutants-run.log; exit 1; }
"$root/.venv/bin/python" "$root/docs/scripts/mutation_summary.py" mutants
[ "${GL_TIER:-1}" = 0 ] || "$root/.venv/bin/python" "$root/docs/scripts/mutation_gl_tier.py" mutants
