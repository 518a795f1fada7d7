#!/usr/bin/env bash
# What a genome scored on K robots costs against one plan plus K simulations
# (evaluator/tasks/examples/bench_robots.rs; docs/robots.md).
# Usage: scripts/bench_robots.sh [K] [ROUNDS]
set -euo pipefail
cd "$(dirname "$0")/.."
cargo run --quiet --release -p hoap-tasks --example bench_robots -- "$@"
