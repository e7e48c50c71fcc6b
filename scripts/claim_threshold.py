#!/usr/bin/python3
"""Where the paper's verdicts flip along one axis of a study (issue 16's sensitivity studies).

    /usr/bin/python3 scripts/claim_threshold.py RESULTS_DIR AXIS [--group PATH] [--unit UNIT]

RESULTS_DIR holds a study's runs.csv; AXIS is the swept scenario path (a runs.csv column);
--group splits the table by a second axis (one threshold table per value). For every value a of
AXIS (sorted) it reports, per controller, the stability class and the RMS position and rotation
errors, and the ratio r(a) = integrated / IDC of each. A run that diverged counts as an error of
infinity, so r = 0 where only IDC diverged and r = inf where only the integrated controller did.

The verdicts and where they change along the axis (between the two bracketing values; no
interpolation, since a divergence has no error to interpolate):
  - "integrated stable", "IDC stable": the run did not diverge and is not a limit cycle (where
    IDC is not stable, "beats IDC" compares with a divergence or a limit cycle);
  - "beats IDC": the integrated run is stable and r < 1 for position and for rotation;
  - "80 % below IDC" (the paper's claim): the same with r <= 0.2;
  - "paper bounds": integrated max position error < 4 um and max rotation error < 4e-5 deg.

Writes RESULTS_DIR/threshold.json and threshold.md, and replaces the section from MARKER to the
end of RESULTS_DIR/REPORT.md with threshold.md's text.
"""

import argparse
import csv
import json
import math
import os

MARKER = "## Where the verdicts flip (scripts/claim_threshold.py)"
CTRL = ("joint", "workspace", "idc", "integrated")


def err(row, col):
    return float(row[col]) if row["status"] == "ok" else math.inf


def ratio(a, b):
    if math.isinf(b):
        return 0.0 if math.isfinite(a) else math.nan
    return a / b if b > 0 else math.inf


def g3(x):
    return "nan" if math.isnan(x) else ("inf" if math.isinf(x) else f"{x:.3g}")


def verdicts(runs):
    i, d = runs["integrated"], runs["idc"]
    rp = ratio(err(i, "rms_position_m"), err(d, "rms_position_m"))
    rr = ratio(err(i, "rms_rotation_deg"), err(d, "rms_rotation_deg"))
    ok = i["status"] == "ok"
    stable = ok and i["stability"] == "stable"  # a limit cycle beats nothing
    return {"integrated stable": stable,
            "IDC stable": d["status"] == "ok" and d["stability"] == "stable",
            "beats IDC": stable and rp < 1 and rr < 1,
            "80 % below IDC": stable and rp <= 0.2 and rr <= 0.2,
            "paper bounds": ok and float(i["max_position_m"]) < 4e-6 and float(i["max_rotation_deg"]) < 4e-5,
            "ratio_position": rp, "ratio_rotation": rr}


def flips(values, table, name, unit):
    """Text: where verdict `name` changes along the sorted values."""
    out = []
    for k in range(1, len(values)):
        a, b = table[values[k - 1]][name], table[values[k]][name]
        if a != b:
            out.append(f"{'holds' if b else 'fails'} from {fmt(values[k])}{unit} (between {fmt(values[k - 1])} and {fmt(values[k])})")
    head = "holds" if table[values[0]][name] else "fails"
    return f"{head} at {fmt(values[0])}{unit}" + ("; " + "; ".join(out) if out else f", and everywhere up to {fmt(values[-1])}{unit}")


def num(v):
    """An axis value as a number where it is one (sorted numerically), else kept as text."""
    try:
        return float(v)
    except ValueError:
        return v


def fmt(v):
    return f"{v:g}" if isinstance(v, float) else str(v)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("root")
    ap.add_argument("axis")
    ap.add_argument("--group")
    ap.add_argument("--unit", default="")
    a = ap.parse_args()
    unit = (" " + a.unit) if a.unit else ""
    with open(os.path.join(a.root, "runs.csv"), newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    groups = list(dict.fromkeys(r[a.group] for r in rows)) if a.group else [None]
    if a.group and all(isinstance(num(g), float) for g in groups):
        groups.sort(key=float)
    order = {}  # text values keep the order of their first run
    for r in rows:
        order.setdefault(num(r[a.axis]), len(order))
    result = {"source": os.path.join(a.root, "runs.csv"), "axis": a.axis, "group": a.group, "groups": {}}
    lines = [MARKER, "",
             f"Along `{a.axis}`" + (f", for each `{a.group}`" if a.group else "") +
             ": ratio = integrated / IDC of the RMS error (0 where only IDC diverged, inf where "
             "only the integrated controller did); a verdict changes between the two values named.", ""]
    for g in groups:
        sel = [r for r in rows if g is None or r[a.group] == g]
        values = sorted({num(r[a.axis]) for r in sel}, key=lambda v: (isinstance(v, str), order[v]) if isinstance(v, str) else (False, v))
        by = {}
        for r in sel:
            by.setdefault(num(r[a.axis]), {})[r["controller"]] = r
        table = {v: verdicts(by[v]) for v in values if all(c in by[v] for c in ("idc", "integrated"))}
        values = [v for v in values if v in table]
        gkey = "all" if g is None else g
        result["groups"][gkey] = {"values": values, "verdicts": {fmt(v): table[v] for v in values}}
        if g is not None:
            lines += [f"### {a.group} = {g}", ""]
        lines += ["| verdict | along the axis |", "|---|---|"]
        for name in ("integrated stable", "IDC stable", "beats IDC", "80 % below IDC", "paper bounds"):
            text = flips(values, table, name, unit)
            result["groups"][gkey].setdefault("flips", {})[name] = text
            lines.append(f"| {name} | {text} |")
        lines += ["", f"| {a.axis} | controller | class | RMS ‖p‖ µm | RMS ‖θ‖ deg |",
                  "|---:|---|---|---:|---:|"]
        for v in values:
            for c in CTRL:
                r = by[v].get(c)
                if r is None:
                    continue
                lines.append(f"| {fmt(v)} | {c} | {r['stability']} | {g3(err(r, 'rms_position_m') * 1e6)} | "
                             f"{g3(err(r, 'rms_rotation_deg'))} |")
            t = table[v]
            lines.append(f"| {fmt(v)} | ratio | | {g3(t['ratio_position'])} | {g3(t['ratio_rotation'])} |")
        lines.append("")
    text = "\n".join(lines).rstrip("\n") + "\n"
    with open(os.path.join(a.root, "threshold.json"), "w", encoding="utf-8") as f:
        json.dump(result, f, indent=2, allow_nan=True)
        f.write("\n")
    with open(os.path.join(a.root, "threshold.md"), "w", encoding="utf-8") as f:
        f.write("# " + MARKER[3:] + "\n" + text[len(MARKER) + 1:])
    rep = os.path.join(a.root, "REPORT.md")
    with open(rep, encoding="utf-8") as f:
        s = f.read()
    cut = s.find(MARKER)
    s = (s if cut < 0 else s[:cut]).rstrip("\n") + "\n\n" + text
    with open(rep, "w", encoding="utf-8") as f:
        f.write(s)
    print(text)


if __name__ == "__main__":
    main()
