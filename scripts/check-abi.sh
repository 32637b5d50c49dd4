#!/usr/bin/env bash
# Compares librmrl_gts's ABI (tests/abi/describe.py: exported symbols, the
# header's prototypes, struct sizes, alignments and field offsets, constants and
# status codes) with the committed description include/rmrl_gts.abi.
# A fact gone or changed is a break: it fails unless the major version was
# bumped (and then asks for the new ABI to be recorded). Facts added are
# compatible, and fail only until recorded:
#   RMRL_GTS_BLESS_ABI=1 bash scripts/check-abi.sh
# Usage: scripts/check-abi.sh [HEADER] [LIBRARY]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
header=${1:-$root/include/rmrl_gts.h}
library=${2:-$root/target/release/librmrl_gts.so}
committed=$root/include/rmrl_gts.abi
major=$(sed -n 's/^version = "\([0-9]*\)\..*/\1/p' "$root/Cargo.toml" | head -n 1)
now=$(mktemp)
trap 'rm -f "$now"' EXIT
python3 "$root/tests/abi/describe.py" "$header" "$library" > "$now"
if [ -n "${RMRL_GTS_BLESS_ABI:-}" ]; then
  { echo "major $major"; cat "$now"; } > "$committed"
  echo "check-abi: recorded $(wc -l < "$now") facts of major $major in include/rmrl_gts.abi"
  exit 0
fi
was=$(sed -n 's/^major //p' "$committed")
removed=$(comm -23 <(grep -v '^major ' "$committed" | LC_ALL=C sort) <(LC_ALL=C sort "$now"))
added=$(comm -13 <(grep -v '^major ' "$committed" | LC_ALL=C sort) <(LC_ALL=C sort "$now"))
if [ -n "$removed" ]; then
  if [ "$major" = "$was" ]; then
    echo "check-abi: the ABI changed without a major-version bump (major is still $major); gone or changed:" >&2
  else
    echo "check-abi: major $was -> $major with a changed ABI: record it (RMRL_GTS_BLESS_ABI=1); gone or changed:" >&2
  fi
  echo "$removed" | sed 's/^/  /' >&2
  exit 1
fi
if [ -n "$added" ]; then
  echo "check-abi: the ABI grew (compatible): record it with RMRL_GTS_BLESS_ABI=1 bash scripts/check-abi.sh; added:" >&2
  echo "$added" | sed 's/^/  /' >&2
  exit 1
fi
echo "check-abi: the ABI is the committed one (major $major, $(wc -l < "$now") facts)"
