#!/usr/bin/env bash
# Builds and installs the Python package `rmrl_gts` into a virtual environment
# (target/python-venv) with `pip install ./python`, then runs its tests:
# against the C ABI through ctypes (librmrl_gts.so, built here), hypothesis
# property tests, the pytorch-maml-rl adapter, the README's example, and Ray
# campaigns on a local 2-CPU Ray instance against the trainer binary (built here).
# Usage: scripts/test-python.sh [pytest arguments]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
venv=target/python-venv
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
export PATH="$root/$venv/bin:$PATH"  # maturin, for the build
pip() { "$venv/bin/python" -m pip --disable-pip-version-check -q "$@"; }
pip install -r python/requirements-test.txt
# The build dependency (maturin) is installed above: no isolated build env to fetch.
pip install --no-build-isolation --force-reinstall --no-deps ./python
cargo build --locked --release -p rmrl-gts-ffi -p rmrl-gts-trainer --quiet
export RMRL_GTS_LIB="$root/target/release/librmrl_gts.so" RMRL_GTS_BIN="$root/target/release/rmrl-gts"
"$venv/bin/python" -m pytest -q python/tests "$@"
# The stub matches the module, and the package and its example type-check strictly.
(cd target && "$root/$venv/bin/python" -m mypy.stubtest rmrl_gts._native)
(cd python && "$root/$venv/bin/python" -m mypy --strict rmrl_gts examples)
