#!/usr/bin/env python3
"""Imports every model of CASPR's model library into studies/robots/caspr/.

Usage: scripts/caspr_import.py CASPR_DIR COMMIT [--cdpr build/studies/cdpr] [--out DIR]

CASPR_DIR is a checkout of https://github.com/darwinlau/CASPR at COMMIT. Each row of its
data/model_config/models/models_list.csv (name, folder, bodies file, cables file, ...) is run
through `cdpr robot import --from caspr`; the imported robots are written as DIR/<folder>.json
and DIR/SOURCES.md lists them and the refused models with the reasons. A model's other cable
sets (not its default_cable_set) are imported too, as DIR/<folder>-<set id>.json.
"""
import argparse
import csv
import os
import subprocess
import sys
import xml.etree.ElementTree as ET


def resolve(root, rel):
    """The folder `rel` under `root`, matching each part case-insensitively (the list's paths
    do not always match the folders' case)."""
    path = root
    for part in [p for p in rel.split("/") if p]:
        if os.path.isdir(os.path.join(path, part)):
            path = os.path.join(path, part)
            continue
        hits = [e for e in os.listdir(path) if e.lower() == part.lower()]
        if len(hits) != 1:
            return None
        path = os.path.join(path, hits[0])
    return path


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("caspr")
    ap.add_argument("commit")
    ap.add_argument("--cdpr", default="build/studies/cdpr")
    ap.add_argument("--out", default="studies/robots/caspr")
    a = ap.parse_args()
    models = os.path.join(a.caspr, "data", "model_config", "models")
    os.makedirs(a.out, exist_ok=True)
    imported, refused = [], []
    with open(os.path.join(models, "models_list.csv"), newline="") as f:
        rows = [r for r in csv.reader(f) if r and r[0].strip()]
    for row in rows:
        name, rel = row[0].strip(), row[1].strip()
        folder = resolve(models, rel)
        where = "data/model_config/models" + rel.rstrip("/")
        if folder is None:
            refused.append((name, where, "folder not found"))
            continue
        where = os.path.relpath(folder, a.caspr)
        stem = os.path.basename(folder.rstrip("/"))
        origin = "darwinlau/CASPR commit %s, %s" % (a.commit, where)
        cables = [f for f in os.listdir(folder) if f.endswith("_cables.xml")]
        root = ET.parse(os.path.join(folder, cables[0])).getroot() if len(cables) == 1 else None
        default = root.get("default_cable_set") if root is not None else None
        sets = [None]
        if root is not None:
            sets += [s.get("id") for s in root.findall("cable_set") if s.get("id") != default]
        default_reason = None
        for cs in sets:
            label = name if cs is None else "%s, cable set %s" % (name, cs)
            fname = stem + ("" if cs is None else "-" + cs.replace(" ", "_")) + ".json"
            cmd = [a.cdpr, "robot", "import", "--from", "caspr", folder,
                   "--out", os.path.join(a.out, fname), "--name", label, "--origin", origin]
            if cs is not None:
                cmd += ["--cable-set", cs]
            r = subprocess.run(cmd, capture_output=True, text=True)
            if r.returncode == 0:
                imported.append((label, where, fname))
            elif r.returncode == 4:
                reason = r.stderr.strip().split(": ", 3)[-1]
                if cs is None:
                    default_reason = reason
                if cs is None or reason != default_reason:
                    refused.append((label, where, reason))
            else:
                sys.exit("%s: cdpr failed (status %d): %s" % (label, r.returncode, r.stderr.strip()))
            print("%-50s %s" % (label, "imported" if r.returncode == 0 else "refused"))
    write_sources(a, imported, refused)
    print("%d imported, %d refused" % (len(imported), len(refused)))


def write_sources(a, imported, refused):
    lines = [
        "# Robots imported from CASPR",
        "",
        "Written by `scripts/caspr_import.py` (rerun it to regenerate this folder) with",
        "`cdpr robot import --from caspr` (docs/ROBOTS.md §Importing CASPR models).",
        "",
        "- Source: CASPR, the MATLAB toolbox for cable-driven parallel robots,",
        "  https://github.com/darwinlau/CASPR, commit %s, every model of" % a.commit,
        "  `data/model_config/models/models_list.csv` (its folder's `*_bodies.xml` and",
        "  `*_cables.xml`): its default cable set as `<folder>.json`, each other cable set as",
        "  `<folder>-<set id>.json`.",
        "- Licence: BSD 3-Clause License, Copyright (c) 2017, Darwin Lau (CASPR's `LICENSE`).",
        "  The numbers are redistributed here under it; the copyright notice, conditions and",
        "  disclaimer are reproduced in `tests/data/caspr/README.md`.",
        "- Each file's `source` names the model's folder and the commit; its `notes` say what the",
        "  importer assumed (home pose, sizes, cable mass, defaults).",
        "- `cogiro.json`, `acrobot.json` and `ipanema1.json` one folder up are hand-made from the",
        "  same CASPR models, with assumed cable masses and diameters for the studies; the",
        "  imports here keep CASPR's numbers only (massless cables). Their anchors, mass,",
        "  centre of mass, inertia, tension limits and sizes are the same numbers",
        "  (`tests/test_caspr_import.cpp` checks it).",
        "- The list's folders `/SCDM/spatial_manipulators/NIST_RoboCrane/` and",
        "  `/SCDM/spherical_manipulators/Myorob_shoulder/` differ in case from the repository's",
        "  (`NIST_ROBOCRANE`, `myorob_shoulder`); the script matches folders case-insensitively.",
        "",
        "## Imported (%d files: %d models' default cable sets, %d other cable sets)"
        % (len(imported), sum(", cable set " not in n for n, _, _ in imported),
           sum(", cable set " in n for n, _, _ in imported)),
        "",
        "| file | CASPR model | folder |",
        "|---|---|---|",
    ]
    lines += ["| `%s` | %s | `%s` |" % (f, n, w) for n, w, f in imported]
    lines += ["", "## Refused (%d models, %d other cable set(s))"
              % (sum(", cable set " not in n for n, _, _ in refused),
                 sum(", cable set " in n for n, _, _ in refused)), "",
              "A model's other cable sets refused for the same reason as its default set are not "
              "listed.", "", "| CASPR model | folder | reason |", "|---|---|---|"]
    lines += ["| %s | `%s` | %s |" % (n, w, why.replace("|", "\\|")) for n, w, why in refused]
    with open(os.path.join(a.out, "SOURCES.md"), "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
