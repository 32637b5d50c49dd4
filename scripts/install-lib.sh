#!/usr/bin/env bash
# Installs librmrl_gts (.so and .a), its header, rmrl_gts.pc and the CMake
# package (lib/cmake/rmrl_gts) under PREFIX (default /usr/local). Usage: scripts/install-lib.sh [PREFIX]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
prefix=${1:-/usr/local}
version=$(bash "$root/scripts/lib-version.sh")
cargo build --locked --release -p rmrl-gts-ffi --quiet --manifest-path "$root/Cargo.toml"
install -d "$prefix/lib/pkgconfig" "$prefix/include"
install -m 644 "$root/target/release/librmrl_gts.a" "$prefix/lib/"
# The versioned file, its SONAME link (librmrl_gts.so.MAJOR, what programs load) and
# the development link (librmrl_gts.so, what -lrmrl_gts finds), as distributions lay them.
major=${version%%.*}
install -m 755 "$root/target/release/librmrl_gts.so" "$prefix/lib/librmrl_gts.so.$version"
ln -sf "librmrl_gts.so.$version" "$prefix/lib/librmrl_gts.so.$major"
ln -sf "librmrl_gts.so.$major" "$prefix/lib/librmrl_gts.so"
install -m 644 "$root/include/rmrl_gts.h" "$root/include/rmrl_gts.hpp" "$prefix/include/"
cat > "$prefix/lib/pkgconfig/rmrl_gts.pc" <<PC
prefix=$prefix
libdir=\${prefix}/lib
includedir=\${prefix}/include

Name: rmrl_gts
Description: RMRL-GTS curriculum engine for meta-RL task sampling
Version: $version
Cflags: -I\${includedir}
Libs: -L\${libdir} -lrmrl_gts
Libs.private: -lgcc_s -lutil -lrt -lpthread -lm -ldl -lc
PC
# The CMake package: find_package(rmrl_gts) and the targets rmrl_gts::rmrl_gts(_static).
install -d "$prefix/lib/cmake/rmrl_gts"
minor=$(echo "$version" | cut -d. -f2)
for f in rmrl_gtsConfig rmrl_gtsConfigVersion; do
  sed -e "s/@VERSION@/$version/g" -e "s/@MAJOR@/$major/g" -e "s/@MINOR@/$minor/g" "$root/ffi/cmake/$f.cmake.in" > "$prefix/lib/cmake/rmrl_gts/$f.cmake"
done
echo "installed librmrl_gts $version under $prefix"
