#!/usr/bin/env bash
# Sets up a fresh machine of this project's kind for building, testing and
# running. Idempotent; every install step of the project lives here.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
command -v cargo >/dev/null || { echo "setup: cargo (Rust toolchain) is required" >&2; exit 1; }
command -v cc >/dev/null && command -v c++ >/dev/null || { echo "setup: a C and C++ compiler are required" >&2; exit 1; }
command -v python3 >/dev/null || { echo "setup: python3 is required for the ctypes test" >&2; exit 1; }
cargo fetch --locked --manifest-path "$root/Cargo.toml" >/dev/null
echo "setup: done"
