#!/usr/bin/env bash
# Runs every Google Benchmark program (5 repetitions) and writes results/benchmarks.md with the
# medians, the machine and the commit. Usage: scripts/bench.sh [extra benchmark flags]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$ROOT/scripts/setup.sh" >/dev/null
cd "$ROOT"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for b in build/bench/bench_*; do
  [ -x "$b" ] || continue
  reps=5
  # A 100k-sample fit takes tens of seconds: one repetition (reported as its own median).
  [ "$(basename "$b")" = bench_identification ] && reps=1
  "$b" --benchmark_repetitions=$reps --benchmark_report_aggregates_only=true \
    --benchmark_format=json "$@" >"$tmp/$(basename "$b").json"
done
/usr/bin/python3 - "$tmp" "$(git rev-parse --short HEAD)" >results/benchmarks.md.tmp <<'PY'
import json, os, sys, platform
d, commit = sys.argv[1], sys.argv[2]
cpu = "unknown"
for line in open("/proc/cpuinfo"):
    if line.startswith("model name"):
        cpu = line.split(":", 1)[1].strip(); break
print("# Benchmarks\n")
print(f"Made by `bash scripts/bench.sh` at commit `{commit}` on {os.cpu_count()} cores of {cpu}; "
      "Google Benchmark, 5 repetitions (1 for bench_identification), the median of the "
      "repetitions' means. "
      "CPU time is the process's own; real time includes any wait for a shared core.\n")
print("| program | benchmark | real median | CPU median | counters |")
print("| --- | --- | ---: | ---: | --- |")
def fmt(v, unit):
    return f"{v:.3g} {unit}"
for f in sorted(os.listdir(d)):
    data = json.load(open(os.path.join(d, f)))
    for b in data["benchmarks"]:
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        skip = {"name","family_index","per_family_instance_index","run_name","run_type","repetitions",
                "threads","aggregate_name","aggregate_unit","real_time","cpu_time","time_unit","iterations"}
        counters = ", ".join(f"{k} = {v:.4g}" for k, v in b.items() if k not in skip and isinstance(v, (int, float)))
        print(f"| {f[:-5]} | {b.get('run_name', b['name'])} | {fmt(b['real_time'], b['time_unit'])} | "
              f"{fmt(b['cpu_time'], b['time_unit'])} | {counters} |")
PY
mv results/benchmarks.md.tmp results/benchmarks.md
echo "wrote results/benchmarks.md"
