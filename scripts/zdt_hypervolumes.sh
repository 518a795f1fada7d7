#!/usr/bin/env bash
# Hypervolume at reference (1, 1) of the final front (the run's archive) of
# NSGA-II and MOGA on ZDT1-3: 30 genes, 1 island of 100, 250 generations, the
# threads backend, over a few seeds. True fronts: 0.6667, 0.3333, 1.0444.
# Usage: scripts/zdt_hypervolumes.sh [SEEDS...]   (default: 1 2 3)
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=("${@:-1 2 3}")
cargo build --release -q -p hoap-coordinator
bin="${CARGO_TARGET_DIR:-target}/release/hoap-evo"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
printf '%-6s %-6s %-5s %s\n' task algo seed hypervolume
for task in zdt1 zdt2 zdt3; do
  for algo in nsga2 moga; do
    for seed in ${seeds[*]}; do
      hv=$("$bin" --json run --task "$task" --algorithm "$algo" --backend threads \
             --islands 1 --population 100 --generations 250 --seed "$seed" \
             --out "$out/$task-$algo-$seed" 2>/dev/null |
           sed -n 's/^  "hypervolume": \(.*\),$/\1/p')
      printf '%-6s %-6s %-5s %s\n' "$task" "$algo" "$seed" "$hv"
    done
  done
done
