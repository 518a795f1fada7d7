#!/usr/bin/env bash
# The project's kick evaluation against MuJoCo on the same robot, side by side in one run:
# `hoap-evo evaluate models/motions/kick.toml` (pipeline, rapier3d, the ball rolled to rest; its
# own cpu_s) and MuJoCo playing the same exported joint trajectory on the same URDF with the same
# servo gains, step, ball and hold (scripts/bench_mujoco.py; its CPU for the robot's steps only).
# Medians of RUNS (default 5). Installs MuJoCo from PyPI into target/venv-mujoco on first use.
#
#   scripts/bench_mujoco.sh [RUNS]
#
# Prints a table and writes target/bench/mujoco.json. Needs the cores to itself for absolute
# figures; the ratio, measured in one run, is what to quote.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-5}
venv=target/venv-mujoco
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import mujoco" 2>/dev/null; then
  echo "installing mujoco into $venv (once)" >&2
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet "mujoco==4.1.0"
fi
cargo build --release -p hoap-coordinator -p hoap-evaluator --quiet
evo=./target/release/hoap-evo
out=target/bench
mkdir -p "$out"
"$evo" export models/motions/kick.toml --out "$out/kick-export" > /dev/null
project=()
for _ in $(seq "$runs"); do
  project+=("$("$evo" --json evaluate models/motions/kick.toml | python3 -c 'import json,sys; d=json.load(sys.stdin); print(d["cpu_s"], d["sim_steps"], d["ball_distance_m"], d["fell"])')")
done
# (from $out: MuJoCo writes its warnings to MUJOCO_LOG.TXT in the working directory)
root=$PWD
mujoco=$(cd "$out" && "$root/$venv/bin/python" "$root/scripts/bench_mujoco.py" "$root/models/hoap1/hoap1.urdf" kick-export "$runs")
cpu=$(grep -m1 "model name" /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')
python3 - "$cpu" "$mujoco" "${project[@]}" <<'PY' | tee "$out/mujoco.txt"
import json, statistics, sys
cpu, mujoco = sys.argv[1], json.loads(sys.argv[2])
rows = [line.split() for line in sys.argv[3:]]
ours = statistics.median(float(r[0]) for r in rows)
steps, r, fell = int(rows[0][1]), float(rows[0][2]), rows[0][3]
mj = mujoco["cpu_s_median"]
print(f"CPU: {cpu}, {len(rows)} runs each, medians")
print(f"| | CPU per kick [s] | steps | stands | ball r [m] |")
print(f"|---|---:|---:|---|---:|")
print(f"| hoap-evo (rapier3d 0.36): the whole evaluation, pipeline and ball roll included | {ours:.3f} | {steps} | {fell == 'False'} | {r:.3f} |")
print(f"| MuJoCo {mujoco['mujoco']}: the robot's steps only | {mj:.3f} | {mujoco['robot_steps']} | {mujoco['stood']} | {mujoco['ball_distance_m']:.3f} |")
print(f"\nhoap-evo / MuJoCo, CPU per kick: {ours / mj:.2f}x")
json.dump({"cpu": cpu, "hoap_evo_cpu_s": ours, "hoap_evo_steps": steps, "hoap_evo_r_m": r,
           "mujoco": mujoco, "ratio_per_kick": ours / mj}, open("target/bench/mujoco.json", "w"), indent=1)
PY
