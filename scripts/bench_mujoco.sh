#!/usr/bin/env bash
# The project's kick evaluation against MuJoCo on the same robot, side by side in one run:
# `hoap-evo evaluate models/motions/kick.toml` (pipeline, rapier3d, the ball rolled to rest; its
# own cpu_s) and MuJoCo playing the same exported joint trajectory on the same URDF with the same
# servo gains, step, ball and hold (scripts/bench_mujoco.py; its CPU for the robot's steps only).
# RUNS alternating rounds (default 5). Installs MuJoCo from PyPI into target/venv-mujoco on first use.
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
# Rounds alternate the two (hoap-evo once, MuJoCo once), so that a drift in this machine's speed
# (a shared host) falls on both sides of each round's ratio; the figure is the median of the
# rounds' ratios. MuJoCo runs from $out: it writes its warnings to MUJOCO_LOG.TXT in the working
# directory.
root=$PWD
rounds=()
for i in $(seq "$runs"); do
  ours=$("$evo" --json evaluate models/motions/kick.toml | python3 -c 'import json,sys; d=json.load(sys.stdin); print(d["cpu_s"], d["sim_steps"], d["ball_distance_m"], d["fell"])')
  # MuJoCo plays the kick 3 times in its process and gives the median: its first play in a fresh
  # process runs cold (about 1.3x slower), which would flatter the ratio.
  theirs=$(cd "$out" && "$root/$venv/bin/python" "$root/scripts/bench_mujoco.py" "$root/models/hoap1/hoap1.urdf" kick-export 3)
  echo "round $i/$runs: hoap-evo ${ours%% *} s, MuJoCo $(python3 -c 'import json,sys; print(json.loads(sys.argv[1])["cpu_s_median"])' "$theirs") s" >&2
  rounds+=("$ours" "$theirs")
done
cpu=$(grep -m1 "model name" /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')
python3 - "$cpu" "${rounds[@]}" <<'PY' | tee "$out/mujoco.txt"
import json, statistics, sys
cpu, args = sys.argv[1], sys.argv[2:]
ours_rows = [args[i].split() for i in range(0, len(args), 2)]
mujoco = [json.loads(args[i]) for i in range(1, len(args), 2)]
ours_cpu = [float(r[0]) for r in ours_rows]
mj_cpu = [m["cpu_s_median"] for m in mujoco]
ratios = [a / b for a, b in zip(ours_cpu, mj_cpu)]
ours, mj, ratio = statistics.median(ours_cpu), statistics.median(mj_cpu), statistics.median(ratios)
steps, r, fell = int(ours_rows[0][1]), float(ours_rows[0][2]), ours_rows[0][3]
m = mujoco[0]
print(f"CPU: {cpu}, {len(ratios)} alternating rounds, medians")
print(f"| | CPU per kick [s] | steps | stands | ball r [m] |")
print(f"|---|---:|---:|---|---:|")
print(f"| hoap-evo (rapier3d 0.36): the whole evaluation, pipeline and ball roll included | {ours:.3f} | {steps} | {fell == 'False'} | {r:.3f} |")
print(f"| MuJoCo {m['mujoco']}: the robot's steps only | {mj:.3f} | {m['robot_steps']} | {m['stood']} | {m['ball_distance_m']:.3f} |")
print(f"\nhoap-evo / MuJoCo, CPU per kick: {ratio:.2f}x (median of the rounds' ratios; "
      f"range {min(ratios):.2f}-{max(ratios):.2f}x)")
json.dump({"cpu": cpu, "hoap_evo_cpu_s": ours, "hoap_evo_steps": steps, "hoap_evo_r_m": r,
           "mujoco": m, "mujoco_cpu_s": mj, "ratios": ratios, "ratio_per_kick": ratio},
          open("target/bench/mujoco.json", "w"), indent=1)
PY
