#!/usr/bin/env bash
# The identification workflow for a user who has only the datasheet, on a simulated robot with
# 3 mm frame-anchor errors and every dynamic parameter off (true_robot.json). Run from the
# repository root after building: bash results/identification/chain/run.sh [BUILD_DIR]
# Writes (committed): estimates_pass1.json, estimates_no_calibration.json, estimates.json,
# pass1/metrics.json,
# pass2/metrics.json, summary.md. Not committed (regenerated): excitation.csv, pass*/log.csv.
set -euo pipefail
B="${1:-build}/studies/cdpr"
D=results/identification/chain
DATASHEET=studies/robots/kntu_cdrpm.json

# 1. Excite: a multi-sine feasible for the datasheet robot with its tension margin (t_min).
"$B" identify --excite $D/excitation.csv --robot $DATASHEET --duration 10 --base-frequency 0.25

# 2. Pass 1: the robot follows it with the datasheet model in the controller; the log records
#    the applied tensions beside the commands.
"$B" simulate $D/experiment.json --out $D/pass1 --quiet

# 3. Calibrate, then identify on the calibrated geometry (--fit all). Exit status 3 = failed fit.
"$B" identify $D/pass1/log.csv --robot $DATASHEET --fit all --out $D/estimates_pass1.json

#    For comparison, the dynamics alone on the datasheet geometry (no calibration first); it
#    may be refused (exit 3), which is then the answer.
"$B" identify $D/pass1/log.csv --robot $DATASHEET --fit dynamics \
  --out $D/estimates_no_calibration.json || echo "(dynamics without calibration: exit $?)"

# 4. If pass 1 slackened cables (samples excluded), re-excite with the identified model in the
#    controller (experiment_pass2.json: {"model": {"identified": "estimates_pass1.json"}}) and
#    rerun the chain; otherwise pass 2 repeats pass 1's answer with a better-tracking controller.
"$B" simulate $D/experiment_pass2.json --out $D/pass2 --quiet
"$B" identify $D/pass2/log.csv --robot $DATASHEET --fit all --out $D/estimates.json

# 5. Errors against the truth.
python3 - "$D" <<'EOF'
import json, math, sys
d = sys.argv[1]
truth = json.load(open(f"{d}/true_robot.json"))
data = json.load(open("studies/robots/kntu_cdrpm.json"))
def errs(est):
    y = est["dynamics"]["model"]
    k = est["kinematics"]["model"] if "kinematics" in est else {
        "frame_anchors_m": [c["frame_anchor_m"] for c in data["cables"]]}
    a_err = max(math.dist(a, c["frame_anchor_m"]) for a, c in zip(k["frame_anchors_m"], truth["cables"]))
    P = truth["platform"]
    mass = abs(y["mass_kg"] / P["mass_kg"] - 1)
    com = math.dist(y["com_platform_m"], P["com_m"]) / math.hypot(*P["com_m"])
    I, It = y["inertia_kg_m2"], P["inertia_kg_m2"]
    fro = lambda M: math.sqrt(sum(x * x for r in M for x in r))
    inert = fro([[I[i][j] - It[i][j] for j in range(3)] for i in range(3)]) / fro(It)
    rho = abs(y["cable_density_kg_per_m"] / truth["cable_density_kg_per_m"] - 1)
    ex = est["dynamics"]["excluded_samples"]
    return a_err, mass, com, inert, rho, ex["slack"], est["success"]
nominal_anchor = max(math.dist(a["frame_anchor_m"], c["frame_anchor_m"])
                     for a, c in zip(data["cables"], truth["cables"]))
rows = ["| fit | success | slack samples excluded | max anchor error (m) | mass | centre of mass | inertia (Frobenius) | cable density |",
        "|---|---|---:|---:|---:|---:|---:|---:|"]
for name, f in (("pass 1, dynamics only (datasheet anchors)", "estimates_no_calibration.json"),
                ("pass 1, chain (`--fit all`)", "estimates_pass1.json"),
                ("pass 2, chain (`--fit all`)", "estimates.json")):
    est = json.load(open(f"{d}/{f}"))
    a, m, c, i, r, s, ok = errs(est)
    rows.append(f"| {name} | {ok} | {s} | {a:.2e} | {100*m:.3f} % | {100*c:.3f} % | {100*i:.3f} % | {100*r:.3f} % |")
    if not ok:
        rows.append(f"| | failure_reason: {est['failure_reason']} | | | | | | |")
track = ["| run (IDC, tension guard) | controller model | max position error (m) | max rotation error (deg) | lowest command (N) |",
         "|---|---|---:|---:|---:|"]
for name, model in (("pass1", "datasheet"), ("pass2", "identified in pass 1")):
    M = json.load(open(f"{d}/{name}/metrics.json"))
    track.append(f"| {name} | {model} | {M['max']['position_m']:.3e} | {M['max']['rotation_deg']:.3e} | {M['min_tension_N']:.2f} |")
with open(f"{d}/summary.md", "w") as out:
    out.write("# Calibration chain on a robot with 3 mm anchor errors (made by run.sh)\n\n")
    out.write(f"Datasheet anchors are {nominal_anchor:.4f} m off at worst. Relative errors of the "
              "dynamic estimates against true_robot.json (centre of mass: |c - c_true| / |c_true|).\n\n")
    out.write("\n".join(rows) + "\n\nTracking of the excitation:\n\n" + "\n".join(track) + "\n")
print(open(f"{d}/summary.md").read())
EOF
