#!/usr/bin/env bash
# Quick-start command 2: set up, build, run the whole test suite (and, with clang, a 20 s fuzz
# smoke run of each input reader), then install into
# build/install and build and run examples/custom_controller against that prefix (an external
# program that finds the package with find_package(cdpr) and registers its own controller).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${CDPR_BUILD_DIR:-$ROOT/build}"
"$ROOT/scripts/setup.sh"
cd "$BUILD"
ctest --output-on-failure -j"$(nproc)"

# Fuzz smoke: each input reader's libFuzzer harness for 20 s, two at a time (scripts/fuzz.sh;
# clang's build in build-fuzz/ next to the build directory). Needs clang.
if command -v clang++ >/dev/null 2>&1; then
  CDPR_FUZZ_BUILD_DIR="${CDPR_FUZZ_BUILD_DIR:-$BUILD-fuzz}" JOBS=2 "$ROOT/scripts/fuzz.sh" 20
else
  echo "test.sh: clang++ not found, SKIPPING the fuzz smoke run (scripts/fuzz.sh; apt-get install clang)" >&2
fi

echo "test.sh: installing into $BUILD/install and building examples/custom_controller" >&2
PREFIX="$BUILD/install"
EXAMPLE="$BUILD/example-custom_controller"
rm -rf "$PREFIX" "$EXAMPLE"
cmake --install "$BUILD" --prefix "$PREFIX" >"$BUILD/install.log"
cmake -S "$ROOT/examples/custom_controller" -B "$EXAMPLE" -DCMAKE_PREFIX_PATH="$PREFIX" \
  >"$EXAMPLE.configure.log" 2>&1 || { cat "$EXAMPLE.configure.log" >&2; exit 1; }
cmake --build "$EXAMPLE" -j"$(nproc)"
"$EXAMPLE/cdpr_custom_controller" "$ROOT/examples/custom_controller/pid_study.json" \
  "$EXAMPLE/out"

# The installed Python package (python/, when the build has it) imports from the prefix.
if [ -d "$PREFIX/lib/python3/dist-packages/cdpr" ]; then
  (cd / && PYTHONPATH="$PREFIX/lib/python3/dist-packages" /usr/bin/python3 -c \
    "import cdpr; print('test.sh: installed cdpr imports,', len(cdpr.controllers()), 'controllers')")
else
  echo "test.sh: no Python package in $PREFIX (pybind11-dev / python3-dev missing?), SKIPPING its check" >&2
fi
