#!/usr/bin/env bash
# Re-trains the first EPOCHS epochs (default 1) of every committed run under
# results/ with `rmrl-gts verify` and writes the verdicts to
# results/verify-PATH.md, PATH the numerics path that ran (avx512, avx2,
# baseline): which runs this machine replays bit for bit, and where the others
# first differ. One file per path, so a replay on one CPU keeps the other's.
#   bash scripts/verify-results.sh [EPOCHS]
# Needs the MuJoCo build for the velocity runs (scripts/setup-mujoco.sh).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
epochs=${1:-1}
cargo build --locked --release -p rmrl-gts-trainer --features mujoco --quiet
# A copy, so that a rebuild of target/ meanwhile does not swap the binary under the loop.
bin=$(mktemp -d)/rmrl-gts
cp target/release/rmrl-gts "$bin"
rows=$(mktemp)
trap 'rm -f "$rows"' EXIT
# The CPU's name is only described here; which numerics path ran is what the
# binary itself reports on every verdict ("re-trained on PATH"), so this script
# keeps no second copy of the rule that picks it.
cpu=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //')
identical=0; differ=0
while IFS= read -r run; do
  dir=$(dirname "$run")
  if line=$(nice -n 10 "$bin" verify --run "$dir" --epochs "$epochs" 2>&1); then
    identical=$((identical + 1))
  else
    differ=$((differ + 1))
  fi
  line=${line#"rmrl-gts: "}
  line=${line#"$dir": }
  echo "| \`${dir#results/}\` | $line |" >> "$rows"
  echo "${dir#results/}: $line"
done < <(find results -name config.toml -path '*/*' | sort)
# Every verdict names the path it ran on; one run of this script is one path.
paths=$(sed -n 's/.* re-trained on \([a-z0-9]*\) .*/\1/p' "$rows" | sort -u)
if [ -z "$paths" ] || [ "$(echo "$paths" | wc -l)" -ne 1 ]; then
  echo "verify-results: the verdicts name no single numerics path: ${paths:-none}" >&2
  exit 1
fi
name=$paths
if [ -n "${RMRL_GTS_SIMD:-}" ]; then path="$name, forced"; else path="$name, the widest the CPU has"; fi
out=results/verify-$name.md
{
  echo "# Replays of the committed runs"
  echo
  echo "\`bash scripts/verify-results.sh $epochs\` on $(date -u +%Y-%m-%d): the first $epochs epoch(s) of every run"
  echo "re-trained from its config.toml and compared with its CSVs byte for byte (\`rmrl-gts verify\`)."
  echo "CPU: $cpu; numerics path: $path."
  echo
  echo "| run | verdict |"
  echo "|---|---|"
  cat "$rows"
  echo
  echo "$identical run(s) identical, $differ differ."
} > "$out"
echo "verify-results: $identical identical, $differ differ; $out"
