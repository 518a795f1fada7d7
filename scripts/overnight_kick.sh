#!/usr/bin/env bash
# Overnight kick-distance optimisation: the paper's GA scale and beyond.
#
#   scripts/overnight_kick.sh [RUN_DIR] [extra hoap-evo run flags...]
#
# Uses scripts/configs/overnight-kick.toml (4 islands of 30, 120 generations,
# as the paper's 120-generation kick run, with migration on a ring). The run
# checkpoints after every generation: if it is stopped (Ctrl-C, reboot), run
# `hoap-evo resume RUN_DIR` to continue where it left off.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-runs/overnight-kick-$(date +%Y%m%d-%H%M%S)}
shift $(( $# > 0 ? 1 : 0 )) || true
cargo build --release --workspace --quiet
if [ -f "$dir/checkpoint.bin" ]; then
  exec ./target/release/hoap-evo resume "$dir"
fi
exec ./target/release/hoap-evo run --config scripts/configs/overnight-kick.toml --out "$dir" "$@"
