#!/usr/bin/env bash
# Reproduces results/navigation-100: 100 epochs at the full default 2D-navigation
# config (L = 0.5, 20 tasks x 20 episodes x 100 steps), uniform sampling (MAML)
# and RMRL-GTS, seed 0 each, then their evaluation and an overlay of the curves.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
bash scripts/setup.sh
cargo build --locked --release -p rmrl-gts-trainer --quiet
bin=target/release/rmrl-gts
out=results/navigation-100
for strategy in uniform rmrl_gts; do
  rm -rf "$out/$strategy"
  "$bin" train --out "$out/$strategy" --strategy "$strategy" --epochs 100 --seed 0
  "$bin" eval --run "$out/$strategy"
done
"$bin" compare --runs "$out/uniform" "$out/rmrl_gts" --out "$out/learning_curves"
