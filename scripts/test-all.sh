#!/usr/bin/env bash
# Sets up and runs every test of the project: rustfmt, clippy and rustdoc with
# warnings as errors, the Rust test suites (MuJoCo ones included, on MuJoCo
# installed by scripts/setup-mujoco.sh), the no_std/no-alloc build proofs, and
# the C, C++ and Python (ctypes) callers of the ABI, and the Python package.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
bash scripts/setup.sh --for-tests
bash scripts/setup-mujoco.sh
# Style, lints and docs hold with warnings as errors, MuJoCo feature included.
cargo fmt --all --check
cargo clippy --locked --workspace --all-targets --features rmrl-gts-trainer/mujoco -- -D warnings
RUSTDOCFLAGS=-Dwarnings cargo doc --locked --workspace --no-deps --features rmrl-gts-trainer/mujoco
# The default build (the main job's: 2D navigation, no MuJoCo) must keep compiling.
cargo check --locked -p rmrl-gts-trainer --all-targets
cargo test --locked --features rmrl-gts-trainer/mujoco
# The 32 KiB stack bound holds unoptimised too (cargo test builds with opt-level 2).
cargo test --locked -p rmrl-gts-ffi --test stack --profile dev
bash scripts/check-nostd.sh
bash tests/run-abi.sh
bash scripts/test-python.sh
# The trainer cross-built for aarch64 and run under qemu-user: the same bits.
bash scripts/test-aarch64.sh
echo "all tests passed"
