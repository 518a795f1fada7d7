#!/usr/bin/env bash
# Run throughput against its limit with 1, 2, 4 and 8 islands: a kick run (MOGA, `kick.toml`,
# the process pool) of the same 32 offspring a generation, split over the islands, for
# GENERATIONS generations. The limit is evaluators / (CPU seconds per evaluation), the CPU
# that of the whole run, coordinator and reaped evaluator processes (the coordinator's share
# counts as evaluation, so the efficiency is slightly overstated by its small part):
# efficiency = evaluations/s achieved / limit = CPU seconds / (evaluators x wall seconds).
#
#   scripts/bench_islands.sh [EVALUATORS=2] [GENERATIONS=4]
#
# Needs the cores to itself. Prints a table and writes target/bench/islands.txt.
set -euo pipefail
cd "$(dirname "$0")/.."
evaluators=${1:-2}
generations=${2:-4}
cargo build --release -p hoap-coordinator -p hoap-evaluator --quiet
evo=./target/release/hoap-evo
out=target/bench/islands
rm -rf "$out"
mkdir -p "$out"
cpu=$(grep -m1 "model name" /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')
{
  echo "CPU: $cpu; $evaluators evaluators; 32 offspring a generation; $generations generations after the first"
  echo "| islands | evaluations | wall [s] | evaluations/s | CPU per evaluation [s] | limit [/s] | efficiency |"
  echo "|---:|---:|---:|---:|---:|---:|---:|"
  for islands in 1 2 4 8; do
    population=$((32 / islands))
    dir="$out/islands-$islands"
    /usr/bin/time -f "%e %U %S" -o "$dir.time" "$evo" --json run --task kick --algorithm moga \
      --islands "$islands" --population "$population" --generations "$generations" \
      --evaluators "$evaluators" --seed 1 --out "$dir" > "$dir.json" 2> "$dir.log"
    read -r wall user sys < "$dir.time"
    evaluations=$(python3 -c "import json; print(json.load(open('$dir.json'))['evaluations'])")
    python3 - "$islands" "$evaluations" "$wall" "$user" "$sys" "$evaluators" <<'PY'
import sys
islands, n, wall, user, sys_, e = sys.argv[1], int(sys.argv[2]), *map(float, sys.argv[3:6]), int(sys.argv[6])
cpu = (user + sys_) / n
rate, limit = n / wall, e / cpu
print(f"| {islands} | {n} | {wall:.1f} | {rate:.2f} | {cpu:.3f} | {limit:.2f} | {100 * rate / limit:.1f} % |")
PY
  done
} | tee target/bench/islands.txt
