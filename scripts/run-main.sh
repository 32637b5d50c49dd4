#!/usr/bin/env bash
# The main job on the embedded default: meta-trains a 2D-navigation policy
# with RMRL-GTS task sampling (SPEC §7 defaults: 20 tasks x 20 episodes x 100
# steps per epoch; 30 epochs here), evaluates it on the paper's test grid and
# prints where its results and figures are. Usage: scripts/run-main.sh [OUT]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
bash scripts/setup.sh
out=${1:-runs/main}
cargo build --locked --release -p rmrl-gts-trainer --quiet
bin=target/release/rmrl-gts
# A fresh run each time: only a folder this script made before (a run folder) or
# nothing is removed, so `run-main.sh .` or a typo cannot delete other files.
if [ -e "$out" ]; then
  if [ -d "$out" ] && [ -f "$out/config.toml" ] && [ -f "$out/checkpoint.json" ] && [ -z "$(find "$out" -mindepth 1 -type d -print -quit)" ]; then
    rm -rf "$out"
  else
    echo "run-main: $out exists and is not a run folder of this script; choose another OUT" >&2
    exit 1
  fi
fi
"$bin" train --out "$out" --epochs 30
"$bin" eval --run "$out"
echo
echo "results in $out:"
echo "  training.csv       every training task: epoch, task, score before / after adaptation"
echo "  epochs.csv         per-epoch means and trust-region step"
echo "  timings.csv        where each epoch's wall time went"
echo "  provenance.json    the build, numerics path and CPU that trained it"
echo "  learning_curve.png (and .svg)"
echo "  eval.csv, summary.json   the 625 test goals over [-3, 3]^2 (Table 3 metric: mean_post)"
echo "  heatmap.png (and .svg)   score after adaptation over the test grid (Fig. 10)"
