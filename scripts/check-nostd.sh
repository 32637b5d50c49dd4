#!/usr/bin/env bash
# Proves the core is no_std and allocation-free by building it twice:
#  1. on the host, linked into a no_std staticlib with a panic handler and no
#     global allocator (checks/nostd, its own workspace with panic = "abort");
#  2. for thumbv7em-none-eabihf (a target with no std at all), when rustup can
#     install that target here. Where it cannot, step 1 stands alone and says so.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
cargo build --locked --manifest-path checks/nostd/Cargo.toml --release --quiet
echo "no_std check: host staticlib without std or allocator built"
target=thumbv7em-none-eabihf
if ! rustup target list --installed 2>/dev/null | grep -qx "$target"; then
  rustup target add "$target" >/dev/null 2>&1 || true
fi
if rustup target list --installed 2>/dev/null | grep -qx "$target"; then
  cargo build --locked -p rmrl-gts-core --release --quiet --target "$target"
  echo "no_std check: core built for $target"
  # The probe (the paper's 1D engine, EngineOf<30, 40>, in a static) linked for the
  # target with LTO: what a firmware image carries for it, by section.
  cargo build --locked --manifest-path checks/nostd/Cargo.toml --release --quiet --target "$target"
  archive=checks/nostd/target/$target/release/librmrl_gts_nostd_check.a
  if command -v llvm-size >/dev/null; then
    # Only the probe's own object: the archive also carries all of compiler_builtins,
    # which a linker keeps only in part.
    llvm-size -A "$archive" | awk -v target="$target" '
      /\(ex / { mine = ($1 ~ /^rmrl_gts_nostd_check/) } !mine { next }
      $1 ~ /^\.text/ { text += $2 } $1 ~ /^\.rodata/ { rodata += $2 }
      $1 ~ /^\.data/ { data += $2 } $1 ~ /^\.bss/ { bss += $2 }
      END { printf "no_std check: %s, the paper'"'"'s 1D engine in a static: code %d B, read-only data %d B, .data %d B, .bss %d B (its state)\n", target, text, rodata, data, bss }'
  fi
else
  echo "no_std check: $target could not be installed here; host check only"
fi
