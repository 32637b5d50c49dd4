#!/usr/bin/env bash
# The trainer on aarch64, under qemu-user: it cross-builds, its unit tests pass
# (the kernels' fixed-order tests and the check of matrixmultiply's NEON kernel
# against the blocked-FMA model among them), and a short 2D-navigation run gives
# training.csv, epochs.csv and the checkpoint byte for byte as on this machine.
# Installs what it needs: the rustup target and Debian's cross gcc and qemu-user.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
target=aarch64-unknown-linux-gnu
# The target comes from rustup's server and the tools from Debian's: on a machine
# that reaches neither, say so loudly and check nothing (the x86-64 tests still run).
unavailable() { echo "test-aarch64: NOT RUN: $1 could not be installed here; the aarch64 bits are unchecked" >&2; exit 0; }
rustup target list --installed | grep -qx "$target" || rustup target add "$target" || unavailable "the rustup target $target"
if ! command -v aarch64-linux-gnu-gcc >/dev/null || ! command -v qemu-aarch64 >/dev/null; then
  { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq gcc-aarch64-linux-gnu libc6-dev-arm64-cross qemu-user >/dev/null; } ||
    unavailable "gcc-aarch64-linux-gnu or qemu-user"
fi
export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER=aarch64-linux-gnu-gcc
export CC_aarch64_unknown_linux_gnu=aarch64-linux-gnu-gcc
export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_RUNNER="qemu-aarch64 -L /usr/aarch64-linux-gnu"
cargo test --locked --release --target "$target" -p rmrl-gts-trainer --lib
cargo build --locked --release --target "$target" -p rmrl-gts-trainer --bin rmrl-gts
cargo build --locked --release -p rmrl-gts-trainer --bin rmrl-gts
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# 4 tasks x 5 episodes x 100 steps: 500-row batches, inner sums over two 256-blocks.
args=(train --env navigation --epochs 3 --tasks 4 --episodes 5)
target/release/rmrl-gts "${args[@]}" --out "$work/native" >/dev/null 2>&1
qemu-aarch64 -L /usr/aarch64-linux-gnu "target/$target/release/rmrl-gts" "${args[@]}" --out "$work/aarch64" >/dev/null 2>&1
for f in training.csv epochs.csv; do
  cmp "$work/native/$f" "$work/aarch64/$f" || { echo "test-aarch64: $f differs from this machine's" >&2; exit 1; }
done
python3 - "$work" <<'PY'
import json, sys
a, b = (json.load(open(f"{sys.argv[1]}/{d}/checkpoint.json")) for d in ("native", "aarch64"))
for key in ("config", "epoch", "theta", "engine"):
    if a[key] != b[key]:
        sys.exit(f"test-aarch64: the checkpoint's {key} differs from this machine's")
PY
echo "test-aarch64: aarch64 (qemu) gives this machine's bits: training.csv, epochs.csv, θ and the engine"
