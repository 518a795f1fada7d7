#!/usr/bin/env bash
# A kick run's throughput with its E evaluators all local (the iceoryx2 pool) against one local
# evaluator and E - 1 joined over zenoh on loopback (`hoap-evo run --evaluators 1 --listen` and
# one `hoap-evaluator --connect --workers E-1`; a run keeps at least one local evaluator), side
# by side in one run: the same run (MOGA, 2 islands of 16, GENERATIONS generations, seed 1), so
# the two front.json must be byte-identical.
#
#   scripts/bench_remote.sh [E=2] [GENERATIONS=3]
#
# Needs the cores to itself. Prints a table and writes target/bench/remote.txt.
set -euo pipefail
cd "$(dirname "$0")/.."
evaluators=${1:-2}
generations=${2:-3}
cargo build --release -p hoap-coordinator -p hoap-evaluator --quiet
bin=./target/release
out=target/bench/remote
rm -rf "$out"
mkdir -p "$out"
run=(--json run --task kick --algorithm moga --islands 2 --population 16 --generations "$generations" --seed 1)
port=$((20000 + RANDOM % 20000))
evaluator_pid=
cleanup() { [ -n "$evaluator_pid" ] && kill "$evaluator_pid" 2>/dev/null || true; }
trap cleanup EXIT

t0=$EPOCHREALTIME
"$bin/hoap-evo" "${run[@]}" --evaluators "$evaluators" --out "$out/local" > "$out/local.json" 2> "$out/local.log"
t1=$EPOCHREALTIME

t2=$EPOCHREALTIME
"$bin/hoap-evo" "${run[@]}" --evaluators 1 --listen "tcp/127.0.0.1:$port" --token-file "$out/token" \
  --await-remote 1 --out "$out/remote" > "$out/remote.json" 2> "$out/remote.log" &
coordinator=$!
for _ in $(seq 100); do [ -s "$out/token" ] && break; sleep 0.1; done
"$bin/hoap-evaluator" --connect "tcp/127.0.0.1:$port" --token-file "$out/token" --workers "$((evaluators - 1))" \
  2> "$out/evaluator.log" &
evaluator_pid=$!
wait "$coordinator"
t3=$EPOCHREALTIME
wait "$evaluator_pid" || true
evaluator_pid=

cpu=$(grep -m1 "model name" /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')
same=$(cmp -s "$out/local/front.json" "$out/remote/front.json" && echo yes || echo NO)
python3 - "$cpu" "$evaluators" "$(python3 -c "print($t1 - $t0)")" "$(python3 -c "print($t3 - $t2)")" "$same" "$out" <<'PY' | tee target/bench/remote.txt
import json, sys
cpu, e, local_s, remote_s, same, out = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), sys.argv[5], sys.argv[6]
n = json.load(open(f"{out}/local.json"))["evaluations"]
m = json.load(open(f"{out}/remote.json"))
print(f"CPU: {cpu}; {e} evaluators; a kick run of {n} evaluations")
print("| evaluators | wall [s] | evaluations/s | lost |")
print("|---|---:|---:|---:|")
print(f"| {e} local (iceoryx2 pool) | {local_s:.1f} | {n / local_s:.2f} | {json.load(open(f'{out}/local.json'))['lost_evaluations']} |")
print(f"| 1 local, {int(e) - 1} remote (zenoh, loopback) | {remote_s:.1f} | {m['evaluations'] / remote_s:.2f} | {m['lost_evaluations']} |")
print(f"\nwith remote / all local throughput: {(m['evaluations'] / remote_s) / (n / local_s):.3f}; the same front.json: {same}")
PY
