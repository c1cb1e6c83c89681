#!/usr/bin/env bash
# Sanitizer run of the C++ core: builds geodesia's _core with AddressSanitizer and
# UndefinedBehaviorSanitizer (the default) or ThreadSanitizer (GEODESIA_SANITIZER=thread), puts
# it in a copy of the package under build/sanitize-<kind>/pkg (the tree's own _core is left
# alone), and runs pytest on that copy with the sanitizer's runtime preloaded. Any report stops
# the process with an error, so the run fails on the first one.
#
#   tools/sanitize.sh                    # the C++-heavy subset of the suite (SUBSET below)
#   tools/sanitize.sh tests              # the whole suite (slow: ASan costs about 2-3x)
#   GEODESIA_SANITIZER=thread tools/sanitize.sh tests/test_riemannian_march.py
#   GEODESIA_SANITIZE=1 .ci/run          # .ci/run's switch (off by default): this after the install
#
# The build goes through pip and scikit-build-core like `pip install .` (an isolated build
# environment from PyPI: no cmake or ninja needed here), with the sanitizer flags added.
# Leak detection is off: CPython does not free everything at exit. The tests that time
# themselves against a bound (GIL release, Ctrl-C within 2 s) are deselected: the sanitizers
# slow the solvers several times.
set -euo pipefail
cd "$(dirname "$0")/.."
kind="${GEODESIA_SANITIZER:-address}"
case "$kind" in
  address)
    flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g"
    runtime=libasan.so ;;
  thread)
    flags="-fsanitize=thread -fno-omit-frame-pointer -g"
    runtime=libtsan.so ;;
  *)
    echo "tools/sanitize.sh: GEODESIA_SANITIZER: expected 'address' or 'thread', got '$kind'" >&2
    exit 2 ;;
esac
SUBSET=(
  tests/test_march_inputs.py tests/test_march_domain.py tests/test_progress.py
  tests/test_riemannian_metric.py tests/test_riemannian_march.py tests/test_spd_check.py
  tests/accuracy/test_isotropic_exact.py tests/accuracy/test_riemannian_exact.py tests/accuracy/test_bucket_queue.py
  tests/mesh/test_mesh_march.py tests/mesh/test_mesh_paths.py
)
build="build/sanitize-$kind"
rm -rf "$build/wheel" "$build/pkg"
python -m pip wheel . --no-deps -q -w "$build/wheel" \
  --config-settings=build-dir="$build/cmake" \
  --config-settings=cmake.build-type=RelWithDebInfo \
  --config-settings=cmake.define.CMAKE_CXX_FLAGS="$flags" \
  --config-settings=cmake.define.CMAKE_SHARED_LINKER_FLAGS="$flags"
python -m zipfile -e "$build"/wheel/geodesia-*.whl "$build/pkg"
export PYTHONPATH="$PWD/$build/pkg${PYTHONPATH:+:$PYTHONPATH}"
# the runtime first, and libstdc++ with it: python does not link it, and ASan's interceptor of
# __cxa_throw (C++ exceptions: a cancelled march) must find it when the runtime starts
LD_PRELOAD="$("${CXX:-g++}" -print-file-name="$runtime") $("${CXX:-g++}" -print-file-name=libstdc++.so)"
export LD_PRELOAD
export ASAN_OPTIONS="detect_leaks=0:halt_on_error=1:abort_on_error=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1"
if [ "$kind" = thread ]; then
  # libraries not built with TSan that run their own thread pools synchronise in ways it cannot
  # see (OpenBLAS's workers spin on flags): one thread each, so what TSan reports is ours
  export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
fi
python - "$PWD/$build/pkg" <<'EOF'
import sys

import geodesia._core as core

assert core.__file__.startswith(sys.argv[1]), f"the sanitized _core is not the one imported: {core.__file__}"
print(f"tools/sanitize.sh: testing {core.__file__}")
EOF
if [ "$#" -eq 0 ]; then set -- "${SUBSET[@]}"; fi
# --capture=sys: a report written to fd 2 reaches the log even when the process stops on it
python -m pytest -q -p no:cacheprovider --capture=sys -k "not gil and not ctrl_c" "$@"
