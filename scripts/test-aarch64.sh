#!/usr/bin/env bash
# The trainer on aarch64, under qemu-user: it cross-builds, its unit tests pass
# (the kernels' fixed-order tests and the check of matrixmultiply's NEON kernel
# against the blocked-FMA model among them), and it replays the committed golden
# run tests/golden/navigation-small bit for bit.
# Needs the rustup target and Debian's cross gcc and qemu-user, which
# `scripts/setup.sh --for-tests` installs.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
target=aarch64-unknown-linux-gnu
# On a machine where setup could not install them, say so loudly and check nothing
# (the x86-64 tests still run).
unavailable() { echo "test-aarch64: NOT RUN: $1 is not installed (scripts/setup.sh --for-tests); the aarch64 bits are unchecked" >&2; exit 0; }
rustup target list --installed | grep -qx "$target" || unavailable "the rustup target $target"
command -v aarch64-linux-gnu-gcc >/dev/null && command -v qemu-aarch64 >/dev/null || unavailable "gcc-aarch64-linux-gnu or qemu-user"
export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER=aarch64-linux-gnu-gcc
export CC_aarch64_unknown_linux_gnu=aarch64-linux-gnu-gcc
export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_RUNNER="qemu-aarch64 -L /usr/aarch64-linux-gnu"
cargo test --locked --release --target "$target" -p rmrl-gts-trainer --lib
cargo build --locked --release --target "$target" -p rmrl-gts-trainer --bin rmrl-gts
# The golden run (3 epochs of 2D navigation, 4 tasks x 5 episodes x 100 steps: 500-row
# batches, inner sums over two 256-blocks), trained on an x86-64 with AVX-512, replayed
# whole: training.csv, epochs.csv, θ and the engine, byte for byte.
qemu-aarch64 -L /usr/aarch64-linux-gnu "target/$target/release/rmrl-gts" verify --run tests/golden/navigation-small
