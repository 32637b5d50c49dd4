#!/usr/bin/env bash
# Sets up and runs every test of the project: the Rust test suites, the
# no_std/no-alloc build proofs, and the C, C++ and Python callers of the ABI.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
bash scripts/setup.sh
cargo test --locked
bash scripts/check-nostd.sh
bash tests/run-abi.sh
echo "all tests passed"
