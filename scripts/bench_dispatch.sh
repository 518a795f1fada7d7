#!/usr/bin/env bash
# bench_dispatch.sh: round-trip dispatch cost per job with a null evaluation,
# iceoryx2 process pool vs in-process rayon threads, then the same null job
# through Python's multiprocessing.Pool, side by side.
#
# Prints, for each: the per-job cost with many jobs in flight (batch wall time
# / jobs, median and p99 over the batches) and the latency of a one-job round
# trip (median and p99). Target: pool per-job dispatch < 50 us median.
#
# usage: scripts/bench_dispatch.sh [evaluators=2] [in_flight=4]
# env:   JOBS (20000), REPS (15), ROUND_TRIPS (5000), ZENOH_JOBS (5000),
#        ZENOH_ROUND_TRIPS (1000), CARGO_TARGET_DIR
# Run it on a quiet machine: other processes on the cores distort every number.
set -euo pipefail
cd "$(dirname "$0")/.."
E=${1:-2}
K=${2:-4}
JOBS=${JOBS:-20000}
REPS=${REPS:-15}
ROUND_TRIPS=${ROUND_TRIPS:-5000}
TARGET=${CARGO_TARGET_DIR:-target}
cargo build --release -q -p hoap-evaluator -p hoap-coordinator --bin hoap-evaluator --example bench_pool
echo "== hoap-evo: iceoryx2 pool vs threads ($(nproc) cores)"
"$TARGET/release/examples/bench_pool" dispatch --evaluators "$E" --in-flight "$K" \
    --jobs "$JOBS" --reps "$REPS" --round-trips "$ROUND_TRIPS"
echo
echo "== hoap-evo: zenoh on loopback (remote evaluators) vs the iceoryx2 pool"
"$TARGET/release/examples/bench_pool" dispatch-zenoh --evaluators "$E" --in-flight "$K" \
    --jobs "${ZENOH_JOBS:-5000}" --reps "$REPS" --round-trips "${ZENOH_ROUND_TRIPS:-1000}"
echo
echo "== peer baseline: Python multiprocessing.Pool ($(python3 --version 2>&1))"
python3 scripts/bench_python_pool.py --workers "$E" --jobs "$JOBS" --reps "$REPS" --round-trips "$ROUND_TRIPS"
