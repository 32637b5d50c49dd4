#!/usr/bin/env bash
# Sets up a fresh machine of this project's kind for building, testing and
# running. Idempotent; every install step of the project lives here.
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
echo "setup: done"
