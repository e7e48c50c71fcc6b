#!/usr/bin/env bash
# Fuzzes the input readers (tests/fuzz/): configures and builds the libFuzzer harnesses with clang
# (CDPR_FUZZ: ASan + UBSan + coverage) in build-fuzz/, then runs each harness for SECONDS
# (default 60) from its seed corpus tests/fuzz/corpus/<name>/, JOBS at a time (default 2).
# Inputs that crash, hang (> 10 s) or run out of memory (> 2 GB) are saved under
# build-fuzz/findings/<name>/; the script exits 1 if any harness found one. New corpus entries
# go to build-fuzz/corpus/<name>/ (kept between runs; the repository's seeds are not modified).
# Usage: scripts/fuzz.sh [SECONDS] [harness names...]     (env: JOBS, CDPR_FUZZ_BUILD_DIR)
# A finding becomes a regression input: copy it to tests/fuzz/regressions/<name>/ (replayed by
# the CTest test test_fuzz_replay in the normal and sanitizer builds).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${CDPR_FUZZ_BUILD_DIR:-$ROOT/build-fuzz}"
SECONDS_EACH="${1:-60}"
shift || true
NAMES=("$@")
((${#NAMES[@]})) || NAMES=(robot scenario study_spec trajectory_csv ident_log)
JOBS="${JOBS:-2}"
CXX_CLANG="${CDPR_FUZZ_CXX:-$(command -v clang++ || true)}"
[ -n "$CXX_CLANG" ] || { echo "fuzz.sh: clang++ not found (apt-get install clang)" >&2; exit 2; }

# clang's OpenMP runtime (the library uses OpenMP) is libomp-dev on Debian.
if command -v dpkg-query >/dev/null &&
  ! dpkg-query -W -f='${Status}' libomp-dev 2>/dev/null | grep -q "install ok installed"; then
  echo "fuzz.sh: installing libomp-dev (OpenMP for clang)" >&2
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends libomp-dev
fi

mkdir -p "$BUILD"
t0=$(date +%s)
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_CXX_COMPILER="$CXX_CLANG" -DCMAKE_BUILD_TYPE=Debug \
  -DCDPR_FUZZ=ON -DCDPR_BUILD_TESTS=OFF -DCDPR_BUILD_BENCH=OFF -DCDPR_INSTALL=OFF \
  -DCDPR_WITH_MPI=OFF >"$BUILD/configure.log" 2>&1 || { cat "$BUILD/configure.log" >&2; exit 1; }
cmake --build "$BUILD" -j"$(nproc)" --target "${NAMES[@]/#/fuzz_}" >"$BUILD/build.log" 2>&1 ||
  { tail -50 "$BUILD/build.log" >&2; exit 1; }
echo "fuzz.sh: build $(($(date +%s) - t0)) s" >&2

run_one() {
  local name=$1 found="$BUILD/findings/$1" corpus="$BUILD/corpus/$1" dict=() rc=0
  mkdir -p "$found" "$corpus"
  [ -f "$ROOT/tests/fuzz/dict/$name.dict" ] && dict=(-dict="$ROOT/tests/fuzz/dict/$name.dict")
  # One OpenMP thread: JOBS harnesses share the cores. Sanitizer reports abort the input.
  OMP_NUM_THREADS=1 ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:allocator_may_return_null=0 \
    UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    "$BUILD/tests/fuzz/fuzz_$name" -max_total_time="$SECONDS_EACH" -timeout=10 \
    -rss_limit_mb=2048 -max_len=8192 -print_final_stats=1 -artifact_prefix="$found/" \
    "${dict[@]}" "$corpus" "$ROOT/tests/fuzz/corpus/$name" >"$BUILD/fuzz_$name.log" 2>&1 || rc=$?
  local execs
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$BUILD/fuzz_$name.log" | grep -o '[0-9]*$' || true)
  if [ $rc -eq 0 ]; then
    echo "fuzz.sh: $name: clean, ${execs:-?} executions in ${SECONDS_EACH} s" >&2
  else
    echo "fuzz.sh: $name: FINDING (exit $rc), inputs in $found, log $BUILD/fuzz_$name.log:" >&2
    grep -E "ERROR|FINDING|runtime error|SUMMARY|Test unit written" "$BUILD/fuzz_$name.log" | head -8 >&2
  fi
  return $rc
}

t1=$(date +%s)
fail=0
running=0
for name in "${NAMES[@]}"; do
  if ((running >= JOBS)); then
    wait -n || fail=1
    running=$((running - 1))
  fi
  run_one "$name" &
  running=$((running + 1))
done
while ((running > 0)); do
  wait -n || fail=1
  running=$((running - 1))
done
echo "fuzz.sh: fuzzing $(($(date +%s) - t1)) s, ${#NAMES[@]} harnesses x ${SECONDS_EACH} s, $JOBS at a time" >&2
((fail == 0)) || { echo "fuzz.sh: findings; see above" >&2; exit 1; }
