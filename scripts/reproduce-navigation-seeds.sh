#!/usr/bin/env bash
# The paper's 2D-navigation comparison over seeds (Fig. 10 at N_epoch = 200,
# Table 3's metric): MAML (uniform) and RMRL-GTS trained on the boxes
# [-L, L]², L = 0.5, 1, 2, with SEEDS seeds each at the full default config;
# every run evaluated on the 625 test goals over [-3, 3]², then averaged per
# goal over its seeds (SPEC §8).
# Usage: scripts/reproduce-navigation-seeds.sh EPOCHS [SEEDS, default 5]
#   runs/navigation-seeds-EPOCHS/     every run (large; not committed)
#   results/navigation-seeds-EPOCHS/  per (L, strategy): aggregate.csv, summary.json,
#                                     heat map; seeds.csv (each run's metrics); table.md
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
# seeds.csv: every run's own metrics; table.md: the seed-averaged metric (SPEC §8)
# beside the spread of the per-seed values.
python3 - "$runs" "$out" "$seeds" <<'PY'
import csv, json, statistics, sys
runs, out, seeds = sys.argv[1], sys.argv[2], int(sys.argv[3])
names = {"uniform": "MAML", "rmrl_gts": "RMRL-GTS"}
rows, table = [], []
for half_width in ("0.5", "1", "2"):
    cells = {}
    for strategy in ("uniform", "rmrl_gts"):
        per_seed = []
        for seed in range(seeds):
            s = json.load(open(f"{runs}/L{half_width}/{strategy}/seed{seed}/summary.json"))
            rows.append([half_width, strategy, seed, s["mean_post"], s["mean_post_in_box"], s["mean_pre"]])
            per_seed.append(s["mean_post"])
        averaged = json.load(open(f"{out}/L{half_width}/{strategy}/summary.json"))["mean_post"]
        spread = f"{min(per_seed):.2f} … {max(per_seed):.2f}"
        cells[strategy] = f"{averaged:.2f} (seeds {spread})"
    table.append(f"| L = {half_width} | {cells['uniform']} | {cells['rmrl_gts']} |")
with open(f"{out}/seeds.csv", "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["half_width", "strategy", "seed", "mean_post", "mean_post_in_box", "mean_pre"])
    w.writerows(rows)
with open(f"{out}/table.md", "w") as f:
    f.write(f"Mean score after adaptation over the 625 test goals, |x|, |y| <= 3, averaged per goal over {seeds} seeds\n\n")
    f.write(f"| training box | {names['uniform']} | {names['rmrl_gts']} |\n|---|---|---|\n")
    f.write("\n".join(table) + "\n")
print(open(f"{out}/table.md").read())
PY
echo "results in $out"
