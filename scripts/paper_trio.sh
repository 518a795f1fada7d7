#!/usr/bin/env bash
# The paper's observation (§3.8): of three HOAP-1s dancing the designed
# dance, one was unstable when it lifted its feet, and lifting the feet less
# made all three stable. The protocol, fixed in this script before any of
# its outcomes was seen (docs/groups.md, "The unstable robot"):
#
#   scripts/paper_trio.sh [DIR]        (DIR defaults to runs/paper-trio)
#
# 1. The designed dance lifts its feet 5 cm: dance.toml with both swing
#    heights h_m raised from 0.02 to 0.05 m (DIR/dance_lift5.toml), danced by
#    the trio of trio.toml (DIR/trio_lift5.toml).
# 2. The robots differ: [differ] seed 1, scale 1, pushes = false (the default
#    ranges of docs/robots.md, nobody pushes them), and the right-hand robot
#    (robot 2) has a calibration error, both ankle-roll zero offsets +e.
#    e = 0.01, 0.02, ... 0.10 rad in order; the first e at which exactly
#    robot 2 falls, and no other, is the unstable individual. The number of
#    draws (values of e) it took is printed. If none up to 0.10 does, the
#    script says so and stops.
# 3. The manual fix: the same robots dance dance.toml as shipped (2 cm lifts).
# 4. The GA's fix: `hoap-evo run --config DIR/ga-fix.toml`, NSGA-II (one
#    island of 16, 16 generations, seed 1, the initial population spread
#    around the designed dance with sigma 0.2) optimising the designed dance
#    (5 cm lifts) on the same three robots ([dance] group); a genome whose
#    any robot falls is infeasible (the later the fall, the less), so every
#    front member has all three standing. Its front is printed. Its genes
#    are the dance's arms and waist tilts and, with `lift_genes`, the two
#    foot lifts. Two smaller searches came first and found no genome on
#    which robot 2 stood: the arms and waist alone (12 x 8, sigma 0.05;
#    stopped after 60 evaluations, all fell), and with the lifts (12 x 8,
#    sigma 0.05: 108 evaluations, all fell, the latest at 2.35 s against
#    the designed dance's 2.20 s, the first lift gene down from 0.50 to
#    0.38).
#
# Servos hoap1, plans held to the hoap1 limits (the defaults). HOAP_EVO names
# a pinned binary.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-runs/paper-trio}
if [[ -z "${HOAP_EVO:-}" ]]; then
  cargo build --release --workspace --quiet
  HOAP_EVO=./target/release/hoap-evo
fi
mkdir -p "$dir"
root=$(pwd)
sed 's/h_m = 0.02/h_m = 0.05/' models/motions/dance.toml > "$dir/dance_lift5.toml"
cp models/motions/dance.toml "$dir/dance.toml"
[[ $(grep -c 'h_m = 0.05' "$dir/dance_lift5.toml") == 2 ]] || { echo "dance.toml has not two 2 cm lifts" >&2; exit 1; }

# group FILE MOTION E: trio.toml's formation dancing MOTION, robot 2's ankle rolls +E.
group() {
  sed "s/dance.toml/$2/" models/motions/trio.toml > "$1"
  python3 - "$1" "$3" <<'PY'
import sys
path, e = sys.argv[1], sys.argv[2]
text = open(path).read()
assert text.count("\n[[robot]]\n") == 3 and text.rstrip().endswith("offset_s = 0.0"), \
    "trio.toml: three robots, the last table robot 2's"
text = text.rstrip("\n") + (
    "\n\n[robot.differs]\n"
    f"zero_offsets_rad = {{ r_ankle_roll = {e}, l_ankle_roll = {e} }}\n"
    "\n[differ]\nseed = 1\nscale = 1.0\npushes = false\n")
open(path, "w").write(text)
PY
}

# standing FILE: "<standing> <fell robots>" of the group's evaluation.
standing() {
  "$HOAP_EVO" --json evaluate "$1" | python3 -c '
import json, sys
d = json.load(sys.stdin)
fell = [r["index"] for r in d["robots"] if r["fell_at_s"] is not None]
print(d["standing"], ",".join(map(str, fell)) or "-", d["status"])'
}

found=""
draws=0
for e in 0.01 0.02 0.03 0.04 0.05 0.06 0.07 0.08 0.09 0.10; do
  draws=$((draws + 1))
  group "$dir/trio_lift5_e$e.toml" dance_lift5.toml "$e"
  read -r up fell status < <(standing "$dir/trio_lift5_e$e.toml")
  echo "e = $e rad: lifts 5 cm: $up of 3 standing (fell: $fell; $status)"
  if [[ "$fell" == "2" ]]; then found=$e; break; fi
done
if [[ -z "$found" ]]; then
  echo "no e up to 0.10 rad made robot 2 alone fall ($draws draws)"
  exit 0
fi
echo "unstable individual: robot 2 with ankle-roll offsets of $found rad, found in $draws draws"
cp "$dir/trio_lift5_e$found.toml" "$dir/trio_unstable.toml"
group "$dir/trio_manual_fix.toml" dance.toml "$found"
read -r up fell status < <(standing "$dir/trio_manual_fix.toml")
echo "manual fix (lifts 2 cm): $up of 3 standing (fell: $fell; $status)"

cat > "$dir/ga-fix.toml" <<'TOML'
# The GA's fix of the unstable trio (scripts/paper_trio.sh): the designed
# dance optimised on the three robots that differ.
task = "dance"
algorithm = "nsga2"
islands = 1
population = 16
generations = 16
seed = 1

[init]
seeded_sigma = 0.2

[dance]
group = "trio_unstable.toml"
lift_genes = true
TOML
"$HOAP_EVO" -v run --config "$dir/ga-fix.toml" --out "$dir/ga-fix"
python3 - "$dir/ga-fix/front.json" <<'PY'
import json, sys
front = json.load(open(sys.argv[1]))
members = front["front"]
print(f"GA's fix: {len(members)} front members")
for m in members:
    print("  ", m["status"], {k: round(v, 4) for k, v in zip(front["objectives"], m["objectives"])},
          "standing", m.get("metrics", {}).get("standing"),
          "lifts", [round(m["genes"][i], 3) for i, n in enumerate(front["gene_names"]) if n.endswith(".lift")])
PY
