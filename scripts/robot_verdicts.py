#!/usr/bin/python3
"""The paper's verdicts on every shipped robot, from the committed study tables.

    /usr/bin/python3 scripts/robot_verdicts.py

Reads runs.csv of results/robots/<name>/helix and results/robots/<name>/poses (the KNTU robot:
results/paper and results/sensitivity_poses, which its rules reproduce, docs/ROBOTS.md §Studies
on every robot) and writes results/robots/VERDICTS.md and verdicts.json: per robot, on the helix
the integrated controller's ∞-norm errors against the bounds 4 µm and 4e-5 deg and its reduction
against IDC (100 (1 - integrated / IDC), 2-norm = RMS and ∞-norm = max of the Euclidean position
and rotation errors, as results/paper/claims.md), and over the 50 poses the count of poses where
each verdict holds, among those where neither the integrated controller nor IDC diverged.
"""

import csv
import json
import os

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RES = os.path.join(ROOT, "results")
ROBOTS = [("kntu_cdrpm", "paper", "sensitivity_poses"),
          ("ipanema3", "robots/ipanema3/helix", "robots/ipanema3/poses"),
          ("cogiro", "robots/cogiro/helix", "robots/cogiro/poses"),
          ("acrobot", "robots/acrobot/helix", "robots/acrobot/poses"),
          ("ipanema1", "robots/ipanema1/helix", "robots/ipanema1/poses")]
NAMES = {"kntu_cdrpm": "KNTU CDRPM (paper layout)", "ipanema3": "IPAnema 3 (crossed)",
         "cogiro": "CoGiRo (suspended)", "acrobot": "ACROBOT (suspended)",
         "ipanema1": "IPAnema 1 (paired anchors)"}
METRICS = ["rms_position_m", "max_position_m", "rms_rotation_deg", "max_rotation_deg"]


def read_runs(folder):
    with open(os.path.join(RES, folder, "runs.csv"), newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def finished(row):
    """Not diverged: stable, or a limit cycle (commanded tensions below 0, or an oscillation)
    whose errors are still measured."""
    return row["status"] == "ok" and row.get("stability", "stable") != "diverged"


def slack(row):
    return row.get("stability", "") == "limit_cycle"


def reduction(ours, idc):
    return 100.0 * (1.0 - ours / idc)


def helix_verdicts(rows):
    by = {r["controller"]: r for r in rows}
    i, d = by["integrated"], by["idc"]
    v = {m: float(i[m]) for m in METRICS}
    v.update({"idc_" + m: float(d[m]) for m in METRICS})
    v["position_bound_holds"] = v["max_position_m"] < 4e-6
    v["rotation_bound_holds"] = v["max_rotation_deg"] < 4e-5
    for m in METRICS:
        v["reduction_" + m] = reduction(float(i[m]), float(d[m]))
    v["integrated_stability"] = i.get("stability", "")
    v["min_tension_N"] = float(i["min_tension_N"])
    return v


def pose_verdicts(rows):
    poses = {}
    for r in rows:
        poses.setdefault(r["trajectory.p0_m"], {})[r["controller"]] = r
    both = [p for p in poses.values() if finished(p["integrated"]) and finished(p["idc"])]
    f = lambda p, c, m: float(p[c][m])
    red = lambda p, m: reduction(f(p, "integrated", m), f(p, "idc", m))
    return {
        "poses": len(poses),
        "diverged_integrated": sum(1 for p in poses.values() if not finished(p["integrated"])),
        "diverged_idc": sum(1 for p in poses.values() if not finished(p["idc"])),
        "limit_cycle_integrated": sum(1 for p in poses.values() if slack(p["integrated"])),
        "limit_cycle_idc": sum(1 for p in poses.values() if slack(p["idc"])),
        "both_finished": len(both),
        "bounds_hold": sum(1 for p in both if f(p, "integrated", "max_position_m") < 4e-6
                           and f(p, "integrated", "max_rotation_deg") < 4e-5),
        "position_80": sum(1 for p in both if red(p, "max_position_m") >= 80),
        "rotation_80": sum(1 for p in both if red(p, "max_rotation_deg") >= 80),
        "rotation_below_idc": sum(1 for p in both if red(p, "max_rotation_deg") > 0),
    }


def pct(x):
    return f"{x:.3g}"


def main():
    out = {}
    for name, helix, poses in ROBOTS:
        out[name] = {"helix_folder": "results/" + helix, "poses_folder": "results/" + poses,
                     "helix": helix_verdicts(read_runs(helix)),
                     "poses": pose_verdicts(read_runs(poses))}
    lines = ["# The paper's verdicts on every shipped robot", "",
             "Written by `/usr/bin/python3 scripts/robot_verdicts.py` from the `runs.csv` of each "
             "robot's studies (docs/ROBOTS.md §Studies on every robot); do not edit by hand. "
             "Reduction = 100 (1 - integrated / IDC); 2-norm = RMS, ∞-norm = max of the "
             "Euclidean position and rotation errors. The KNTU robot's rows are results/paper "
             "and results/sensitivity_poses.", "",
             "## Helix (integrated controller)", "",
             "| robot | max ‖e_p‖ µm | < 4 µm | max ‖e_R‖ deg | < 4e-5 deg | position vs IDC, "
             "2 / ∞ (% lower) | rotation vs IDC, 2 / ∞ (% lower) | class |",
             "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    yes = lambda b: "holds" if b else "no"
    for name, _, _ in ROBOTS:
        h = out[name]["helix"]
        lines.append(
            f"| {NAMES[name]} | {h['max_position_m'] * 1e6:.3g} | {yes(h['position_bound_holds'])} "
            f"| {h['max_rotation_deg']:.3g} | {yes(h['rotation_bound_holds'])} "
            f"| {pct(h['reduction_rms_position_m'])} / {pct(h['reduction_max_position_m'])} "
            f"| {pct(h['reduction_rms_rotation_deg'])} / {pct(h['reduction_max_rotation_deg'])} "
            f"| {h['integrated_stability']} |")
    lines += ["", "## 50 poses (the helix r = h = 0.1 m, T = 2 s from each)", "",
              "Counts among the poses where neither the integrated controller nor IDC diverged "
              "(limit cycles included: their errors are measured; a limit cycle here is mostly a "
              "commanded tension below 0).", "",
              "| robot | neither diverged | bounds hold | 80 % lower in position (∞) | 80 % lower "
              "in rotation (∞) | integrated below IDC in rotation (∞) | diverged: integrated, "
              "IDC | limit cycles: integrated, IDC |",
              "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for name, _, _ in ROBOTS:
        p = out[name]["poses"]
        lines.append(f"| {NAMES[name]} | {p['both_finished']} of {p['poses']} "
                     f"| {p['bounds_hold']} | {p['position_80']} | {p['rotation_80']} "
                     f"| {p['rotation_below_idc']} | {p['diverged_integrated']}, "
                     f"{p['diverged_idc']} | {p['limit_cycle_integrated']}, "
                     f"{p['limit_cycle_idc']} |")
    lines += ["", "## Commands", "",
              "Each folder's REPORT.md names its spec; scripts/paper.sh runs, from the "
              "repository's top:", "", "```"]
    lines.append("/usr/bin/python3 plots/robot_view.py studies/robots/kntu_cdrpm.json "
                 "--out results/robots/kntu_cdrpm")
    for name, helix, poses in ROBOTS[1:]:
        lines.append(f"/usr/bin/python3 plots/robot_view.py studies/robots/{name}.json "
                     f"--out results/robots/{name}")
        for kind, folder, plot in (("helix", helix, "paper_figures.py"),
                                   ("poses", poses, "study_plots.py")):
            lines.append(f"build/studies/cdpr study studies/robot_{name}_{kind}.json --fresh "
                         f"--out results/{folder}")
            lines.append(f"/usr/bin/python3 plots/{plot} results/{folder}")
    lines += ["/usr/bin/python3 scripts/robot_verdicts.py", "```"]
    os.makedirs(os.path.join(RES, "robots"), exist_ok=True)
    with open(os.path.join(RES, "robots", "VERDICTS.md"), "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    with open(os.path.join(RES, "robots", "verdicts.json"), "w", encoding="utf-8") as f:
        json.dump(out, f, indent=2, sort_keys=True)
        f.write("\n")
    print("results/robots/VERDICTS.md")


if __name__ == "__main__":
    main()
