#!/usr/bin/env bash
# How far one coordinator scales (docs/figures.md): the null task sleeping S
# microseconds per job, so that evaluators cost no CPU, with 8, 32 and 128
# evaluators over the iceoryx2 pool and over zenoh on loopback; jobs per
# second against what the evaluators could take, and the coordinator's CPU
# per job. Usage: scripts/bench_scaling.sh [EVALUATORS=8,32,128] [SLEEP_US=20000]
set -euo pipefail
cd "$(dirname "$0")/.."
TARGET=${CARGO_TARGET_DIR:-target}
cargo build --release -q -p hoap-evaluator -p hoap-coordinator --bin hoap-evaluator --example bench_pool
echo "CPU: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores"
"$TARGET/release/examples/bench_pool" scaling --evaluators "${1:-8,32,128}" --sleep-us "${2:-20000}"
