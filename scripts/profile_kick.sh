#!/usr/bin/env bash
# A sampling profile of one kick evaluation, `hoap-evo evaluate models/motions/kick.toml`
# (pipeline, world, 2,990 simulation steps of 2 ms, the ball rolled to rest), as a flame graph
# and as the cost split by part:
#
#   scripts/profile_kick.sh [OUT_SVG]     (default docs/img/kick_profile_flamegraph.svg)
#
# Needs perf (Debian's linux-perf) and perf_event access (root, or
# kernel.perf_event_paranoid <= 1). Installs inferno (the flame graph tools, crates.io) into
# target/tools on first use. Prints the split as a markdown table and writes it beside the SVG
# (.md). The split takes every sample's stack from the leaf up and charges it to the first part
# it finds; the patterns are in this file.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-docs/img/kick_profile_flamegraph.svg}
command -v perf >/dev/null || { echo "perf not found (apt-get install linux-perf)" >&2; exit 2; }
cargo build --release -p hoap-coordinator -p hoap-evaluator --quiet
tools=target/tools
if [ ! -x "$tools/bin/inferno-flamegraph" ]; then
  echo "installing inferno into $tools (once)" >&2
  cargo install --locked --quiet inferno --root "$tools"
fi
work=target/profile
mkdir -p "$work" "$(dirname "$out")"
perf record --quiet -F 4000 --call-graph dwarf,32768 -o "$work/kick.perf" \
  ./target/release/hoap-evo evaluate models/motions/kick.toml > "$work/evaluate.txt" 2>/dev/null
perf script --no-inline -i "$work/kick.perf" 2>/dev/null | "$tools/bin/inferno-collapse-perf" > "$work/kick.folded"
cpu=$(grep -m1 "model name" /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')
"$tools/bin/inferno-flamegraph" --title "one kick evaluation (hoap-evo evaluate kick.toml), $cpu" \
  --width 1400 --minwidth 0.5 < "$work/kick.folded" > "$out"
python3 - "$work/kick.folded" "$cpu" > "${out%.svg}.md" <<'PY'
import re, sys
# Parts, most specific first: a sample is charged to the first part whose pattern matches a
# frame, looking from the leaf up; phases outside the stepping loop are matched anywhere.
STARTUP = "start-up, model loading, output"
PHASES = [
    # The task's own base motion, planned once when the task is made (not per evaluation).
    (STARTUP, r"^hoap_tasks::(kick::KickTask|sit::SitTask)::(builtin|from_motion)"),
    ("pipeline (pose -> ZMP-balanced trajectory)", r"^hoap_pipeline::"),
    ("building the rapier world", r"^hoap_sim::(simulation::Simulation::new|robot::SimRobot::insert|scene::(insert_|new_world))"),
    ("the ball rolled to rest", r"roll_to_rest"),
]
STEP_PARTS = [
    ("mass matrix (J^T M J, update_mass_matrix)", r"update_mass_matrix|sparse_quadform"),
    ("mass matrix factorisation and solves (M^-1 J^T)", r"linalg::lu::|MassMatrixFactor::|TreeFactor::"),
    ("forward kinematics, Jacobians, accelerations", r"forward_kinematics|fill_jacobians|update_body_jacobians|update_acceleration|body_to_parent|update_dynamics"),
    ("contacts (narrow phase, contact constraints)", r"contact|narrow_phase|broad_phase|parry3d"),
    ("joints and servo motors (constraints)", r"joint_constraint|velocity_constraints|JointGeneric|unit_multibody_joint"),
]
# Within a step, samples no part above claims anywhere in their stack: rapier's, or ours.
REST = ("the rest of rapier's step", r"^rapier3d::")
OURS = "our per-step code (servo commands, sensors, fall checks)"
folded, cpu = sys.argv[1], sys.argv[2]
totals, all_samples = {}, 0
for line in open(folded):
    stack, n = line.rstrip().rsplit(" ", 1)
    n = int(n)
    frames = stack.split(";")
    all_samples += n
    part = next((name for name, pat in PHASES if any(re.search(pat, f) for f in frames)), None)
    if part is None:
        if not any("Simulation::step" in f or "simulation::run" in f for f in frames):
            part = STARTUP
        else:
            part = next((name for f in reversed(frames) for name, pat in STEP_PARTS if re.search(pat, f)),
                        REST[0] if any(re.search(REST[1], f) for f in frames) else OURS)
    totals[part] = totals.get(part, 0) + n
print(f"One kick evaluation, `hoap-evo evaluate models/motions/kick.toml`, on {cpu}: "
      f"share of the CPU samples (perf, 4 kHz, DWARF stacks) by part.\n")
print("| part | share |\n|---|---:|")
order = [n for n, _ in PHASES[1:]] + [n for n, _ in STEP_PARTS] + [REST[0], OURS, STARTUP]
for name in order:
    print(f"| {name} | {100 * totals.get(name, 0) / all_samples:.1f} % |")
PY
cat "${out%.svg}.md"
grep -E "cpu_s|sim_steps" "$work/evaluate.txt"
echo "flame graph: $out"
