#!/usr/bin/env bash
# Runs every Google Benchmark program (5 repetitions) and writes
#   results/benchmarks.md            the medians, the machine and the commit (a table to read);
#   results/bench/<build>/<commit>.json  the same as one Google Benchmark JSON record (a file to
#                                    compare: scripts/bench_compare.py prints the ratios against
#                                    the previous record, so that a slowdown shows in review).
# Usage: scripts/bench.sh [--native] [--filter REGEX] [extra benchmark flags]
#   --native  builds in build-native with -DCDPR_NATIVE=ON (-march=native) and writes
#             results/benchmarks-native.md and results/bench/native/ instead.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
flavour=default
filter=""
args=()
while (($#)); do
  case "$1" in
    --native) flavour=native ;;
    --filter) filter="$2"; shift ;;
    *) args+=("$1") ;;
  esac
  shift
done
if [ "$flavour" = native ]; then
  export CDPR_BUILD_DIR="$ROOT/build-native"
  "$ROOT/scripts/setup.sh" -DCDPR_NATIVE=ON >/dev/null
  table=results/benchmarks-native.md
else
  "$ROOT/scripts/setup.sh" >/dev/null
  table=results/benchmarks.md
fi
build="${CDPR_BUILD_DIR:-$ROOT/build}"
commit="$(git rev-parse --short HEAD)"
dirty=""
git diff --quiet HEAD -- core studies bench CMakeLists.txt || dirty="+dirty"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for b in "$build"/bench/bench_*; do
  [ -x "$b" ] || continue
  name="$(basename "$b")"
  [ -n "$filter" ] && ! [[ "$name" =~ $filter ]] && continue
  reps=5
  # A 100k-sample fit takes tens of seconds: one repetition (reported as its own median).
  [ "$name" = bench_identification ] && reps=1
  echo "bench: $name" >&2
  "$b" --benchmark_repetitions=$reps --benchmark_report_aggregates_only=true \
    --benchmark_format=json "${args[@]+"${args[@]}"}" >"$tmp/$name.json"
done
mkdir -p "results/bench/$flavour"
record="results/bench/$flavour/$commit$dirty.json"
/usr/bin/python3 "$ROOT/scripts/bench_record.py" "$tmp" "$commit$dirty" "$flavour" "$record" "$table"
echo "wrote $table and $record" >&2
/usr/bin/python3 "$ROOT/scripts/bench_compare.py" --flavour "$flavour" || true
