#!/usr/bin/env bash
# Ranking time against the population size, MOGA and NSGA-II on ZDT1 (see
# coordinator/examples/bench_ranking.rs). Usage: scripts/bench_ranking.sh [--dtlz2] [N...]
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p hoap-coordinator --example bench_ranking
"${CARGO_TARGET_DIR:-target}/release/examples/bench_ranking" "$@"
