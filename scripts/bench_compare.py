#!/usr/bin/python3
"""Prints, benchmark by benchmark, the ratio of the median CPU times of two benchmark records
(written by scripts/bench.sh into results/bench/<flavour>/), so that a slowdown is visible.

Usage: bench_compare.py [--flavour default|native] [--threshold 0.10] [--fail] [NEW.json [OLD.json]]
Without files: the newest record of the flavour against the one before it (by their dates).
A ratio above 1 + threshold is marked "slower", below 1 / (1 + threshold) "faster". With --fail
the exit status is 1 when anything is slower.
"""
import argparse
import glob
import json
import os
import sys

UNIT = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}


def medians(record):
    """{program/benchmark: median CPU time in ns}."""
    out = {}
    for prog, benches in record["programs"].items():
        for b in benches:
            if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
                continue
            name = f"{prog}/{b.get('run_name', b['name'])}"
            out[name] = b["cpu_time"] * UNIT[b["time_unit"]]
    return out


def load(path):
    try:
        with open(path) as f:
            rec = json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        sys.exit(f"bench_compare: {path}: cannot read the record: {e}")
    if not isinstance(rec, dict) or "programs" not in rec:
        sys.exit(f"bench_compare: {path}: not a benchmark record (no 'programs' field)")
    return rec


def fmt_ns(v):
    for unit, scale in (("s", 1e9), ("ms", 1e6), ("us", 1e3)):
        if v >= scale:
            return f"{v / scale:.3g} {unit}"
    return f"{v:.3g} ns"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--flavour", default="default")
    ap.add_argument("--threshold", type=float, default=0.10)
    ap.add_argument("--fail", action="store_true")
    ap.add_argument("--dir", default=os.path.join(os.path.dirname(__file__), "..", "results", "bench"))
    ap.add_argument("files", nargs="*")
    a = ap.parse_args(argv)
    if len(a.files) > 2:
        ap.error("at most two records: NEW [OLD]")
    if len(a.files) < 2:
        recs = sorted(glob.glob(os.path.join(a.dir, a.flavour, "*.json")),
                      key=lambda p: load(p).get("date", ""))
        recs = [p for p in recs if os.path.abspath(p) not in map(os.path.abspath, a.files)]
        need = 2 - len(a.files)
        if len(recs) < need:
            print(f"bench_compare: fewer than two '{a.flavour}' records in {a.dir}; nothing to compare")
            return 0
        a.files += list(reversed(recs[-need:])) if need == 2 else [recs[-1]]
    new_p, old_p = a.files
    new, old = load(new_p), load(old_p)
    mn, mo = medians(new), medians(old)
    print(f"new: {new_p} (commit {new.get('commit')}, {new.get('date')})")
    print(f"old: {old_p} (commit {old.get('commit')}, {old.get('date')})")
    print(f"{'benchmark':<60} {'old':>10} {'new':>10} {'new/old':>8}")
    slower = 0
    for name in sorted(set(mn) | set(mo)):
        if name not in mn or name not in mo:
            print(f"{name:<60} {'only in ' + ('new' if name in mn else 'old'):>30}")
            continue
        r = mn[name] / mo[name] if mo[name] > 0 else float("inf")
        mark = ""
        if r > 1 + a.threshold:
            mark, slower = "  slower", slower + 1
        elif r < 1 / (1 + a.threshold):
            mark = "  faster"
        print(f"{name:<60} {fmt_ns(mo[name]):>10} {fmt_ns(mn[name]):>10} {r:>8.3f}{mark}")
    return 1 if (a.fail and slower) else 0


if __name__ == "__main__":
    sys.exit(main())
