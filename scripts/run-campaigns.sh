#!/usr/bin/env bash
# The paper's experiments (issue 11) in their order, each a campaign under
# results/campaigns/: run again to continue where it stopped (every run
# resumes from its last checkpoint, finished runs are kept). Long: see each
# plan's header for its compute, `rmrl-gts campaign PLAN --out DIR --status`
# for what is left. Commit results/campaigns/ as it goes, each touched campaign's report made
# again first with `--report-only` (tests/results.rs requires reports that match their runs).
#   nohup nice bash scripts/run-campaigns.sh > campaigns.log 2>&1 &
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
bash scripts/setup.sh
bash scripts/setup-mujoco.sh
cargo build --locked --release -p rmrl-gts-trainer --features mujoco --quiet
campaign() { nice -n 19 target/release/rmrl-gts campaign "configs/paper/$1.toml" --out "results/campaigns/$1" "${@:2}"; }
campaign navigation-strategies-L1        # run 2: the four strategies and the weight ablation, L = 1
campaign halfcheetah-vel --last-stage 1  # run 3: MAML and RMRL-GTS, then Approaches I and II, N_epoch 200
campaign ant-vel --last-stage 0          # run 4: MAML and RMRL-GTS, N_epoch 200 (Figs. 4, 5)
campaign navigation-boxes                # runs 1 and 5: L = 0.5, 1, 2 at N_epoch 200 (Fig. 10) and 1000 (Table 3)
campaign halfcheetah-vel                 # run 6, beyond this machine: N_epoch 600 and 1000
campaign ant-vel                         # run 6: Approaches I and II, N_epoch 600 and 1000
