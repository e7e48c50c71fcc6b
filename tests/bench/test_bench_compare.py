#!/usr/bin/python3
"""scripts/bench_compare.py on two synthetic records: the ratios are new/old of the median CPU
times in common units, and --fail turns a slowdown into exit status 1."""
import io
import json
import os
import subprocess
import sys
import tempfile
import unittest

SCRIPT = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "bench_compare.py")


def record(date, benches):
    return {"record_version": 1, "commit": date, "date": date,
            "programs": {"bench_x": [dict(name=n + "_median", run_name=n, run_type="aggregate",
                                          aggregate_name="median", cpu_time=t, real_time=t,
                                          time_unit=u) for n, t, u in benches] +
                         [dict(name=n + "_mean", run_name=n, run_type="aggregate",
                               aggregate_name="mean", cpu_time=1e9, real_time=1e9,
                               time_unit="ns") for n, _, _ in benches]}}


class BenchCompare(unittest.TestCase):
    def run_compare(self, d, *args):
        p = subprocess.run([sys.executable, SCRIPT, "--dir", d, *args], capture_output=True,
                           text=True)
        return p.returncode, p.stdout + p.stderr

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        d = os.path.join(self.tmp.name, "default")
        os.makedirs(d)
        # old: A 1 us, B 200 ns; new: A 500 ns (2x faster, other unit), B 300 ns (1.5x slower).
        json.dump(record("2026-01-01T00:00:00", [("A", 1.0, "us"), ("B", 200, "ns")]),
                  open(os.path.join(d, "old.json"), "w"))
        json.dump(record("2026-02-01T00:00:00", [("A", 500, "ns"), ("B", 300, "ns")]),
                  open(os.path.join(d, "new.json"), "w"))

    def tearDown(self):
        self.tmp.cleanup()

    def line(self, out, name):
        return next(l for l in out.splitlines() if l.startswith("bench_x/" + name + " "))

    def test_ratios_against_the_previous_record(self):
        rc, out = self.run_compare(self.tmp.name)
        self.assertEqual(rc, 0, out)
        self.assertIn("0.500  faster", self.line(out, "A"))
        self.assertIn("1.500  slower", self.line(out, "B"))
        self.assertIn("commit 2026-02-01", out.splitlines()[0])  # newest is "new"

    def test_fail_on_slowdown(self):
        rc, out = self.run_compare(self.tmp.name, "--fail")
        self.assertEqual(rc, 1, out)
        rc, out = self.run_compare(self.tmp.name, "--fail", "--threshold", "0.6")
        self.assertEqual(rc, 0, out)

    def test_a_file_that_is_not_a_record_is_a_clear_error(self):
        bad = os.path.join(self.tmp.name, "bad.json")
        open(bad, "w").write("{}")
        rc, out = self.run_compare(self.tmp.name, bad, bad)
        self.assertNotEqual(rc, 0)
        self.assertIn("bad.json", out)
        self.assertIn("programs", out)


class BenchRecordNotes(unittest.TestCase):
    """scripts/bench_record.py rewrites the table of medians and keeps the notes below its
    marker (paired measurements written by hand) from the previous table."""

    def test_notes_survive_a_new_record(self):
        record_script = os.path.join(os.path.dirname(SCRIPT), "bench_record.py")
        sys.path.insert(0, os.path.dirname(SCRIPT))
        import bench_record
        with tempfile.TemporaryDirectory() as tmp:
            runs = os.path.join(tmp, "runs")
            os.makedirs(runs)
            json.dump({"benchmarks": [dict(name="BM_A_median", run_name="BM_A",
                                           run_type="aggregate", aggregate_name="median",
                                           cpu_time=5.0, real_time=5.0, time_unit="ns")]},
                      open(os.path.join(runs, "bench_x.json"), "w"))
            table = os.path.join(tmp, "benchmarks.md")
            with open(table, "w") as f:
                f.write("# Benchmarks\n\n| old | table |\n\n" + bench_record.NOTES_MARKER +
                        "\n\n## A note\n\nmeasured by hand\n")
            p = subprocess.run([sys.executable, record_script, runs, "abc1234", "default",
                                os.path.join(tmp, "rec.json"), table], capture_output=True,
                               text=True)
            self.assertEqual(p.returncode, 0, p.stderr)
            text = open(table).read()
            self.assertIn("BM_A", text)
            self.assertNotIn("| old | table |", text)
            self.assertTrue(text.rstrip().endswith("measured by hand"), text)
            self.assertEqual(text.count(bench_record.NOTES_MARKER), 1)


if __name__ == "__main__":
    unittest.main()
