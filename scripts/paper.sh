#!/usr/bin/env bash
# Quick-start command 1: set up, build, and run the paper study (results/paper/).
# Extra arguments go to `cdpr study` (for example --threads 1 or --fresh).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$ROOT/scripts/setup.sh"
cd "$ROOT"
build/studies/cdpr study studies/paper.json --fresh "$@"
echo "paper study: see results/paper/REPORT.md"
