#!/usr/bin/env bash
# Mutation testing with mutmut 3 (pip install -e ".[test,mutation]"), in parts.
# The parts (modules and the tests run against them) are in pyproject.toml: [tool.mutmut]
# is the "core" part and holds the settings every part shares; the others are
# [tool.fcs_design.mutation.PART]. Each part runs in its own folder, mutation-runs/PART
# (a fresh copy of the package and tests; mutmut's verdicts cached in its mutants/, so a
# part resumes), niced so that it leaves the machine usable. Not run in CI.
#
#   benchmarks/mutation.sh                 # the core part
#   benchmarks/mutation.sh PART            # one part (benchmarks/mutation_parts.py list)
#   benchmarks/mutation.sh PART --fresh    # throw that part's cache away first
#
# Writes benchmarks/results/mutation_score_PART.txt (killed / total per module) and leaves
# the survivors browsable with `cd mutation-runs/PART && mutmut results` / `mutmut show NAME`.
set -euo pipefail
cd "$(dirname "$0")/.."
part="${1:-core}"
folder="$(python benchmarks/mutation_parts.py setup "$part")"
if [[ "${2:-}" == "--fresh" ]]; then rm -rf "$folder/mutants"; fi
export MPLBACKEND=Agg
(cd "$folder" && nice -n "${MUTMUT_NICE:-19}" python -m mutmut run --max-children "${MUTMUT_CHILDREN:-2}") || true
python benchmarks/mutation_score.py --folder "$folder" | tee "benchmarks/results/mutation_score_$part.txt"
