#!/usr/bin/env bash
# Cost of the pose-to-motion pipeline (evaluator/examples/bench_pipeline.rs):
# median wall time to convert a motion (default: models/motions/kick.toml) into
# a balanced 2 ms trajectory, single thread, release build.
# Usage: scripts/bench_pipeline.sh [MOTION.toml] [REPEATS]
set -euo pipefail
cd "$(dirname "$0")/.."
cargo run --quiet --release -p hoap-pipeline --example bench_pipeline -- "$@"
