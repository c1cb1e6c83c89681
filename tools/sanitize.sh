#!/usr/bin/env bash
# Build the core with AddressSanitizer and UndefinedBehaviorSanitizer and run the test suite
# against it (not part of CI: it takes a few minutes). Usage: tools/sanitize.sh [pytest args]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cmake -S "$root" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined -fno-omit-frame-pointer" \
  -Dnanobind_DIR="$(python -c 'import nanobind; print(nanobind.cmake_dir())')" \
  -DPython_EXECUTABLE="$(command -v python)" >/dev/null
cmake --build "$work/build" >/dev/null
mkdir -p "$work/pkg"
cp -r "$root/src/geodesia" "$work/pkg/"
cp "$work"/build/_core*.so "$work/pkg/geodesia/"
cp -r "$root/sample_data" "$work/pkg/geodesia/sample_data"
cd "$root"
LD_PRELOAD="$(g++ -print-file-name=libasan.so) $(g++ -print-file-name=libubsan.so)" \
ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
PYTHONPATH="$work/pkg" python -m pytest -q -p no:cacheprovider -k "not gil and not ctrl_c" "$@"
