#!/usr/bin/env bash
# Builds librmrl_gts, links the C11 and C++17 callers against both the static
# and the shared library, runs them (under valgrind when present), runs the
# Python ctypes caller, and checks the installed pkg-config file.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
cargo build --release -p rmrl-gts-ffi --quiet
lib="$root/target/release"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
static_libs="-lgcc_s -lutil -lrt -lpthread -lm -ldl -lc"
cflags="-std=c11 -Wall -Wextra -Werror -pedantic -I$root/include"
cxxflags="-std=c++17 -Wall -Wextra -Werror -pedantic -I$root/include"

cc $cflags tests/c/curriculum.c "$lib/librmrl_gts.a" $static_libs -o "$out/c_static"
cc $cflags tests/c/curriculum.c -L"$lib" -lrmrl_gts -Wl,-rpath,"$lib" -lm -o "$out/c_shared"
c++ $cxxflags tests/cpp/curriculum.cpp "$lib/librmrl_gts.a" $static_libs -o "$out/cpp_static"
c++ $cxxflags tests/cpp/curriculum.cpp -L"$lib" -lrmrl_gts -Wl,-rpath,"$lib" -o "$out/cpp_shared"

run() {
  echo "== $1"
  if command -v valgrind >/dev/null; then
    valgrind --quiet --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite,indirect,possible "$out/$1"
  else
    "$out/$1"
  fi
}
cc $cflags tests/c/readme_example.c "$lib/librmrl_gts.a" $static_libs -o "$out/readme_example"
for bin in c_static c_shared cpp_static cpp_shared; do run "$bin"; done
run readme_example && echo "README example: 1 passed, 0 failed"

echo "== python ctypes"
python3 tests/python/drive.py "$lib/librmrl_gts.so"

echo "== pkg-config"
prefix="$out/prefix"
bash scripts/install-lib.sh "$prefix" >/dev/null
export PKG_CONFIG_PATH="$prefix/lib/pkgconfig"
cc $cflags tests/c/curriculum.c $(pkg-config --cflags --libs rmrl_gts) -Wl,-rpath,"$prefix/lib" -lm -o "$out/c_pkgconfig"
"$out/c_pkgconfig" | tail -n 1
pkg-config --static --libs rmrl_gts | grep -q -- "-lpthread" || { echo "rmrl_gts.pc lacks its static libs"; exit 1; }
