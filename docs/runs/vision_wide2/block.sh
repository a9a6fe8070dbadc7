#!/usr/bin/env bash
# The validation block (make table's 7 maps x 30 worlds, seed 1,000,000, running on after a loss) for one system
# file, in two processes: bash docs/runs/vision_wide2/block.sh SYSTEM OUTPUT_DIR
set -euo pipefail
system=$1; out=$2
run() {
  for map in "$@"; do
    .venv/bin/python recipes/evaluate.py env=sapien policy=ours system="$system" scenario="$map" episodes=30 \
      seed=1000000 early_termination=false max_steps=500 num_cameras=4 num_threads=1 output_dir="$out/$map"
  done
}
run random_room hall square street > "$out.a.log" 2>&1 &
run courtyard corridor market > "$out.b.log" 2>&1 &
wait
