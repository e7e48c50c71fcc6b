#!/usr/bin/python3
"""Figures and verdicts of the robustness studies (results/robustness/).

    /usr/bin/python3 plots/robustness.py [results/robustness]

Reads runs.csv of the three studies in the folder: disturbance/ (random wrench amplitude x
distribution x controller), mass_mismatch/ (controller model mass scale x controller) and
noise/ (encoder noise x estimator x controller), and writes into the folder:
- ranking.png/.svg: a heat map of each controller's rank (1 = lowest RMS position error) per
  condition, the RMS in µm in the cell; a run that diverged or failed ranks last, marked "div";
- error_vs_disturbance.png/.svg: RMS position error against the disturbance amplitude per
  controller (minimum 2-norm distribution; maximum margin dashed where it differs);
- VERDICTS.md and verdicts.json: the best controller per condition, the integrated
  controller's error against it, what the pose estimator costs each controller, and whether the
  maximum-margin distribution keeps the integrated controller's tensions positive at the largest
  disturbance;
- FIGURES.md: the figures and the command.
A missing file or column exits with code 2 and one line on stderr naming them, before anything
is written. Outputs are written to temporary names and renamed, so a failed run leaves none.
"""

import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
matplotlib.rcParams["svg.hashsalt"] = "cdpr"  # byte-identical SVGs on a re-run
matplotlib.rcParams["path.simplify"] = False
import matplotlib.pyplot as plt  # noqa: E402

NEEDED = ["controller", "status", "stability", "rms_position_m", "max_position_m",
          "rms_rotation_deg", "min_tension_N"]
STUDIES = {
    "disturbance": ["plant.disturbance.amplitude", "controller.tension_distribution"],
    "mass_mismatch": ["controller.model.mass_scale"],
    "noise": ["simulator.control.noise_length_m", "simulator.control.estimator"],
}


def fail(msg):
    print("robustness.py: " + msg, file=sys.stderr)
    sys.exit(2)


def read(folder, study):
    path = os.path.join(folder, study, "runs.csv")
    if not os.path.exists(path):
        fail(path + ": missing (run the study first)")
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        fail(path + ": no runs")
    for col in NEEDED + STUDIES[study]:
        if col not in rows[0]:
            fail(path + ": missing column '" + col + "'")
    return rows


def amplitude(text):
    # "[a;a;a;b;b;b]": the force amplitude per axis.
    return float(text.strip("[]").split(";")[0])


def ok(r):
    return r["status"] == "ok" and r["stability"] != "diverged" and \
        math.isfinite(float(r["rms_position_m"]))


def rms(r):
    return float(r["rms_position_m"]) if ok(r) else math.inf


def controllers_of(rows):
    seen = []
    for r in rows:
        if r["controller"] not in seen:
            seen.append(r["controller"])
    return seen


def conditions(data):
    """[(label, {controller: run})] in the heat map's column order."""
    cols = []
    d = data["disturbance"]
    for a in sorted({amplitude(r["plant.disturbance.amplitude"]) for r in d}):
        runs = {r["controller"]: r for r in d
                if amplitude(r["plant.disturbance.amplitude"]) == a and
                r["controller.tension_distribution"] == "exact"}
        cols.append(("disturbance %g N" % a, runs))
    m = data["mass_mismatch"]
    for s in sorted({float(r["controller.model.mass_scale"]) for r in m}):
        if s == 1.0:
            continue
        runs = {r["controller"]: r for r in m if float(r["controller.model.mass_scale"]) == s}
        cols.append(("mass x%g" % s, runs))
    n = data["noise"]
    for sigma in sorted({float(r["simulator.control.noise_length_m"]) for r in n}):
        for est in ("true_pose", "forward_kinematics"):
            runs = {r["controller"]: r for r in n
                    if float(r["simulator.control.noise_length_m"]) == sigma and
                    r["simulator.control.estimator"] == est}
            if runs:
                cols.append(("noise %g µm, %s" % (sigma * 1e6, "FK" if est != "true_pose"
                                                   else "true pose"), runs))
    return cols


def ranks(runs, ctrls):
    order = sorted(ctrls, key=lambda c: (rms(runs[c]) if c in runs else math.inf, c))
    return {c: i + 1 for i, c in enumerate(order)}


def save(fig, folder, name, written):
    for ext in ("png", "svg"):
        tmp = os.path.join(folder, "." + name + ".tmp." + ext)
        fig.savefig(tmp, dpi=110, metadata={"Date": None} if ext == "png" else {"Date": None})
        written.append((tmp, os.path.join(folder, name + "." + ext)))
    plt.close(fig)


def main():
    folder = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
        os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "results", "robustness")
    data = {s: read(folder, s) for s in STUDIES}
    ctrls = controllers_of(data["disturbance"])
    cols = conditions(data)
    written = []

    # Heat map of ranks.
    fig, ax = plt.subplots(figsize=(1.0 + 0.85 * len(cols), 0.9 + 0.42 * len(ctrls)))
    grid = [[ranks(runs, ctrls)[c] for _, runs in cols] for c in ctrls]
    ax.imshow(grid, cmap="RdYlGn_r", vmin=1, vmax=len(ctrls), aspect="auto")
    for i, c in enumerate(ctrls):
        for j, (_, runs) in enumerate(cols):
            r = runs.get(c)
            text = "%.3g" % (rms(r) * 1e6) if r is not None and ok(r) else "div"
            ax.text(j, i, text, ha="center", va="center", fontsize=7)
    ax.set_xticks(range(len(cols)))
    ax.set_xticklabels([label for label, _ in cols], rotation=40, ha="right", fontsize=8)
    ax.set_yticks(range(len(ctrls)))
    ax.set_yticklabels(ctrls, fontsize=8)
    ax.set_title("Rank by RMS position error (1 = best; cell: RMS in µm)", fontsize=9)
    fig.tight_layout()
    save(fig, folder, "ranking", written)

    # Error against the disturbance amplitude.
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    d = data["disturbance"]
    for k, c in enumerate(ctrls):
        for dist, style in (("exact", "-"), ("max_margin", "--")):
            pts = sorted((amplitude(r["plant.disturbance.amplitude"]), rms(r)) for r in d
                         if r["controller"] == c and r["controller.tension_distribution"] == dist)
            pts = [(a, e) for a, e in pts if math.isfinite(e)]
            if not pts:
                continue
            ax.loglog([a for a, _ in pts], [e * 1e6 for _, e in pts], style, marker="o",
                      markersize=3, color="C%d" % k, label=c if dist == "exact" else None)
    ax.set_xlabel("disturbance RMS force per axis (N; torque a tenth, N m)")
    ax.set_ylabel("RMS position error (µm)")
    ax.set_title("Helix under a random wrench (dashed: maximum-margin distribution)", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    save(fig, folder, "error_vs_disturbance", written)

    # Verdicts.
    v = {"best": [], "estimator": [], "tensions": []}
    lines = ["# Robustness verdicts", "",
             "Made by `/usr/bin/python3 plots/robustness.py results/robustness` from the runs.csv "
             "of the three studies (their specs: `studies/robustness_*.json`). RMS and max are "
             "of the Euclidean position error over the run; a run that diverged ranks last.", "",
             "## Best controller per condition", "",
             "| condition | best | its RMS µm | integrated RMS µm | integrated / best |",
             "|---|---|---|---|---|"]
    for label, runs in cols:
        rk = ranks(runs, ctrls)
        best = min(rk, key=rk.get)
        b, i = rms(runs[best]), rms(runs.get("integrated", {"status": "failed"})) \
            if "integrated" in runs else math.inf
        ratio = i / b if math.isfinite(i) and b > 0 else math.inf
        v["best"].append({"condition": label, "best": best, "best_rms_m": b,
                          "integrated_rms_m": i, "ratio": ratio})
        lines.append("| %s | %s | %.3g | %s | %s |" % (
            label, best, b * 1e6, "%.3g" % (i * 1e6) if math.isfinite(i) else "diverged",
            "%.3g" % ratio if math.isfinite(ratio) else "-"))
    lines += ["", "## What the pose estimator costs", "",
              "Forward kinematics from the encoders against the true pose, same noise; extra = "
              "RMS(FK) / RMS(true) - 1. The class is the simulated stability class.", "",
              "| encoder noise µm | controller | RMS true µm | RMS FK µm | extra | class FK |",
              "|---|---|---|---|---|---|"]
    n = data["noise"]
    for sigma in sorted({float(r["simulator.control.noise_length_m"]) for r in n}):
        for c in ctrls:
            pair = {r["simulator.control.estimator"]: r for r in n if r["controller"] == c and
                    float(r["simulator.control.noise_length_m"]) == sigma}
            if "true_pose" not in pair or "forward_kinematics" not in pair:
                continue
            t, f = rms(pair["true_pose"]), rms(pair["forward_kinematics"])
            extra = f / t - 1.0 if math.isfinite(t) and math.isfinite(f) and t > 0 else math.inf
            v["estimator"].append({"noise_m": sigma, "controller": c, "true_rms_m": t,
                                   "fk_rms_m": f, "extra": extra,
                                   "fk_class": pair["forward_kinematics"]["stability"]})
            lines.append("| %g | %s | %.3g | %.3g | %s | %s |" % (
                sigma * 1e6, c, t * 1e6, f * 1e6,
                "%+.0f %%" % (100 * extra) if math.isfinite(extra) else "-",
                pair["forward_kinematics"]["stability"]))
    amax = max(amplitude(r["plant.disturbance.amplitude"]) for r in d)
    lines += ["", "## Tensions at the largest disturbance (%g N)" % amax, "",
              "| controller | min tension exact N | min tension max_margin N |", "|---|---|---|"]
    for c in ctrls:
        tm = {r["controller.tension_distribution"]: float(r["min_tension_N"]) for r in d
              if r["controller"] == c and amplitude(r["plant.disturbance.amplitude"]) == amax}
        if "exact" in tm and "max_margin" in tm:
            v["tensions"].append({"controller": c, "exact_min_N": tm["exact"],
                                  "max_margin_min_N": tm["max_margin"]})
            lines.append("| %s | %.3g | %.3g |" % (c, tm["exact"], tm["max_margin"]))
    lines.append("")
    tmp = os.path.join(folder, ".VERDICTS.md.tmp")
    with open(tmp, "w") as f:
        f.write("\n".join(lines))
    written.append((tmp, os.path.join(folder, "VERDICTS.md")))
    tmp = os.path.join(folder, ".verdicts.json.tmp")
    with open(tmp, "w") as f:
        json.dump(v, f, indent=1, allow_nan=True)
        f.write("\n")
    written.append((tmp, os.path.join(folder, "verdicts.json")))
    tmp = os.path.join(folder, ".FIGURES.md.tmp")
    with open(tmp, "w") as f:
        f.write("# Figures\n\nMade by `/usr/bin/python3 plots/robustness.py results/robustness`.\n\n"
                "Rank of each controller per condition (RMS position error; 1 = best):\n\n"
                "![ranking](ranking.png)\n\n"
                "RMS position error against the disturbance amplitude:\n\n"
                "![error against disturbance](error_vs_disturbance.png)\n")
    written.append((tmp, os.path.join(folder, "FIGURES.md")))
    for tmp, final in written:
        os.replace(tmp, final)


if __name__ == "__main__":
    main()
