#!/usr/bin/env bash
# bench_throughput.sh: throughput of a real evaluation with 1..E evaluators,
# iceoryx2 process pool vs in-process rayon threads, the parallel efficiency
# rate(E) / (E x rate(1)) and the pool's dispatch overhead as a fraction of
# the evaluation time. Targets: efficiency >= 95% with 2 evaluators on 2
# cores; overhead < 0.5% of the evaluation time.
#
# The task: TASK=kick or TASK=sit (the built-in motion's seed genome, so every
# job simulates the whole motion), TASK=null (default) busy-waiting SPIN_US
# microseconds per evaluation (default 500000 = 0.5 s), or any task file
# (hoap_protocol::wire format) given as TASK_FILE.
#
# usage: scripts/bench_throughput.sh [max_evaluators=2]
# env:   TASK (null), SPIN_US (500000), TASK_FILE, JOBS_PER_EVALUATOR (20), CARGO_TARGET_DIR
# Needs the cores to itself: anything else running lowers the efficiency.
set -euo pipefail
cd "$(dirname "$0")/.."
E=${1:-2}
TARGET=${CARGO_TARGET_DIR:-target}
cargo build --release -q -p hoap-evaluator -p hoap-coordinator --bin hoap-evaluator --example bench_pool
ARGS=(throughput --max-evaluators "$E" --jobs-per-evaluator "${JOBS_PER_EVALUATOR:-20}")
if [[ -n "${TASK_FILE:-}" ]]; then
    ARGS+=(--task-file "$TASK_FILE")
else
    ARGS+=(--task "${TASK:-null}" --spin-us "${SPIN_US:-500000}")
fi
"$TARGET/release/examples/bench_pool" "${ARGS[@]}"
