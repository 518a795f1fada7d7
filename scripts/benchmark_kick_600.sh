#!/usr/bin/env bash
# GA against MOGA against NSGA-II on the kick, 10 seeds of 600 evaluations
# (docs/statistics.md, "The kick"):
#
#   scripts/benchmark_kick_600.sh [DIR]
#
# DIR defaults to runs/benchmark-kick-600. Every run is the paper's kick
# experiment (scripts/configs/benchmark-kick.toml: the slow base kick, paper
# servos, golf ball, one island of 30) for 20 generations, which is 610 (GA)
# or 630 (MOGA, NSGA-II) evaluations; every measure is taken over each run's
# first 600 (--budget). The paper's Fig. 21 question, the least chest speed
# among a run's kicks of at least r, is asked at r = 0.5, 1, 1.5 and 2 m,
# thresholds fixed before the runs were made, and its p-values are
# Holm-adjusted over thresholds and pairs together. HOAP_EVO names a pinned
# binary (the evaluator next to it is used) so that a rebuild cannot change
# a run under way. Started again, it reuses the finished runs.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-runs/benchmark-kick-600}
if [[ -z "${HOAP_EVO:-}" ]]; then
  cargo build --release --workspace --quiet
  HOAP_EVO=./target/release/hoap-evo
fi
exec "$HOAP_EVO" benchmark --config scripts/configs/benchmark-kick.toml \
  --algorithms ga,moga,nsga2 --seeds 10 --population 30 --generations 20 \
  --budget 600 --thresholds 0.5,1,1.5,2 --control moga --out "$dir"
