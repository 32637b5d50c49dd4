#!/usr/bin/env bash
# The paper's experiments in the order of issue 32, each a campaign under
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
# A copy, so that rebuilding target/ while the campaign runs does not swap its binary.
bin=$(mktemp -d)/rmrl-gts
cp target/release/rmrl-gts "$bin"
campaign() { nice -n 19 "$bin" campaign "configs/paper/$1.toml" --out "results/campaigns/$1" "${@:2}"; }
beyond() { nice -n 19 "$bin" campaign "configs/beyond/$1.toml" --out "results/campaigns/$1" "${@:2}"; }
# Done: navigation (runs 1, 2, 5), HalfCheetah-Vel and Ant-Vel at N_epoch 200 (runs 3, 4).
campaign navigation-strategies-L1
campaign navigation-boxes
campaign halfcheetah-vel --last-stage 1
campaign ant-vel --last-stage 0
# Beyond the paper (issue 31, SPEC §9), short: the interpolation ablation and 3D navigation.
beyond navigation-interpolation-L1
beyond navigation-3d
# Open (issue 32), in its order:
campaign ant-vel --stage 1          # 1.1: Approaches I and II at N_epoch 200 (Fig. 6 on Ant), about 9 h
campaign halfcheetah-vel --stage 3  # 1.2: MAML and RMRL-GTS at N_epoch 1000 (Table 2), about 12 h
campaign ant-vel --stage 3          # 1.2: the same on Ant (Table 1), about 44 h
campaign halfcheetah-vel --stage 2  # 1.3: N_epoch 600 (Figs. 7-9)
campaign ant-vel --stage 2          # 1.3: the same on Ant
