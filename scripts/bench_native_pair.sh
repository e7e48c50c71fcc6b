#!/usr/bin/env bash
# Paired timing of the default and the -DCDPR_NATIVE=ON builds on the speed targets' benchmarks:
# the two builds' programs run alternately (ROUNDS rounds, 3 repetitions each), so that both
# see the same load on a shared machine; prints the median CPU time of each build and the ratio.
# Usage: scripts/bench_native_pair.sh [ROUNDS]   (needs build/ and build-native/, e.g. from
# scripts/setup.sh and scripts/bench.sh --native)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
rounds="${1:-3}"
filter='BM_ControlStep/integrated$|BM_Rk4StepIntegrated|BM_PaperHelixRun|BM_Distribute/exact$|BM_DistributeExactWorst|BM_PlantDerivativeInertial$|BM_NullSpace/gauss_jordan|BM_InverseKinematicsAndJacobian'
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for ((r = 1; r <= rounds; r++)); do
  for flavour in default native; do
    dir="$ROOT/build"
    [ "$flavour" = native ] && dir="$ROOT/build-native"
    for b in bench_controller bench_tension bench_plant bench_kinematics; do
      "$dir/bench/$b" --benchmark_filter="$filter" --benchmark_repetitions=3 \
        --benchmark_format=json >"$tmp/$flavour.$b.$r.json" 2>/dev/null
    done
  done
  echo "bench_native_pair: round $r of $rounds" >&2
done
/usr/bin/python3 - "$tmp" "$rounds" <<'PY'
import json, statistics, sys, glob, os, subprocess
tmp = sys.argv[1]
cpu = {}
for f in glob.glob(os.path.join(tmp, "*.json")):
    flavour = os.path.basename(f).split(".")[0]
    for b in json.load(open(f))["benchmarks"]:
        if b.get("run_type") != "iteration":
            continue
        scale = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}[b["time_unit"]]
        cpu.setdefault(b["run_name"], {}).setdefault(flavour, []).append(b["cpu_time"] * scale)
cpuinfo = open("/proc/cpuinfo").read()
model = next((l.split(":", 1)[1].strip() for l in cpuinfo.splitlines() if l.startswith("model name")), "?")
commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
print(f"Paired default / native timing (`bash scripts/bench_native_pair.sh {sys.argv[2]}`) at commit "
      f"`{commit}` on {os.cpu_count()} cores of {model}: the two builds' programs alternate, "
      f"{sys.argv[2]} rounds of 3 repetitions each; median CPU time over all repetitions.\n")
print("| benchmark | default | native | native / default |")
print("| --- | ---: | ---: | ---: |")
def fmt(ns):
    return f"{ns / 1e6:.0f} ms" if ns > 1e6 else (f"{ns / 1e3:.2f} us" if ns > 1e3 else f"{ns:.0f} ns")
for name in sorted(cpu):
    d, n = statistics.median(cpu[name]["default"]), statistics.median(cpu[name]["native"])
    print(f"| {name} | {fmt(d)} | {fmt(n)} | {n / d:.2f} |")
PY
