#!/usr/bin/env bash
# Simulation benchmark: CPU seconds per kick evaluation and simulation steps
# per second (single thread, early stopping on falls on), for the default 4
# solver iterations and for 2. Usage: scripts/bench_sim.sh [RUNS]
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:-5}"
cargo build --release -p hoap-evaluator --example bench_sim
bin="${CARGO_TARGET_DIR:-target}/release/examples/bench_sim"
for it in 4 2; do
  "$bin" "$runs" "$it"
  echo
done
