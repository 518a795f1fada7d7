#!/usr/bin/env bash
# Robots that differ (docs/robots.md): a kick evolved on the nominal robot
# against one evolved on K = 8 robots, with equal simulation budgets, both
# tested on 200 held-out robots of another seed; the shipped motions on 200
# robots; r and falls against the size of the perturbation.
#
#   [HOAP_EVO=BIN] scripts/robust_kick.sh [OUT_DIR]
#
# Budget: the K = 8 run (scripts/configs/robust-kick-k8.toml, population 20,
# 20 generations) makes E evaluations, 8 robot simulations each; the nominal
# run gets the generations that make about 8 E evaluations, one simulation
# each. Lethal genomes (planned, never simulated) cost neither side a
# simulation; both counts are printed.
# Writes OUT_DIR/{k8,nominal}/ (run directories), OUT_DIR/*.json (every
# `evaluate --robots` answer), OUT_DIR/robots.md (the tables) and
# OUT_DIR/robots_scale.png. About 75 minutes on 2 cores (AMD EPYC, shared).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-runs/robust-kick}
heldout_seed=1000
heldout=200
mkdir -p "$out"
# HOAP_EVO: a hoap-evo binary to use as it is (with hoap-evaluator beside
# it), so that a long run is not changed by a rebuild of target/release.
if [ -n "${HOAP_EVO:-}" ]; then
  evo=$HOAP_EVO
else
  cargo build --release --workspace --quiet
  evo=./target/release/hoap-evo
fi
python=${HOAP_PYTHON:-/usr/bin/python3}

run() { # NAME CONFIG [FLAGS...]
  local name=$1 config=$2
  shift 2
  if [ -f "$out/$name/front.json" ]; then
    echo "$out/$name: finished already"
  elif [ -f "$out/$name/checkpoint.bin" ]; then
    "$evo" --json resume "$out/$name" > "$out/$name.summary.json"
  else
    "$evo" --json run --config "$config" "$@" --out "$out/$name" > "$out/$name.summary.json"
  fi
}

start=$(date +%s)
run k8 scripts/configs/robust-kick-k8.toml
e8=$("$python" -c "import json,sys; print(json.load(open(sys.argv[1]))['evaluations'])" "$out/k8.summary.json")
# population 20 and 1 elite: 20 evaluations in generation 0, 19 in each after.
generations=$(( (8 * e8 - 20 + 18) / 19 ))
echo "K = 8: $e8 evaluations = $(( 8 * e8 )) robot simulations; nominal: $generations generations"
run nominal scripts/configs/robust-kick-nominal.toml --generations "$generations"
echo "training: $(( $(date +%s) - start )) s wall"

population() { # NAME MOTION TASK SEED N SCALE
  local file="$out/$1.json"
  # Unlimited, as the runs (robust-kick-*.toml say `[limits] joints = "none"`)
  # and docs/robots.md's figures.
  [ -f "$file" ] || "$evo" --json evaluate "$2" --task "$3" --limits none --robots "$5" --seed "$4" --scale "$6" > "$file"
}
for side in nominal k8; do
  population "$side-heldout" "$out/$side/best.motion.toml" kick "$heldout_seed" "$heldout" 1
  # The training robots themselves: robots 0-7 of the run's seed (1).
  population "$side-training" "$out/$side/best.motion.toml" kick 1 8 1
  for scale in 0 0.5 1.5 2 3; do
    population "$side-scale$scale" "$out/$side/best.motion.toml" kick "$heldout_seed" 100 "$scale"
  done
done
for motion in kick kick_paper unlimited/kick_paper_best; do
  population "shipped-${motion##*/}" "models/motions/$motion.toml" kick "$heldout_seed" "$heldout" 1
done
for motion in dance stand; do
  population "shipped-$motion" "models/motions/$motion.toml" dance "$heldout_seed" "$heldout" 1
done
"$python" scripts/robust_kick.py "$out"
echo "all: $(( $(date +%s) - start )) s wall; tables in $out/robots.md"
