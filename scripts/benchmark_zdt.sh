#!/usr/bin/env bash
# The comparison over the benchmark problems: this project's NSGA-II and MOGA
# and pymoo's NSGA-II (scripts/pymoo_nsga2.py, the same operators and
# probabilities) on ZDT1-4, ZDT6 and DTLZ2 (the literature's gene counts: 30,
# 30, 30, 10, 10, 12), one island of POPULATION for GENERATIONS, SEEDS seeds
# each, then one `compare` over all runs: per indicator (hypervolume, IGD+)
# median [IQR], rank-sum tests against NSGA-II with Holm's adjustment and
# +/−/≈, Friedman ranks with Holm's post-hoc p, the Nemenyi CD plot and
# boxplots (suite.md, suite.tex, suite.json in OUT/report; see
# docs/statistics.md), and the CPU time of each side (OUT/report/cpu.md).
#
# Every problem and algorithm is a job (`hoap-evo benchmark` of its seeds, or
# pymoo's script); JOBS of them run at once (default: the cores), each with
# its own backend. An interrupted benchmark continues with the same command
# (finished runs are reused); Ctrl-C or SIGTERM stops the jobs under way.
# Usage: scripts/benchmark_zdt.sh [OUT] (default runs/benchmark-zdt)
# Environment: SEEDS (25), POPULATION (100), GENERATIONS (250),
# BACKEND (threads), JOBS (the cores), TASKS (zdt1 zdt2 zdt3 zdt4 zdt6 dtlz2).
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-runs/benchmark-zdt}"
seeds="${SEEDS:-25}"
population="${POPULATION:-100}"
generations="${GENERATIONS:-250}"
backend="${BACKEND:-threads}"
jobs="${JOBS:-$(nproc)}"
read -r -a tasks <<<"${TASKS:-zdt1 zdt2 zdt3 zdt4 zdt6 dtlz2}"
algorithms=(moga nsga2 pymoo-nsga2)
cargo build --release -q -p hoap-coordinator
bin="${CARGO_TARGET_DIR:-target}/release/hoap-evo"
python="$(scripts/pymoo_venv.sh)"
genes_of() {
  case "$1" in
    zdt1 | zdt2 | zdt3) echo 30 ;;
    zdt4 | zdt6) echo 10 ;;
    dtlz2) echo 12 ;;
    *) echo "TASKS: unknown task $1" >&2; exit 2 ;;
  esac
}
for task in "${tasks[@]}"; do genes_of "$task" >/dev/null; done
mkdir -p "$out/logs"
rm -f "$out"/logs/*.pid

# Stops every job under way (each run stops at its next safe point).
stop() {
  trap - INT TERM
  echo "== stopping the jobs under way; the same command continues the benchmark" >&2
  for f in "$out"/logs/*.pid; do
    [ -e "$f" ] && kill -TERM "$(cat "$f")" 2>/dev/null || true
  done
  wait || true
  rm -f "$out"/logs/*.pid
  exit 130
}
trap stop INT TERM

# One job: an algorithm's seeds on a problem, timed (user, system and wall
# seconds of its processes into logs/TASK-ALGORITHM.time).
job() {
  local task="$1" algorithm="$2"
  local name="$task-$algorithm" dir="$out/$task/$algorithm"
  local log="$out/logs/$name.log"
  echo "== $name: $seeds seeds, population $population, $generations generations (log: $log)" >&2
  local TIMEFORMAT="%U %S %R"
  rm -f "$out/logs/$name.failed"
  {
    time {
      (
        if [ "$algorithm" = pymoo-nsga2 ]; then
          "$python" scripts/pymoo_nsga2.py "$dir" "$task" "$(genes_of "$task")" "$seeds" \
            "$population" "$generations" &
        else
          "$bin" benchmark --task "$task" --algorithms "$algorithm" --seeds "$seeds" --islands 1 \
            --population "$population" --generations "$generations" --backend "$backend" \
            --out "$dir" &
        fi
        echo $! >"$out/logs/$name.pid"
        wait $! || echo "exit $?" >"$out/logs/$name.failed"
      ) >"$log" 2>&1
    }
  } 2>"$out/logs/$name.time"
  if [ -e "$out/logs/$name.failed" ]; then
    rm -f "$out/logs/$name.pid"
    echo "== $name FAILED ($(cat "$out/logs/$name.failed")); see $log" >&2
    return 1
  fi
  rm -f "$out/logs/$name.pid"
  echo "== $name done: $(awk '{printf "%.1f s CPU, %.1f s wall", $1 + $2, $3}' "$out/logs/$name.time")" >&2
}

start=$(date +%s)
failed=0
for task in "${tasks[@]}"; do
  for algorithm in "${algorithms[@]}"; do
    while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n || failed=1; done
    job "$task" "$algorithm" &
  done
done
while [ "$(jobs -rp | wc -l)" -gt 0 ]; do wait -n || failed=1; done
wait || failed=1
trap - INT TERM
[ "$failed" = 0 ] || { echo "== a job failed (see $out/logs); its runs are not compared" >&2; exit 1; }
echo "== runs took $(($(date +%s) - start)) s with $jobs jobs at once; comparing" >&2

dirs=()
for task in "${tasks[@]}"; do
  for algorithm in "${algorithms[@]}"; do
    for seed in $(seq 1 "$seeds"); do dirs+=("$out/$task/$algorithm/$algorithm-s$seed"); done
  done
done
mkdir -p "$out/report"
"$bin" compare "${dirs[@]}" --control nsga2 --out "$out/report"

# The CPU time of each side: the job's processes (all its seeds, with process
# start-up, file writing and, for this project's runs, the per-problem report
# of `benchmark`), and pymoo's own measure of its optimisation alone.
{
  echo "| problem | algorithm | runs | CPU s (processes) | CPU s per run | wall s of the job | pymoo's CPU s per run (minimize only) |"
  echo "|---|---|---:|---:|---:|---:|---:|"
  for task in "${tasks[@]}"; do
    for algorithm in "${algorithms[@]}"; do
      inner="-"
      if [ "$algorithm" = pymoo-nsga2 ]; then
        inner=$(cat "$out/$task/$algorithm"/*/external.toml | awk -F' = ' \
          '$1 == "cpu_s" {s += $2; n++} END {if (n) printf "%.2f", s / n}')
      fi
      awk -v t="$task" -v a="$algorithm" -v n="$seeds" -v inner="$inner" \
        '{printf "| %s | %s | %d | %.1f | %.2f | %.0f | %s |\n", t, a, n, $1 + $2, ($1 + $2) / n, $3, inner}' \
        "$out/logs/$task-$algorithm.time"
    done
  done
  echo
  echo "Jobs at once: $jobs; backend: $backend; all runs took $(($(date +%s) - start)) s of wall time (with the comparison)."
} >"$out/report/cpu.md"
cat "$out/report/cpu.md" >&2
echo "see $out/report/suite.md and $out/report/cpu.md" >&2
