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
tmp=$(mktemp)
cpu=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //')
if grep -qw avx512f /proc/cpuinfo; then cpu="$cpu, with AVX-512"; widest=avx512
elif grep -qw avx2 /proc/cpuinfo && grep -qw fma /proc/cpuinfo; then cpu="$cpu, AVX2 without AVX-512"; widest=avx2
else widest=baseline; fi
name=${RMRL_GTS_SIMD:-$widest}
path=${RMRL_GTS_SIMD:+$RMRL_GTS_SIMD, forced}
path=${path:-$widest, the widest the CPU has}
out=results/verify-$name.md
identical=0; differ=0
{
  echo "# Replays of the committed runs"
  echo
  echo "\`bash scripts/verify-results.sh $epochs\` on $(date -u +%Y-%m-%d): the first $epochs epoch(s) of every run"
  echo "re-trained from its config.toml and compared with its CSVs byte for byte (\`rmrl-gts verify\`)."
  echo "CPU: $cpu; numerics path: $path."
  echo
  echo "| run | verdict |"
  echo "|---|---|"
} > "$tmp"
while IFS= read -r run; do
  dir=$(dirname "$run")
  if line=$(nice -n 10 "$bin" verify --run "$dir" --epochs "$epochs" 2>&1); then
    identical=$((identical + 1))
  else
    differ=$((differ + 1))
  fi
  line=${line#"rmrl-gts: "}
  line=${line#"$dir": }
  echo "| \`${dir#results/}\` | $line |" >> "$tmp"
  echo "${dir#results/}: $line"
done < <(find results -name config.toml -path '*/*' | sort)
{
  echo
  echo "$identical run(s) identical, $differ differ."
} >> "$tmp"
mv "$tmp" "$out"
echo "verify-results: $identical identical, $differ differ; $out"
