#!/usr/bin/env bash
# This project's hypervolume and IGD+ against pymoo's HV and IGDPlus.
#
#   scripts/check_indicators.sh                 run the check (through its cargo test)
#   scripts/check_indicators.sh CASES RESULTS   compare RESULTS (the Rust values, JSON)
#                                               with pymoo on CASES (JSON)
#
# The second form is what coordinator/tests/indicators_reference.rs runs: it
# writes point sets of every benchmark problem and short pymoo runs
# (scripts/pymoo_nsga2.py) with this project's values on them, and this
# script recomputes them with pymoo (scripts/check_indicators.py) in the venv
# of scripts/pymoo_venv.sh (target/pymoo-venv, pinned versions, from PyPI),
# exiting 1 on any difference above 1e-9.
# Needs python3 with venv (Debian: python3-venv); HOAP_PYTHON picks another.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
if [ $# -eq 0 ]; then
  cd "$root"
  exec cargo test --release -q -p hoap-coordinator --test indicators_reference
fi
[ $# -eq 2 ] || { echo "usage: $0 [CASES.json RESULTS.json]" >&2; exit 2; }
python="$("$root/scripts/pymoo_venv.sh")"
exec "$python" "$root/scripts/check_indicators.py" "$1" "$2"
