#!/usr/bin/python3
"""Merges the Google Benchmark JSON of each bench program into one record (machine, commit,
build flavour, date) and writes the Markdown table of medians.

Usage: bench_record.py TMPDIR COMMIT FLAVOUR RECORD.json TABLE.md  (called by scripts/bench.sh)
"""
import datetime
import json
import os
import platform
import sys


def write_atomic(path, text):
    tmp = f"{path}.tmp.{os.getpid()}"
    with open(tmp, "w") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def cpu_model():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def main():
    d, commit, flavour, record_path, table_path = sys.argv[1:6]
    programs = {}
    context = None
    for f in sorted(os.listdir(d)):
        if not f.endswith(".json"):
            continue
        data = json.load(open(os.path.join(d, f)))
        programs[f[:-5]] = data["benchmarks"]
        context = context or data.get("context")
    record = {
        "record_version": 1,
        "commit": commit,
        "flavour": flavour,
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "machine": {"cpu": cpu_model(), "cores": os.cpu_count(), "kernel": platform.release()},
        "context": context,
        "programs": programs,
    }
    write_atomic(record_path, json.dumps(record, indent=1) + "\n")

    rows = [
        "# Benchmarks" + (" (native build, -march=native)" if flavour == "native" else "") + "\n",
        f"Made by `bash scripts/bench.sh{' --native' if flavour == 'native' else ''}` at commit "
        f"`{commit}` on {os.cpu_count()} cores of {cpu_model()}; Google Benchmark, 5 repetitions "
        "(1 for bench_identification), the median of the repetitions' means. CPU time is the "
        "process's own; real time includes any wait for a shared core. The same figures as "
        f"JSON: `{record_path}`; `scripts/bench_compare.py` compares two records.\n",
        "| program | benchmark | real median | CPU median | counters |",
        "| --- | --- | ---: | ---: | --- |",
    ]
    skip = {"name", "family_index", "per_family_instance_index", "run_name", "run_type",
            "repetitions", "threads", "aggregate_name", "aggregate_unit", "real_time",
            "cpu_time", "time_unit", "iterations", "repetition_index"}
    for prog, benches in programs.items():
        for b in benches:
            if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
                continue
            counters = ", ".join(f"{k} = {v:.4g}" for k, v in b.items()
                                 if k not in skip and isinstance(v, (int, float)))
            rows.append(f"| {prog} | {b.get('run_name', b['name'])} | "
                        f"{b['real_time']:.3g} {b['time_unit']} | "
                        f"{b['cpu_time']:.3g} {b['time_unit']} | {counters} |")
    # Notes below the marker (paired before/after measurements, the Python package's overhead)
    # are kept from the previous table: a new record replaces the figures, not the notes.
    notes = ""
    if os.path.exists(table_path):
        old = open(table_path).read()
        at = old.find(NOTES_MARKER)
        if at >= 0:
            notes = "\n" + old[at:]
    write_atomic(table_path, "\n".join(rows) + "\n" + notes)


NOTES_MARKER = "<!-- notes: kept by scripts/bench_record.py across runs of scripts/bench.sh -->"


if __name__ == "__main__":
    main()
