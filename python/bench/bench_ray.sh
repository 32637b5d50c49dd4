#!/usr/bin/env bash
# The cost of running a campaign through a local Ray instance, and its
# throughput with one and two concurrent runs, against `rmrl-gts campaign`, on
# python/bench/ray-overhead.toml (4 runs of 2D navigation, 30 epochs each at
# the full default config, evaluation included). Needs `bash scripts/test-python.sh`
# first (the virtual environment with rmrl_gts and Ray, and the release binary).
# Prints each wall time and checks that every way ends with the same files.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin=$root/target/release/rmrl-gts
py=$root/target/python-venv/bin/python
plan=$root/python/bench/ray-overhead.toml
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
seconds() { local start; start=$(date +%s.%N); (cd "$work" && "$@" >/dev/null 2>&1); echo "$(date +%s.%N) - $start" | bc; }
echo "rmrl-gts campaign, one run at a time on 2 threads: $(seconds "$bin" campaign "$plan" --out "$work/a") s"
ray() { seconds "$py" -m rmrl_gts.campaign "$plan" --out "$work/$1" --binary "$bin" --num-cpus "$2" --threads "$3"; }
echo "Ray, one run at a time on 2 threads:               $(ray b 2 2) s"
echo "Ray, one run at a time on 1 thread:                $(ray c 1 1) s"
echo "Ray, two runs at a time on 1 thread each:          $(ray d 2 1) s"
# Same results: everything but the wall-time columns (and the byte count they change) and Ray's log.
for d in b c d; do
  diff -rq -x timings.csv -x provenance.json -x checkpoint.json -x ray-campaign.log "$work/a" "$work/$d" >/dev/null && echo "$d: the same files as rmrl-gts campaign"
done
