#!/usr/bin/env bash
# Reproduces a committed result set: ENV for EPOCHS epochs at the full default
# config of that benchmark (SPEC §7), uniform sampling (MAML) and RMRL-GTS, seed 0
# each; then each run's evaluation (SPEC §8), an overlay of the learning curves
# and the paired comparison (paired.md / paired.json).
# Usage: scripts/reproduce.sh ENV EPOCHS   -> results/ENV-EPOCHS/
#   scripts/reproduce.sh navigation 100
#   scripts/reproduce.sh halfcheetah-vel 50
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
env=${1:?ENV: navigation, halfcheetah-vel or ant-vel}
epochs=${2:?EPOCHS}
bash scripts/setup.sh
features=()
if [ "$env" != navigation ]; then
  bash scripts/setup-mujoco.sh
  features=(--features mujoco)
fi
cargo build --locked --release -p rmrl-gts-trainer "${features[@]}" --quiet
bin=target/release/rmrl-gts
out=results/$env-$epochs
for strategy in uniform rmrl_gts; do
  rm -rf "$out/$strategy"
  "$bin" train --env "$env" --out "$out/$strategy" --strategy "$strategy" --epochs "$epochs" --seed 0
  "$bin" eval --run "$out/$strategy"
done
"$bin" compare --runs "$out/uniform" "$out/rmrl_gts" --out "$out/learning_curves"
# SPEC §8's comparison; with one seed it has no interval and settles nothing.
"$bin" paired --baseline "$out/uniform" --candidate "$out/rmrl_gts" --out "$out"
echo "results in $out"
