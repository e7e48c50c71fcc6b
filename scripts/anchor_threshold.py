#!/usr/bin/python3
"""Issue 18: the anchor error at which the integrated controller loses its advantage over IDC.

    /usr/bin/python3 scripts/anchor_threshold.py [RESULTS_DIR]

RESULTS_DIR (default results/sensitivity_anchor_error) holds the runs.csv of
studies/sensitivity_anchor_error.json and, if scripts/anchor_calibration.sh ran, calibrated/runs.csv
of studies/sensitivity_anchor_calibration.json. Run by scripts/paper.sh after both.

For every anchor error a and metric (RMS and max of the position and rotation error norms) the
median over the anchor seeds is taken per controller, and r(a) = median integrated / median IDC.
The integrated controller has an advantage while r < 1 and meets the paper's claim while
r <= 0.2 (80 % below IDC). A threshold is where r first reaches the level, interpolated linearly
in (log a, log r) between the two bracketing anchor errors (linearly in a when the lower one is
0); a diverged or failed run counts as r = inf at its anchor error.

Writes RESULTS_DIR/threshold.json, RESULTS_DIR/threshold.md and replaces the section from
MARKER to the end of RESULTS_DIR/REPORT.md with threshold.md's text (so that a rerun does not
repeat it).
"""

import csv
import json
import math
import os
import statistics
import sys

MARKER = "## Where the integrated controller loses its advantage (scripts/anchor_threshold.py)"
METRICS = [("rms_position_m", "position 2-norm (RMS)"), ("max_position_m", "position ∞-norm (max)"),
           ("rms_rotation_deg", "rotation 2-norm (RMS)"), ("max_rotation_deg", "rotation ∞-norm (max)")]
LEVELS = [(1.0, "no advantage (integrated >= IDC)"), (0.2, "paper claim fails (less than 80 % below IDC)")]
AE = "controller.model.anchor_error_m"


def read_runs(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def value(row, col):
    if row["status"] != "ok":
        return math.inf
    return float(row[col])


def medians(rows, key):
    """{(key value, controller): {metric: median over the other axes}}."""
    groups = {}
    for r in rows:
        groups.setdefault((r[key], r["controller"]), []).append(r)
    out = {}
    for g, rs in groups.items():
        out[g] = {c: statistics.median(value(r, c) for r in rs)
                  for c, _ in METRICS + [("max_internal_force_N", ""), ("min_tension_N", "")]}
        out[g]["min_tension_N"] = min(value(r, "min_tension_N") for r in rs)
        out[g]["runs"] = len(rs)
    return out


def crossing(errors, ratios, level):
    """(threshold or None, text, [lower, upper] bracket): where ratios first reach level along increasing errors."""
    for k, (a, r) in enumerate(zip(errors, ratios)):
        if r >= level:
            if k == 0:
                return 0.0, f"already at {fmt_mm(a)}", [a, a]
            a0, r0 = errors[k - 1], ratios[k - 1]
            if math.isinf(r):
                return None, f"between {fmt_mm(a0)} and {fmt_mm(a)} (diverged at {fmt_mm(a)})", [a0, a]
            if a0 == 0:  # no log scale below the smallest error: the bracket, and a linear guess
                t = (level - r0) / (r - r0) * a
                return t, f"below {fmt_mm(a)} (linear from 0: {fmt_mm(t)})", [a0, a]
            u = (math.log(level) - math.log(r0)) / (math.log(r) - math.log(r0))
            t = math.exp(math.log(a0) + u * (math.log(a) - math.log(a0)))
            return t, f"{fmt_mm(t)} (between {fmt_mm(a0)} and {fmt_mm(a)})", [a0, a]
    return None, f"not reached up to {fmt_mm(errors[-1])}", [errors[-1], None]


def fmt_mm(a):
    return f"{a * 1e3:.3g} mm" if a >= 1e-5 or a == 0 else f"{a * 1e6:.3g} µm"


def g3(x):
    return f"{x:.3g}" if math.isfinite(x) else "inf"


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else "results/sensitivity_anchor_error"
    runs = read_runs(os.path.join(root, "runs.csv"))
    med = medians(runs, AE)
    errors = sorted({float(r[AE]) for r in runs})
    key = {float(r[AE]): r[AE] for r in runs}
    seeds = len({r["controller.model.anchor_seed"] for r in runs})
    result = {"source": os.path.join(root, "runs.csv"), "seeds": seeds,
              "anchor_error_m": errors, "ratio_integrated_to_idc": {}, "thresholds_m": {},
              "medians": {}}
    lines = [MARKER, "",
             f"Medians over {seeds} anchor seeds; ratio = median integrated / median IDC "
             "(threshold.json has the numbers). A threshold is where the ratio first reaches the "
             "level, interpolated in (log a, log ratio) between the bracketing anchor errors.", "",
             "| metric | " + " | ".join(t for _, t in LEVELS) + " |", "|---|" + "---:|" * len(LEVELS)]
    for col, title in METRICS:
        ratios = [med[(key[a], "integrated")][col] / med[(key[a], "idc")][col] for a in errors]
        result["ratio_integrated_to_idc"][col] = ratios
        cells = []
        for level, name in LEVELS:
            t, text, bracket = crossing(errors, ratios, level)
            result["thresholds_m"].setdefault(col, {})[f"{level:g}"] = {
                "value_m": t, "bracket_m": bracket, "text": text}
            cells.append(text)
        lines.append(f"| {title} | " + " | ".join(cells) + " |")
    lines += ["", "Per anchor error (medians over the seeds; lowest tension: the minimum over the "
              "seeds; internal force: docs/MODEL.md §Metrics):", "",
              "| anchor error | controller | RMS ‖p‖ µm | max ‖p‖ µm | RMS ‖θ‖ deg | max ‖θ‖ deg "
              "| max internal force N | lowest tension N |", "|---|---|" + "---:|" * 6]
    for a in errors:
        for c in ("joint", "workspace", "idc", "integrated"):
            m = med.get((key[a], c))
            if m is None:
                continue
            result["medians"].setdefault(key[a], {})[c] = m
            lines.append(f"| {fmt_mm(a)} | {c} | {g3(m['rms_position_m'] * 1e6)} | "
                         f"{g3(m['max_position_m'] * 1e6)} | {g3(m['rms_rotation_deg'])} | "
                         f"{g3(m['max_rotation_deg'])} | {g3(m['max_internal_force_N'])} | "
                         f"{g3(m['min_tension_N'])} |")
    cal_path = os.path.join(root, "calibrated", "runs.csv")
    if os.path.exists(cal_path):
        cal = read_runs(cal_path)
        for r in cal:
            r["case"] = "calibrated"  # one group: the medians over the seeds
        cm = medians(cal, "case")
        worst = key[errors[-1]]
        cases = [(f"{fmt_mm(errors[-1])} error", {c: med[(worst, c)] for c in ("idc", "integrated")}),
                 ("calibrated", {c: cm[("calibrated", c)] for c in ("idc", "integrated")})]
        result["calibrated"] = {"source": cal_path, "anchor_error_m": errors[-1], "cases": {}}
        lines += ["", f"### Calibrated anchors against the {fmt_mm(errors[-1])} error", "",
                  f"`{cal_path}` (studies/sensitivity_anchor_calibration.json, made by "
                  "scripts/anchor_calibration.sh: the same erroneous models with their frame "
                  "anchors calibrated from a log); medians over the seeds; ratio = integrated / "
                  "IDC.", "",
                  "| model | controller | RMS ‖p‖ µm | max ‖p‖ µm | RMS ‖θ‖ deg | max ‖θ‖ deg "
                  "| max internal force N | lowest tension N |", "|---|---|" + "---:|" * 6]
        for name, m2 in cases:
            for c in ("idc", "integrated"):
                m = m2[c]
                lines.append(f"| {name} | {c} | {g3(m['rms_position_m'] * 1e6)} | "
                             f"{g3(m['max_position_m'] * 1e6)} | {g3(m['rms_rotation_deg'])} | "
                             f"{g3(m['max_rotation_deg'])} | {g3(m['max_internal_force_N'])} | "
                             f"{g3(m['min_tension_N'])} |")
            ratio = {col: m2["integrated"][col] / m2["idc"][col] for col, _ in METRICS}
            result["calibrated"]["cases"][name] = {"medians": m2, "ratio_integrated_to_idc": ratio}
            lines.append(f"| {name} | ratio | " + " | ".join(g3(ratio[c]) for c, _ in METRICS)
                         + " | | |")
    text = "\n".join(lines) + "\n"
    with open(os.path.join(root, "threshold.json"), "w", encoding="utf-8") as f:
        json.dump(result, f, indent=2)
        f.write("\n")
    with open(os.path.join(root, "threshold.md"), "w", encoding="utf-8") as f:
        f.write("# " + MARKER[3:] + "\n" + text[len(MARKER) + 1:])
    rep_path = os.path.join(root, "REPORT.md")
    with open(rep_path, encoding="utf-8") as f:
        rep = f.read()
    cut = rep.find(MARKER)
    rep = (rep if cut < 0 else rep[:cut]).rstrip("\n") + "\n\n" + text
    with open(rep_path, "w", encoding="utf-8") as f:
        f.write(rep)
    print(text)


if __name__ == "__main__":
    main()
