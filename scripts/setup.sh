#!/usr/bin/env bash
# Shared set-up for the two quick-start commands: installs the Debian packages that are
# missing (and only those), then configures and builds in build/ (Release).
# Usage: scripts/setup.sh [extra cmake -D options]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${CDPR_BUILD_DIR:-$ROOT/build}"

PKGS=(cmake make g++ git libeigen3-dev libceres-dev nlohmann-json3-dev libgtest-dev
      libbenchmark-dev python3 python3-matplotlib libopenmpi-dev openmpi-bin libcli11-dev
      pybind11-dev python3-dev python3-numpy python3-pytest libtinyxml2-dev)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing missing Debian packages: ${missing[*]}" >&2
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

mkdir -p "$BUILD"
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release "$@" >"$BUILD/configure.log" 2>&1 ||
  { cat "$BUILD/configure.log" >&2; exit 1; }
cmake --build "$BUILD" -j"$(nproc)"
