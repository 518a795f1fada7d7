#!/usr/bin/env bash
# Benchmark GA against MOGA and NSGA-II Pareto fronts over several seeds.
#
#   scripts/compare_algorithms.sh [TASK] [SEEDS] [extra hoap-evo run flags...]
#
# TASK defaults to kick, SEEDS to 5. Every (algorithm, seed) run goes to
# runs/compare-<task>/<algorithm>-s<seed>/; the summary of all runs (final
# hypervolume, best ball distance, least chest speed, evaluations, wall time)
# is written to runs/compare-<task>/summary.csv and printed. Extra flags are
# passed to every run, e.g. `--generations 30 --population 16`.
set -euo pipefail
cd "$(dirname "$0")/.."
task=${1:-kick}
seeds=${2:-5}
shift $(( $# > 2 ? 2 : $# )) || true
cargo build --release --workspace --quiet
out=runs/compare-$task
mkdir -p "$out"
summary=$out/summary.csv
echo "algorithm,seed,hypervolume,best_fitness,best_ball_distance_m,best_chest_vmax_mps,evaluations,wall_s" > "$summary"
for algorithm in ga moga nsga2; do
  for seed in $(seq 1 "$seeds"); do
    dir=$out/$algorithm-s$seed
    echo "== $algorithm seed $seed -> $dir" >&2
    ./target/release/hoap-evo run --task "$task" --algorithm "$algorithm" --seed "$seed" \
      --out "$dir" --json "$@" > "$dir.json"
    python3 - "$dir.json" "$algorithm" "$seed" >> "$summary" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
b = s.get("best") or {}
print(",".join(str(x) for x in [sys.argv[2], sys.argv[3], s.get("hypervolume"), b.get("fitness"),
      b.get("ball_distance_m"), b.get("chest_vmax_mps"), s.get("evaluations"), s.get("wall_s")]))
PY
  done
done
column -s, -t < "$summary"
