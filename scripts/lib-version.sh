#!/usr/bin/env bash
# Prints librmrl_gts's version (the rmrl-gts-ffi package's), as Cargo resolves it.
# Usage: scripts/lib-version.sh [major]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
version=$(cargo metadata --locked --no-deps --format-version 1 --manifest-path "$root/Cargo.toml" |
  python3 -c 'import json, sys; print(next(p["version"] for p in json.load(sys.stdin)["packages"] if p["name"] == "rmrl-gts-ffi"))')
if [ "${1:-}" = major ]; then echo "${version%%.*}"; else echo "$version"; fi
