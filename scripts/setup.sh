#!/usr/bin/env bash
# Sets up a fresh machine of this project's kind for building and running;
# with --for-tests, also for every test. Idempotent; every install step of the
# project lives here (MuJoCo's in setup-mujoco.sh).
# Usage: scripts/setup.sh [--for-tests]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
command -v cargo >/dev/null || { echo "setup: cargo (Rust toolchain) is required" >&2; exit 1; }
command -v cc >/dev/null && command -v c++ >/dev/null || { echo "setup: a C and C++ compiler are required" >&2; exit 1; }
command -v python3 >/dev/null || { echo "setup: python3 is required for the ctypes test" >&2; exit 1; }
# rustfmt and clippy come with this machine kind's toolchain (rustup cannot fetch
# components here: no network but the package registries).
for tool in fmt clippy; do
  cargo "$tool" --version >/dev/null 2>&1 || { echo "setup: cargo $tool (the rustup component) is required" >&2; exit 1; }
done
cargo fetch --locked --manifest-path "$root/Cargo.toml" >/dev/null
if [ "${1:-}" = --for-tests ]; then
  apt() { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$@" >/dev/null; }
  # The kill-at-any-write test injects faults with strace (shipped with this machine kind);
  # the CMake package's consumers build with Debian's cmake.
  command -v strace >/dev/null || apt strace
  command -v cmake >/dev/null || apt cmake
  # The aarch64 replay (scripts/test-aarch64.sh): rustup's target, Debian's cross gcc and
  # qemu-user. A machine that reaches neither server still tests everything else, and
  # test-aarch64.sh then says loudly that the aarch64 bits are unchecked.
  target=aarch64-unknown-linux-gnu
  rustup target list --installed 2>/dev/null | grep -qx "$target" || rustup target add "$target" >/dev/null 2>&1 ||
    echo "setup: the rustup target $target could not be installed" >&2
  if ! command -v aarch64-linux-gnu-gcc >/dev/null || ! command -v qemu-aarch64 >/dev/null; then
    apt gcc-aarch64-linux-gnu libc6-dev-arm64-cross qemu-user || echo "setup: gcc-aarch64-linux-gnu or qemu-user could not be installed" >&2
  fi
fi
echo "setup: done"
