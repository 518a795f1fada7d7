#!/usr/bin/env bash
# The paper's kick optimisation (§4.2): a real-valued GA on the 41 genes, eq. 3,
# 120 generations of 30, from the slow base kick models/motions/kick_paper.toml,
# then Figs. 17-20 drawn from the run directory.
#
#   scripts/reproduce_kick.sh [paper|hoap1] [SEED] [RUN_DIR]
#
# paper (default): servos as the paper's OpenHRP runs (scripts/configs/reproduce-kick.toml);
# hoap1: the real robot's servo limits (scripts/configs/reproduce-kick-hoap1.toml).
# A stopped run (Ctrl-C, reboot) is resumed where it stopped by running the same
# command again. Prints the run's summary and the figures' numbers; writes
# RUN_DIR/summary.json and RUN_DIR/figures/ (SVGs, fig17_fitness.csv, figures.json).
# About 3,500 kick evaluations: 12.5 minutes on 2 cores (AMD EPYC), proportionally less on more.
set -euo pipefail
cd "$(dirname "$0")/.."
profile=${1:-paper}
seed=${2:-1}
case "$profile" in
  paper) config=scripts/configs/reproduce-kick.toml ;;
  hoap1) config=scripts/configs/reproduce-kick-hoap1.toml ;;
  *) echo "usage: $0 [paper|hoap1] [SEED] [RUN_DIR]" >&2; exit 2 ;;
esac
dir=${3:-runs/reproduce-kick-$profile-seed$seed}
cargo build --release --workspace --quiet
evo=./target/release/hoap-evo
summary=$(mktemp)
trap 'rm -f "$summary"' EXIT
start=$(date +%s)
if [ -f "$dir/front.json" ]; then
  echo "$dir: finished already; drawing its figures again"
elif [ -f "$dir/checkpoint.bin" ]; then
  "$evo" --json resume "$dir" > "$summary"
  mv "$summary" "$dir/summary.json"
  echo "this session: $(( $(date +%s) - start )) s wall; the run's summary: $dir/summary.json"
else
  "$evo" --json run --config "$config" --seed "$seed" --out "$dir" > "$summary"
  mv "$summary" "$dir/summary.json"
  echo "this session: $(( $(date +%s) - start )) s wall; the run's summary: $dir/summary.json"
fi
"$evo" figures "$dir"
