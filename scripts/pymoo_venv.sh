#!/usr/bin/env bash
# Makes the venv with pymoo that scripts/pymoo_nsga2.py and the indicator
# check (scripts/check_indicators.sh) run in, and prints its python.
#
#   python=$(scripts/pymoo_venv.sh)
#
# The venv is target/pymoo-venv (CARGO_TARGET_DIR's), reused while the pinned
# versions below stay the same, else made again from PyPI. Needs python3 with
# venv (Debian: python3-venv) and access to PyPI; HOAP_PYTHON picks another
# interpreter. Messages go to stderr; exit 1 if the venv cannot be made.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
python="${HOAP_PYTHON:-python3}"
requirements="numpy==1.26.4 scipy==1.13.1 pymoo==0.6.1.3"
target="${CARGO_TARGET_DIR:-$root/target}"
venv="$target/pymoo-venv"
if [ "$(cat "$venv/.requirements" 2>/dev/null)" != "$requirements" ]; then
  echo "making $venv ($requirements)" >&2
  rm -rf "$venv"
  mkdir -p "$target"
  "$python" -m venv "$venv" >&2 || {
    echo "$python -m venv failed: install python3-venv (Debian) or set HOAP_PYTHON" >&2
    exit 1
  }
  # shellcheck disable=SC2086
  "$venv/bin/pip" install -q --disable-pip-version-check $requirements >&2 || {
    echo "pip could not install $requirements (is PyPI reachable?)" >&2
    exit 1
  }
  echo "$requirements" >"$venv/.requirements"
fi
echo "$venv/bin/python"
