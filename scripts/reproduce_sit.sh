#!/usr/bin/env bash
# The paper's sitting experiment (section 4.1, Figs. 15 and 16, eq. 2):
#
#   scripts/reproduce_sit.sh [RUN_DIR]
#
# Builds, runs the GA of scripts/configs/reproduce-sit.toml (20 individuals,
# 20 generations, seed 1, the paper servos; the config says why those), then
# re-simulates the run's best individual (RUN_DIR/best.genes.toml) with its
# keyframes joined by splines and by straight lines, and draws
# RUN_DIR/figures/sit_path.svg (Fig. 16: the waist's x-z path, a dot every
# 0.2 s, the drop at the branching point) and sit_snapshots.svg (Fig. 15),
# with sit_paths.csv and sit_report.json (every number printed); the same as
# `hoap-evo sit-figures RUN_DIR/best.genes.toml --out RUN_DIR/figures`.
# About 8 minutes on 2 cores. CARGO_TARGET_DIR is honoured.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-runs/reproduce-sit-$(date +%Y%m%d-%H%M%S)}
target=${CARGO_TARGET_DIR:-target}
cargo build --release -p hoap-coordinator --quiet
bin=$target/release/hoap-evo
start=$(date +%s)
"$bin" run --config scripts/configs/reproduce-sit.toml --out "$dir"
"$bin" figures "$dir"
echo "reproduce_sit: $(( $(date +%s) - start )) s for the run and the figures; results in $dir"
