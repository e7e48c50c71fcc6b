#!/usr/bin/python3
"""Writes results/VERDICTS.md: every verdict the committed studies reached, in one place.

    /usr/bin/python3 scripts/verdicts.py [--check]

Nothing in it is typed in: each section is read from files the study runner or a result script
wrote (claims.json of a study, results/robots/VERDICTS.md, results/robustness/VERDICTS.md,
threshold.md of a sweep), and each names its source. scripts/paper.sh runs it after the studies.
--check writes nothing and exits 1 if the committed results/VERDICTS.md is not what the
sources give now (the CTest test "verdicts").
"""

import json
import os
import re
import sys

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RES = os.path.join(REPO, "results")


def read(path):
    with open(path, encoding="utf-8") as f:
        return f.read()


def demote(md, by=1):
    """The markdown with its title line dropped and every heading `by` levels deeper."""
    lines = md.splitlines()
    if lines and lines[0].startswith("# "):
        lines = lines[1:]
    return "\n".join(("#" * by + l) if l.startswith("#") else l for l in lines).strip()


def claims_table(path):
    rows = json.loads(read(path))
    out = ["| claim | paper | ours | verdict |", "| --- | --- | --- | --- |"]
    for r in rows:
        out.append(f"| {r['claim']} | {r['paper']} | {r['ours']} | **{r['verdict']}** |")
    return "\n".join(out)


def study_title(folder):
    """The first heading of a study's REPORT.md, without its leading '#'s."""
    report = os.path.join(RES, folder, "REPORT.md")
    if not os.path.exists(report):
        return folder
    for line in read(report).splitlines():
        if line.startswith("#"):
            return line.lstrip("#").strip()
    return folder


def section_of(md, heading):
    """The text under `heading` (a whole '## ...' line) up to the next heading of its level."""
    m = re.search(r"^" + re.escape(heading) + r"\s*$", md, re.M)
    if not m:
        raise SystemExit(f"verdicts.py: no section {heading!r} in the source")
    level = len(heading) - len(heading.lstrip("#"))
    rest = md[m.end():]
    nxt = re.search(r"^#{1,%d} " % level, rest, re.M)
    return rest[: nxt.start() if nxt else len(rest)].strip()


def build():
    out = [
        "# Verdicts of every committed study",
        "",
        "Written by `/usr/bin/python3 scripts/verdicts.py` (run by `scripts/paper.sh`) from the "
        "files each study wrote; do not edit by hand. Each section names its source; the "
        "reasons behind the verdicts are in each study's `REPORT.md` and in "
        "[docs/FINDINGS.md](../docs/FINDINGS.md).",
        "",
        "## The paper's claims on the paper's robot",
        "",
        "Source: [paper/claims.json](paper/claims.json) (the study runner's verdicts on the "
        "default helix; [paper/REPORT.md](paper/REPORT.md)).",
        "",
        claims_table(os.path.join(RES, "paper", "claims.json")),
        "",
        "## On every shipped robot",
        "",
        "Source: [robots/VERDICTS.md](robots/VERDICTS.md).",
        "",
        demote(read(os.path.join(RES, "robots", "VERDICTS.md")), 1),
        "",
        "## Which controller wins where",
        "",
        "Source: [robustness/VERDICTS.md](robustness/VERDICTS.md).",
        "",
        section_of(read(os.path.join(RES, "robustness", "VERDICTS.md")),
                   "## Best controller per condition"),
        "",
        "## Where the verdicts flip along a sweep",
        "",
    ]
    folders = sorted(d for d in os.listdir(RES) if os.path.isdir(os.path.join(RES, d)))
    for d in folders:
        t = os.path.join(RES, d, "threshold.md")
        if os.path.exists(t):
            out += [f"### {study_title(d)}", "", f"Source: [{d}/threshold.md]({d}/threshold.md).",
                    "", demote(read(t), 1), ""]
    out += ["## Claims checked by the sweeps", ""]
    for d in folders:
        c = os.path.join(RES, d, "claims.json")
        if d != "paper" and os.path.exists(c):
            out += [f"### {study_title(d)}", "", f"Source: [{d}/claims.json]({d}/claims.json).",
                    "", claims_table(c), ""]
    out += ["## Every other study", "",
            "These studies write tables, not verdicts; their reports read them.", ""]
    for d in folders:
        if d in ("paper", "robots", "robustness"):
            continue
        has = [f for f in ("threshold.md", "claims.json") if os.path.exists(os.path.join(RES, d, f))]
        report = os.path.join(RES, d, "REPORT.md")
        if not has and os.path.exists(report):
            out.append(f"- [{d}/REPORT.md]({d}/REPORT.md): {study_title(d)}")
    return "\n".join(out).rstrip() + "\n"


def main():
    text = build()
    target = os.path.join(RES, "VERDICTS.md")
    if "--check" in sys.argv[1:]:
        if not os.path.exists(target) or read(target) != text:
            print("results/VERDICTS.md is not what scripts/verdicts.py gives from the committed "
                  "results: run /usr/bin/python3 scripts/verdicts.py", file=sys.stderr)
            sys.exit(1)
        print("results/VERDICTS.md agrees with its sources")
        return
    tmp = target + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, target)
    print("results/VERDICTS.md")


if __name__ == "__main__":
    main()
