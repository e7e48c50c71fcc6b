#!/usr/bin/env bash
# The whole test suite under AddressSanitizer, LeakSanitizer and UndefinedBehaviorSanitizer:
# configures and builds build-asan/ (CDPR_SANITIZE, RelWithDebInfo, no benchmarks), runs CTest
# and fails if any test fails or any sanitizer report was written (also by a child process that
# a test expected to fail). The runtime options and the LeakSanitizer suppressions (OpenMPI's
# globals, tests/sanitizer/lsan.supp) come from CTest's environment (tests/CMakeLists.txt).
# Usage: scripts/sanitize.sh [ctest arguments, e.g. -R Study]      (env: CDPR_ASAN_BUILD_DIR)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${CDPR_ASAN_BUILD_DIR:-$ROOT/build-asan}"
mkdir -p "$BUILD"
t0=$(date +%s)
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCDPR_SANITIZE=ON \
  -DCDPR_BUILD_BENCH=OFF >"$BUILD/configure.log" 2>&1 || { cat "$BUILD/configure.log" >&2; exit 1; }
cmake --build "$BUILD" -j"$(nproc)"
t1=$(date +%s)
echo "sanitize.sh: build $((t1 - t0)) s" >&2
REPORTS="$BUILD/sanitizer-reports"
rm -rf "$REPORTS"
mkdir -p "$REPORTS"
rc=0
(cd "$BUILD" && ctest --output-on-failure -j"$(nproc)" "$@") || rc=$?
echo "sanitize.sh: tests $(($(date +%s) - t1)) s" >&2
shopt -s nullglob
reports=("$REPORTS"/report*)
if ((${#reports[@]})); then
  echo "sanitize.sh: ${#reports[@]} sanitizer report(s):" >&2
  for f in "${reports[@]}"; do
    echo "== $f" >&2
    head -40 "$f" >&2
  done
  rc=1
else
  echo "sanitize.sh: no sanitizer reports" >&2
fi
exit $rc
