#!/usr/bin/env bash
# Profiles one paper-helix run (`cdpr simulate studies/scenarios/paper_helix.json`) with perf and
# prints a Markdown table of the functions' self time per RK4 step (the run's cycles spread over
# its 90,000 steps). Used for results/profile.md. Needs perf (linux-perf) and a Release build.
# Usage: scripts/profile.sh [BUILD_DIR] [TITLE]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${1:-$ROOT/build}"
TITLE="${2:-$(git -C "$ROOT" rev-parse --short HEAD)}"
command -v perf >/dev/null || { echo "profile.sh: perf is not installed (Debian: linux-perf)" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
scen="$ROOT/studies/scenarios/paper_helix.json"
# Wall time of the run alone (median of 5), then the profile.
for i in 1 2 3 4 5; do
  /usr/bin/time -f "%e %U" -o "$tmp/t$i" "$BUILD/studies/cdpr" simulate "$scen" --quiet --no-log --out "$tmp/o" >/dev/null
done
perf record -q -F 10000 -o "$tmp/perf.data" "$BUILD/studies/cdpr" simulate "$scen" --quiet --no-log --out "$tmp/o" >/dev/null 2>&1
perf report -i "$tmp/perf.data" --no-children --stdio --percent-limit 0.4 2>/dev/null |
  grep -E '^ +[0-9.]+%' >"$tmp/flat.txt"
/usr/bin/python3 - "$tmp" "$TITLE" <<'PY'
import glob, re, statistics, sys
d, title = sys.argv[1], sys.argv[2]
user = statistics.median(float(open(f).read().split()[1]) for f in glob.glob(d + "/t*"))
steps = 90000
per_step_ns = user / steps * 1e9
print(f"### {title}\n")
print(f"Run CPU time (user, median of 5): {user:.3f} s, {per_step_ns:.0f} ns per RK4 step "
      f"(90,000 steps; the run's set-up included).\n")
# The parts of a step, by the functions' names (first match wins; the rest is "other").
PARTS = [
    ("tension distribution", r"factor_impl|nearest_in_polygon|nearest_active_set|solve_null_space|"
     r"distribute_tensions|inputs_finite|TensionDistribut|tension|polygon|null_space|"
     r"\(anonymous namespace\)::finish$"),
    ("inverse kinematics", r"inverse_kinematics|platform_in_world|cable_kinematics"),
    ("plant: dynamics terms, mass matrix, forward dynamics",
     r"compute_dynamics|rigid_body_mass|forward_dynamics|LLT|llt_|LDLT|ldlt|cable_inertia|"
     r"Plant::|unpack|dense_assignment_loop"),
    ("controller (PD terms, pose error, finish)", r"Controller::|pose_error|log_so3|finish|measure_exact"),
    ("trajectory", r"Helix|Trajectory|evaluate|sincos|atan2|exp_so3"),
    ("kernel and libc", r"kallsyms|libc\.so|\[k\]"),
]
parts = {name: 0.0 for name, _ in PARTS}
parts["other (simulation loop, logging, set-up)"] = 0.0
rows = []
for line in open(d + "/flat.txt"):
    m = re.match(r"\s+([0-9.]+)%\s+\S+\s+(\S+)\s+\[.\]\s+(.*)", line)
    if not m:
        continue
    share, dso, sym = float(m.group(1)), m.group(2), m.group(3).strip()
    key = "other (simulation loop, logging, set-up)"
    for name, pat in PARTS:
        if re.search(pat, dso + " " + sym):
            key = name
            break
    parts[key] += share
    rows.append((share, dso, sym))
print("| part (sum of the functions below) | share | ns per RK4 step |")
print("|---|---:|---:|")
for name, share in parts.items():
    print(f"| {name} | {share:.1f} % | {share / 100 * per_step_ns:.0f} |")
print()
print("| function (self time) | share | ns per RK4 step |")
print("|---|---:|---:|")
for share, dso, sym in rows:
    sym = re.sub(r"<Eigen::Matrix<double, (\d+), (\d+)[^>]*>[^)]*", r"<\1x\2...>", sym)
    if len(sym) > 90:
        sym = sym[:87] + "..."
    sym = sym.replace("|", "\\|")
    print(f"| `{sym}` ({dso}) | {share:.1f} % | {share / 100 * per_step_ns:.0f} |")
PY
