#!/usr/bin/env bash
# Throughput of many runs: RUNS runs (seeds 1..RUNS) one after another, each
# with its own pool of evaluators sized to the cores, against the same runs
# JOBS at once, each with its own pool of cores / JOBS evaluators (so the
# evaluators still number the cores). Prints the wall and CPU time of each
# way, runs per minute and the speed-up, and checks that every run's
# front.json is the same byte for byte both ways (a run's result never
# depends on timing). Measures, asserts nothing else.
#
# Usage: scripts/bench_runs.sh
# Environment: RUNS (6), JOBS (the cores), TASK (zdt1), ALGORITHM (nsga2),
# POPULATION (100), GENERATIONS (250), ISLANDS (1), BACKEND (processes).
# The runs go into a temporary directory under target/, removed at the end.
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${RUNS:-6}"
cores="$(nproc)"
jobs="${JOBS:-$cores}"
task="${TASK:-zdt1}"
algorithm="${ALGORITHM:-nsga2}"
population="${POPULATION:-100}"
generations="${GENERATIONS:-250}"
islands="${ISLANDS:-1}"
backend="${BACKEND:-processes}"
[ "$jobs" -ge 1 ] && [ "$runs" -ge 1 ] || { echo "RUNS and JOBS must be at least 1" >&2; exit 2; }
per_run=$(((cores + jobs - 1) / jobs))
cargo build --release -q -p hoap-coordinator -p hoap-evaluator
bin="${CARGO_TARGET_DIR:-target}/release/hoap-evo"
mkdir -p "${CARGO_TARGET_DIR:-target}"
scratch="$(mktemp -d "${CARGO_TARGET_DIR:-target}/bench-runs.XXXXXX")"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$scratch"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# One run of seed $2 into $1/s$2 with $3 evaluators.
one() {
  "$bin" --json run --task "$task" --algorithm "$algorithm" --islands "$islands" \
    --population "$population" --generations "$generations" --backend "$backend" \
    --evaluators "$3" --seed "$2" --out "$1/s$2" >"$1/s$2.json" 2>"$1/s$2.log" || {
    echo "run $1/s$2 failed:" >&3
    tail -5 "$1/s$2.log" >&3
    return 1
  }
  echo "   $(basename "$1"): seed $2 done" >&3
}

sequential() {
  for seed in $(seq 1 "$runs"); do one "$scratch/sequential" "$seed" "$cores"; done
}

concurrent() {
  local failed=0
  for seed in $(seq 1 "$runs"); do
    while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n || failed=1; done
    one "$scratch/concurrent" "$seed" "$per_run" &
    pids+=("$!")
  done
  while [ "$(jobs -rp | wc -l)" -gt 0 ]; do wait -n || failed=1; done
  pids=()
  return "$failed"
}

mkdir -p "$scratch/sequential" "$scratch/concurrent"
echo "== $runs runs of $task $algorithm, $islands island(s) of $population, $generations generations, $backend backend, on $cores cores" >&2
TIMEFORMAT="%R %U %S"
exec 3>&2  # progress, apart from the times
echo "== one after another, $cores evaluators each" >&2
{ time sequential; } 2>"$scratch/sequential.time"
echo "== $jobs at once, $per_run evaluators each" >&2
{ time concurrent; } 2>"$scratch/concurrent.time"

same=0
for seed in $(seq 1 "$runs"); do
  cmp -s "$scratch/sequential/s$seed/front.json" "$scratch/concurrent/s$seed/front.json" && same=$((same + 1))
done
read -r seq_wall seq_user seq_sys <"$scratch/sequential.time"
read -r con_wall con_user con_sys <"$scratch/concurrent.time"
awk -v runs="$runs" -v jobs="$jobs" -v cores="$cores" -v per="$per_run" \
  -v sw="$seq_wall" -v su="$seq_user" -v ss="$seq_sys" \
  -v cw="$con_wall" -v cu="$con_user" -v cs="$con_sys" 'BEGIN {
  print "| runs | at once | evaluators per run | wall s | CPU s | runs per minute | speed-up |"
  print "|---:|---:|---:|---:|---:|---:|---:|"
  printf "| %d | 1 | %d | %.1f | %.1f | %.2f | 1.00 |\n", runs, cores, sw, su + ss, 60 * runs / sw
  printf "| %d | %d | %d | %.1f | %.1f | %.2f | %.2f |\n", runs, jobs, per, cw, cu + cs, 60 * runs / cw, sw / cw
}'
echo "front.json the same both ways: $same of $runs runs"
[ "$same" = "$runs" ] || exit 1
