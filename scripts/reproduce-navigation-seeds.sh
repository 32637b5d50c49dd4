#!/usr/bin/env bash
# The paper's 2D-navigation comparison over seeds (Fig. 10 at N_epoch = 200,
# Table 3's metric): MAML (uniform) and RMRL-GTS trained on the boxes
# [-L, L]², L = 0.5, 1, 2, with SEEDS seeds each at the full default config;
# every run evaluated on the 625 test goals over [-3, 3]², then averaged per
# goal over its seeds (SPEC §8).
# Usage: scripts/reproduce-navigation-seeds.sh EPOCHS [SEEDS, default 5]
#   runs/navigation-seeds-EPOCHS/     every run (large; not committed)
#   results/navigation-seeds-EPOCHS/  per (L, strategy): aggregate.csv, summary.json,
#                                     heat map; per L: paired.md/.json (SPEC §8's
#                                     statistics); table.md, the three together
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
epochs=${1:?EPOCHS}
seeds=${2:-5}
bash scripts/setup.sh
cargo build --locked --release -p rmrl-gts-trainer --quiet
bin=target/release/rmrl-gts
runs=runs/navigation-seeds-$epochs
out=results/navigation-seeds-$epochs
rm -rf "$runs" "$out"
for half_width in 0.5 1 2; do
  for strategy in uniform rmrl_gts; do
    group=()
    for seed in $(seq 0 $((seeds - 1))); do
      run=$runs/L$half_width/$strategy/seed$seed
      "$bin" train --env navigation --half-width "$half_width" --strategy "$strategy" \
        --epochs "$epochs" --seed "$seed" --out "$run"
      "$bin" eval --run "$run"
      group+=("$run")
    done
    "$bin" aggregate --runs "${group[@]}" --out "$out/L$half_width/$strategy"
  done
done
# Per box: SPEC §8's paired comparison over seeds (paired.md / paired.json);
# table.md gathers the three.
table=$out/table.md
: > "$table"
for half_width in 0.5 1 2; do
  base=() cand=()
  for seed in $(seq 0 $((seeds - 1))); do
    base+=("$runs/L$half_width/uniform/seed$seed")
    cand+=("$runs/L$half_width/rmrl_gts/seed$seed")
  done
  "$bin" paired --baseline "${base[@]}" --candidate "${cand[@]}" --out "$out/L$half_width" >/dev/null
  cat "$out/L$half_width/paired.md" >> "$table"
  echo >> "$table"
done
cat "$table"
echo "results in $out"
