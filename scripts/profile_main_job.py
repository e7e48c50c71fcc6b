#!/usr/bin/python3
"""Writes results/profile_main_job.md: where the main job's time goes, one row per phase.

    /usr/bin/python3 scripts/profile_main_job.py [PHASES.tsv]     (default build/paper_phases.tsv)

scripts/paper.sh records each phase it runs (a study, a workspace scan, a stability analysis, a
plot script) in PHASES.tsv: name, wall seconds, CPU seconds of the phase's processes, and the
output folder. For a study the folder's journal.jsonl adds the runs, the RK4 steps (simulated
time over the plant step, summed over runs), the runs' own wall seconds (each run is one thread)
and the plant step, and its inputs/base.json says why that step: the paper's step, chosen for
accuracy; a step shortened for the RK4 stability limit of a stiff loop (scaled gains on another
robot, stiff cables or drums); or the control period split into RK4 steps under sampled control.
"""

import json
import os
import re
import sys

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PAPER_STEP_S = 5e-5  # docs/MODEL.md §Integration: the paper's default plant step


def journal(folder):
    path = os.path.join(folder, "journal.jsonl")
    if not os.path.exists(path):
        return []
    recs = []
    with open(path, encoding="utf-8") as f:
        for n, line in enumerate(f):
            if n == 0 or not line.strip():
                continue
            r = json.loads(line)
            if "metrics" in r and isinstance(r["metrics"], dict):
                recs.append(r["metrics"])
    return recs


def why_step(folder, steps):
    """Why the study's plant step is what it is, from its base scenario."""
    base = os.path.join(folder, "inputs", "base.json")
    sc = json.load(open(base, encoding="utf-8")) if os.path.exists(base) else {}
    sim = sc.get("simulator", {})
    plant = sc.get("plant", {})
    ctl = sim.get("control", {})
    h = min(steps) if steps else None
    if ctl.get("mode") == "sampled":
        return "sampled control: the control period split into RK4 steps of at most dt_s"
    if plant.get("drive") == "winch" or "elastic" in str(plant.get("cable_model", "")):
        return "RK4 stability limit of the stiff cable or drum modes"
    if h is not None and h < PAPER_STEP_S * 0.999:
        return "RK4 stability limit of the loop with the gains scaled to the robot"
    return "the paper's step (accuracy; RK4's stable limit is 5.3e-5 s, results/stability/)"


def fmt(x, digits=3):
    if x is None:
        return ""
    if isinstance(x, int):
        return f"{x:,}".replace(",", " ")
    return f"{x:.{digits}g}"


def main():
    phases_path = sys.argv[1] if len(sys.argv) > 1 else os.path.join(REPO, "build", "paper_phases.tsv")
    rows = []
    with open(phases_path, encoding="utf-8") as f:
        for line in f:
            parts = line.rstrip("\n").split("\t")
            if len(parts) < 3:
                continue
            name, wall, cpu = parts[0], float(parts[1]), float(parts[2])
            folder = parts[3] if len(parts) > 3 and parts[3] else ""
            # The phase by its command and main argument: "cdpr study studies/paper.json".
            words = name.split()
            short = " ".join(words[:3]) if words and words[0] in ("cdpr", "python3") else name
            short = re.sub(r"/tmp/tmp\.[^/ ]+/", "(temporary folder)/", short)
            if folder:
                # A scratch file of a script (mktemp -d) has a new name each run: shown as such.
                shown = re.sub(r"^/tmp/tmp\.[^/]+/", "(temporary folder)/", folder)
                short += f" → {shown}"
            rows.append((short, wall, cpu, os.path.join(REPO, folder) if folder else ""))
    total_cpu = sum(r[2] for r in rows) or 1.0
    total_wall = sum(r[1] for r in rows)
    out = ["# Where the main job's time goes",
           "",
           "Written by `/usr/bin/python3 scripts/profile_main_job.py` from the phases "
           "`scripts/paper.sh` recorded (`build/paper_phases.tsv`) and the studies' journals; "
           "CPU is user + system time of the phase's processes (all threads), the runs' wall the sum of each "
           "run's own wall time (one thread a run; above the CPU when the machine is shared). Sorted by CPU.",
           "",
           f"Whole job: {fmt(total_wall)} s wall, {fmt(total_cpu)} s CPU.",
           "",
           "| phase | runs | RK4 steps | CPU s | share | wall s | runs' wall s, summed | plant step s | why that step |",
           "|---|---:|---:|---:|---:|---:|---:|---:|---|"]
    for name, wall, cpu, folder in sorted(rows, key=lambda r: -r[2]):
        recs = journal(folder) if folder else []
        steps = [m["plant_step_s"] for m in recs if m.get("plant_step_s")]
        rk4 = sum(int(round(m.get("simulated_s", 0) / m["plant_step_s"]))
                  for m in recs if m.get("plant_step_s"))
        run_cpu = sum(m.get("wall_s", 0.0) for m in recs)
        h = ""
        if steps:
            lo, hi = min(steps), max(steps)
            h = fmt(lo) if lo == hi else f"{fmt(lo)} to {fmt(hi)}"
        out.append(f"| {name} | {len(recs) or ''} | {fmt(rk4) if recs else ''} | {fmt(cpu)} | "
                   f"{100 * cpu / total_cpu:.1f} % | {fmt(wall)} | "
                   f"{fmt(run_cpu) if recs else ''} | {h} | "
                   f"{why_step(folder, steps) if recs else ''} |")
    target = os.path.join(REPO, "results", "profile_main_job.md")
    with open(target + ".tmp", "w", encoding="utf-8") as f:
        f.write("\n".join(out) + "\n")
    os.replace(target + ".tmp", target)
    print("results/profile_main_job.md")


if __name__ == "__main__":
    main()
