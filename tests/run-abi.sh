#!/usr/bin/env bash
# Builds librmrl_gts, links the C11 and C++17 callers against both the static
# and the shared library, runs them (under valgrind when present), runs the
# Python ctypes caller, checks the SONAME, the exported symbols and the ABI
# against include/rmrl_gts.abi, and builds callers against an install through
# pkg-config and through the CMake package (cmake: Debian's package).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
cargo build --locked --release -p rmrl-gts-ffi --quiet
lib="$root/target/release"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
static_libs=(-lgcc_s -lutil -lrt -lpthread -lm -ldl -lc)
cflags=(-std=c11 -Wall -Wextra -Werror -pedantic "-I$root/include")
cxxflags=(-std=c++17 -Wall -Wextra -Werror -pedantic "-I$root/include")

cc "${cflags[@]}" tests/c/curriculum.c "$lib/librmrl_gts.a" "${static_libs[@]}" -o "$out/c_static"
# The build tree has librmrl_gts.so only; programs linked against it load its SONAME
# (librmrl_gts.so.MAJOR), so they link against a folder laid out as an install is.
version=$(bash scripts/lib-version.sh)
major=${version%%.*}
shared="$out/lib"
mkdir -p "$shared"
cp "$lib/librmrl_gts.so" "$shared/librmrl_gts.so.$major"
ln -s "librmrl_gts.so.$major" "$shared/librmrl_gts.so"
cc "${cflags[@]}" tests/c/curriculum.c -L"$shared" -lrmrl_gts -Wl,-rpath,"$shared" -lm -o "$out/c_shared"
c++ "${cxxflags[@]}" tests/cpp/curriculum.cpp "$lib/librmrl_gts.a" "${static_libs[@]}" -o "$out/cpp_static"
c++ "${cxxflags[@]}" tests/cpp/curriculum.cpp -L"$shared" -lrmrl_gts -Wl,-rpath,"$shared" -o "$out/cpp_shared"

run() {
  echo "== $1"
  if command -v valgrind >/dev/null; then
    valgrind --quiet --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite,indirect,possible "$out/$1"
  else
    "$out/$1"
  fi
}
cc "${cflags[@]}" tests/c/readme_example.c "$lib/librmrl_gts.a" "${static_libs[@]}" -o "$out/readme_example"
# The header-only C++ wrapper, include/rmrl_gts.hpp.
c++ "${cxxflags[@]}" tests/cpp/wrapper.cpp "$lib/librmrl_gts.a" "${static_libs[@]}" -o "$out/wrapper_static"
c++ "${cxxflags[@]}" tests/cpp/wrapper.cpp -L"$shared" -lrmrl_gts -Wl,-rpath,"$shared" -o "$out/wrapper_shared"
for bin in c_static c_shared cpp_static cpp_shared wrapper_static wrapper_shared; do run "$bin"; done
run readme_example && echo "README example: 1 passed, 0 failed"

echo "== python ctypes"
python3 tests/python/drive.py "$lib/librmrl_gts.so"

echo "== shared library: SONAME and exported symbols"
soname=$(readelf -d "$lib/librmrl_gts.so" | sed -n 's/.*Library soname: \[\(.*\)\]/\1/p')
[ "$soname" = "librmrl_gts.so.$major" ] || { echo "SONAME is '$soname', not librmrl_gts.so.$major" >&2; exit 1; }
foreign=$(nm -D --defined-only "$lib/librmrl_gts.so" | awk '{print $3}' | grep -v '^rmrl_gts_' || true)
[ -z "$foreign" ] || { echo "librmrl_gts.so exports symbols beyond rmrl_gts_*: $foreign" >&2; exit 1; }
echo "SONAME $soname; $(nm -D --defined-only "$lib/librmrl_gts.so" | wc -l) symbols, every one rmrl_gts_*"

echo "== ABI against include/rmrl_gts.abi"
bash scripts/check-abi.sh "$root/include/rmrl_gts.h" "$lib/librmrl_gts.so"
# The check catches a changed struct: RmrlGtsConfig.seed narrowed, at the same major.
sed 's/uint64_t seed;/uint32_t seed;/' include/rmrl_gts.h > "$out/changed.h"
if bash scripts/check-abi.sh "$out/changed.h" "$lib/librmrl_gts.so" 2> "$out/abi.err"; then
  echo "check-abi accepted a changed struct" >&2; exit 1
fi
grep -q "without a major-version bump" "$out/abi.err" && grep -q "field RmrlGtsConfig.seed offset 56 size 8" "$out/abi.err" ||
  { cat "$out/abi.err" >&2; exit 1; }
echo "check-abi refuses a changed struct at the same major: 1 passed, 0 failed"

echo "== pkg-config"
prefix="$out/prefix"
bash scripts/install-lib.sh "$prefix" >/dev/null
export PKG_CONFIG_PATH="$prefix/lib/pkgconfig"
read -ra pkg_flags <<< "$(pkg-config --cflags --libs rmrl_gts)"
cc "${cflags[@]}" tests/c/curriculum.c "${pkg_flags[@]}" -Wl,-rpath,"$prefix/lib" -lm -o "$out/c_pkgconfig"
"$out/c_pkgconfig" | tail -n 1
# The installed program loads the library by its SONAME link.
readelf -d "$out/c_pkgconfig" | grep -q "Shared library: \[librmrl_gts.so.$major\]" || { echo "c_pkgconfig does not need librmrl_gts.so.$major" >&2; exit 1; }
[ -L "$prefix/lib/librmrl_gts.so" ] && [ -L "$prefix/lib/librmrl_gts.so.$major" ] || { echo "the .so links are not installed" >&2; exit 1; }
pkg-config --static --libs rmrl_gts | grep -q -- "-lpthread" || { echo "rmrl_gts.pc lacks its static libs"; exit 1; }

echo "== CMake package"
cmake -S tests/cmake -B "$out/cmake" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$out/cmake" -j 2 >/dev/null
for bin in c_shared c_static cpp_shared cpp_static wrapper_shared; do
  "$out/cmake/$bin" | tail -n 1
done
readelf -d "$out/cmake/c_shared" | grep -q "Shared library: \[librmrl_gts.so.$major\]" || { echo "the CMake-built program does not need librmrl_gts.so.$major" >&2; exit 1; }
# A version the package does not satisfy is refused.
sed 's/find_package(rmrl_gts 0.1 REQUIRED)/find_package(rmrl_gts 9.0 REQUIRED)/' tests/cmake/CMakeLists.txt > "$out/CMakeLists.newer"
mkdir -p "$out/newer" && cp "$out/CMakeLists.newer" "$out/newer/CMakeLists.txt" && cp -r tests/c tests/cpp "$out/"
if cmake -S "$out/newer" -B "$out/cmake-newer" -DCMAKE_PREFIX_PATH="$prefix" >/dev/null 2>&1; then
  echo "find_package(rmrl_gts 9.0) was satisfied by $version" >&2; exit 1
fi
echo "CMake: C and C++, shared and static, built and run; 9.0 refused: 1 passed, 0 failed"
