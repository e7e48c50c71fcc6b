#!/usr/bin/python3
"""Tests of plots/paper_figures.py and plots/study_plots.py (run by CTest as test "plots").

    /usr/bin/python3 tests/plots/test_plots.py [-v]

Builds small synthetic result folders in a temporary directory (runs.csv, norms.csv,
manifest.json, logs/run_<id>.csv, a robot JSON, a workspace scan CSV, all with the documented
columns), runs each script as a subprocess with /usr/bin/python3, and checks:
- every expected image exists as PNG (signature bytes, > 5 kB) and SVG, and FIGURES.md;
- re-running gives the same file list and byte-identical images;
- a missing column or file gives exit code 2, one line on stderr naming the file and the
  column, and leaves no image behind.
Exits non-zero on failure; the closing line is unittest's ("OK" or "FAILED (...)").
"""

import csv
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
PLOTS = os.path.join(REPO, "plots")
PYTHON = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
CONTROLLERS = ["joint", "workspace", "idc", "integrated"]
DOFS = ["x_m", "y_m", "z_m", "theta_x_deg", "theta_y_deg", "theta_z_deg"]

ROBOT = {
    "name": "test robot",
    "frame": {"half_length_m": 1.0, "half_width_m": 2.0, "half_height_m": 0.5},
    "platform": {"half_size_m": 0.1, "mass_kg": 5.0,
                 "inertia_kg_m2": [[0.033, 0, 0], [0, 0.033, 0], [0, 0, 0.033]],
                 "com_m": [0, 0, 0]},
    "cable_density_kg_per_m": 0.007,
    "tension_N": {"min": 10.0, "max": 500.0},
    "gravity_m_s2": [0, 0, -9.81],
    "cables": [{"frame_anchor_m": [sx * 1.0, sy * 2.0, sz * 0.5],
                "platform_anchor_m": [sx * 0.1, sy * 0.1, sz * 0.1]}
               for sz in (-1, 1) for sy in (-1, 1) for sx in (-1, 1)],
}

RUN_METRICS = ["rms_x_m", "rms_y_m", "rms_z_m", "rms_theta_x_deg", "rms_theta_y_deg",
               "rms_theta_z_deg", "max_x_m", "max_y_m", "max_z_m", "max_theta_x_deg",
               "max_theta_y_deg", "max_theta_z_deg", "rms_position_m", "max_position_m",
               "rms_rotation_deg", "max_rotation_deg", "min_tension_N", "max_tension_N",
               "time_below_min_s", "td_infeasible_steps", "simulated_s"]


def write_csv(path, header, rows):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)


def quality(c):
    return {"joint": 30.0, "workspace": 300.0, "idc": 3.0, "integrated": 0.1}[c]


def run_row(run_id, params, c, status, scale=1.0):
    q = quality(c) * scale * 1e-6
    vals = [q, q / 2, q / 5, q * 10, q * 20, q * 30, 3 * q, 1.5 * q, 0.6 * q, 30 * q, 60 * q,
            90 * q, 1.2 * q, 3.6 * q, 40 * q, 120 * q, 10.0 - scale, 150.0, 0.0, 0.0, 4.5]
    if status == "diverged":
        vals = [math.nan] * len(vals)
    return ([run_id] + params + [c, status, "1.5" if status == "diverged" else ""]
            + [f"{v:.6e}" for v in vals] + [""])


def make_paper_folder(root):
    """A fake results/paper: 4 controllers, logs for each, norms, manifest with the robot."""
    res = os.path.join(root, "results", "paper")
    spec_dir = os.path.join(root, "studies")
    os.makedirs(os.path.join(spec_dir, "robots"), exist_ok=True)
    with open(os.path.join(spec_dir, "robots", "robot.json"), "w") as f:
        json.dump(ROBOT, f)
    header = (["run_id", "controller.type", "controller", "status", "t_diverged_s"]
              + RUN_METRICS + ["error"])
    write_csv(os.path.join(res, "runs.csv"), header,
              [run_row(i, [c], c, "ok") for i, c in enumerate(CONTROLLERS)])
    nh = ["group", "controller", "norm", "status"] + DOFS + ["position_m", "rotation_deg",
                                                             "min_tension_N"]
    rows = []
    for c in CONTROLLERS:
        q = quality(c) * 1e-6
        rows.append(["base", c, "2", "ok", q, q / 2, q / 5, q * 10, q * 20, q * 30, q, q, 10])
        rows.append(["base", c, "inf", "ok", 3 * q, q, q / 2, q * 30, q * 60, q * 90, q, q, 10])
    write_csv(os.path.join(res, "norms.csv"), nh, rows)
    manifest = {"spec_file": os.path.join(spec_dir, "fake.json"),
                "spec": {"base": {"robot": "robots/robot.json"}}}
    with open(os.path.join(res, "manifest.json"), "w") as f:
        json.dump(manifest, f)
    lh = (["t_s", "xd_m", "yd_m", "zd_m", "qwd", "qxd", "qyd", "qzd", "x_m", "y_m", "z_m", "qw",
           "qx", "qy", "qz", "ex_m", "ey_m", "ez_m", "erx_deg", "ery_deg", "erz_deg"]
          + [f"L{i}_m" for i in range(1, 9)] + [f"t{i}_N" for i in range(1, 9)] + ["flags"])
    for run_id in range(4):
        rows = []
        for k in range(401):
            t = k * 0.01
            s = t / 4.0
            xd, yd, zd = 0.2 * math.cos(2 * math.pi * s) - 0.2, 0.2 * math.sin(2 * math.pi * s), \
                -0.1 + 0.2 * s
            e = [1e-7 * math.sin(3 * t + j) for j in range(3)] + \
                [1e-6 * math.cos(2 * t + j) for j in range(3)]
            th = 0.05 * math.sin(t)
            rows.append([f"{t:.3f}", xd, yd, zd, 1, 0, 0, 0, xd - e[0], yd - e[1], zd - e[2],
                         math.cos(th / 2), 0, 0, math.sin(th / 2)] + e + [2.0] * 8
                        + [10 + 40 * (1 + math.sin(t + i)) * (i % 3) for i in range(8)] + [0])
        write_csv(os.path.join(res, "logs", f"run_{run_id}.csv"), lh, rows)
    return res


def make_study_folder(root):
    """A fake sweep: controller x rate_hz (log) x duration_s, some diverged runs, a scan."""
    res = os.path.join(root, "results", "sweep")
    axes = ["controller.type", "simulator.control.rate_hz", "trajectory.duration_s"]
    header = (["run_id"] + axes + ["controller", "status", "t_diverged_s"] + RUN_METRICS
              + ["error"])
    rows = []
    rid = 0
    lowest = {"joint": 1e4, "workspace": 1e3, "idc": 3e3, "integrated": 1e4}
    for c in CONTROLLERS:
        for rate in (1e2, 1e3, 1e4, 1e5):
            for dur in (2.0, 4.0, 8.0):
                status = "ok" if rate >= lowest[c] or (rate * dur > 1e4 and c == "idc") else \
                    "diverged"
                rows.append(run_row(rid, [c, f"{rate:.9g}", f"{dur:.9g}"], c, status,
                                    scale=1e3 / rate * (4.0 / dur)))
                rid += 1
    write_csv(os.path.join(res, "runs.csv"), header, rows)
    ws = []
    for z in (-0.25, 0.0, 0.25):
        for y in [-1.5 + 0.1 * j for j in range(31)]:
            for x in [-0.8 + 0.1 * i for i in range(17)]:
                margin = 40.0 - 30.0 * (x / 0.8) ** 2 - 45.0 * (y / 1.5) ** 2 - 60 * z * z
                ws.append([f"{x:.6f}", f"{y:.6f}", f"{z:.6f}", "0", "0", "0", 1, 1,
                           1 if margin >= 0 else 0,
                           "-inf" if abs(x) > 0.79 and abs(y) > 1.49 else f"{margin:.6g}"])
    write_csv(os.path.join(res, "workspace_scan.csv"),
              ["x_m", "y_m", "z_m", "rx_rad", "ry_rad", "rz_rad", "full_rank", "wrench_closure",
               "feasible", "margin_N"], ws)
    return res


def run_script(name, *args):
    return subprocess.run([PYTHON, os.path.join(PLOTS, name)] + list(args),
                          capture_output=True, text=True, timeout=600)


def read_bytes(path):
    with open(path, "rb") as f:
        return f.read()


def images(folder):
    return sorted(f for f in os.listdir(folder) if f.endswith((".png", ".svg")))


class PlotTestBase(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="cdpr_plots_test_")

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def check_images(self, folder, stems):
        for stem in stems:
            png = os.path.join(folder, stem + ".png")
            svg = os.path.join(folder, stem + ".svg")
            self.assertTrue(os.path.isfile(png), png)
            self.assertTrue(os.path.isfile(svg), svg)
            with open(png, "rb") as f:
                self.assertEqual(f.read(8), PNG_SIGNATURE, png)
            self.assertGreater(os.path.getsize(png), 5000, png)
            with open(svg, "rb") as f:
                self.assertIn(b"<svg", f.read(2000), svg)
        leftovers = [f for f in os.listdir(folder) if f.endswith(".tmp")]
        self.assertEqual(leftovers, [])
        md = os.path.join(folder, "FIGURES.md")
        self.assertTrue(os.path.isfile(md))
        with open(md, encoding="utf-8") as f:
            text = f.read()
        for stem in stems:
            self.assertIn(f"]({stem}.png)", text)

    def check_rerun(self, script, folder, *args):
        before = images(folder)
        data = {f: read_bytes(os.path.join(folder, f)) for f in before}
        r = run_script(script, folder, *args)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(images(folder), before)
        for f in before:
            self.assertEqual(read_bytes(os.path.join(folder, f)), data[f],
                             f"{f} differs on re-run")

    def check_missing(self, script, folder, csv_rel, column, *args):
        """Drops `column` from folder/csv_rel: exit 2, one line naming file and column."""
        path = os.path.join(folder, csv_rel)
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
        k = rows[0].index(column)
        with open(path, "w", newline="") as f:
            csv.writer(f).writerows([r[:k] + r[k + 1:] for r in rows])
        r = run_script(script, folder, *args)
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        lines = r.stderr.strip().splitlines()
        self.assertEqual(len(lines), 1, r.stderr)
        self.assertIn(f"{csv_rel}: missing column '{column}'", lines[0])
        self.assertEqual(images(folder), [])
        self.assertFalse(os.path.exists(os.path.join(folder, "FIGURES.md")))


class PaperFiguresTest(PlotTestBase):
    STEMS = ["fig4_path", "fig5_errors", "fig6_tensions", "fig7_norms"]

    def test_figures_and_rerun(self):
        res = make_paper_folder(self.tmp)
        r = run_script("paper_figures.py", res)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.check_images(res, self.STEMS)
        self.assertEqual(images(res), sorted(s + e for s in self.STEMS for e in (".png", ".svg")))
        self.check_rerun("paper_figures.py", res)

    def test_robot_option(self):
        res = make_paper_folder(self.tmp)
        os.remove(os.path.join(res, "manifest.json"))
        robot = os.path.join(self.tmp, "studies", "robots", "robot.json")
        r = run_script("paper_figures.py", res, "--robot", robot)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.check_images(res, self.STEMS)

    def test_missing_log_column(self):
        res = make_paper_folder(self.tmp)
        self.check_missing("paper_figures.py", res, os.path.join("logs", "run_3.csv"), "ex_m")

    def test_missing_norms_column(self):
        res = make_paper_folder(self.tmp)
        self.check_missing("paper_figures.py", res, "norms.csv", "theta_y_deg")

    def test_missing_tension_column(self):
        res = make_paper_folder(self.tmp)
        self.check_missing("paper_figures.py", res, os.path.join("logs", "run_3.csv"), "t8_N")

    def test_missing_log_file(self):
        res = make_paper_folder(self.tmp)
        os.remove(os.path.join(res, "logs", "run_3.csv"))
        r = run_script("paper_figures.py", res)
        self.assertEqual(r.returncode, 2)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
        self.assertIn("run_3.csv: file not found", r.stderr)
        self.assertEqual(images(res), [])


class StudyPlotsTest(PlotTestBase):
    STEMS = ["sweep_simulator_control_rate_hz", "sweep_trajectory_duration_s",
             "heatmap_simulator_control_rate_hz__trajectory_duration_s_rms_position_m",
             "heatmap_simulator_control_rate_hz__trajectory_duration_s_rms_rotation_deg",
             "stability_simulator_control_rate_hz", "workspace_scan"]

    def test_plots_and_rerun(self):
        res = make_study_folder(self.tmp)
        r = run_script("study_plots.py", res)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.check_images(res, self.STEMS)
        self.assertEqual(images(res), sorted(s + e for s in self.STEMS for e in (".png", ".svg")))
        with open(os.path.join(res, "FIGURES.md"), encoding="utf-8") as f:
            text = f.read()
        # lowest stable rates of the synthetic data
        self.assertIn("Joint-space PD 1e+04 Hz", text)
        self.assertIn("Workspace PD 1e+03 Hz", text)
        self.check_rerun("study_plots.py", res)

    def test_figures_md_keeps_other_sections(self):
        sweep = make_study_folder(self.tmp)
        res = make_paper_folder(os.path.join(self.tmp, "p"))
        shutil.copy(os.path.join(sweep, "workspace_scan.csv"), res)
        r = run_script("study_plots.py", res)  # paper: no numeric axis, only the scan
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("no numeric sweep axis", r.stderr)
        r = run_script("paper_figures.py", res)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.check_images(res, PaperFiguresTest.STEMS + ["workspace_scan"])
        with open(os.path.join(res, "FIGURES.md"), encoding="utf-8") as f:
            text = f.read()
        self.assertIn("<!-- begin paper_figures -->", text)
        self.assertIn("<!-- begin study_plots -->", text)

    def test_missing_runs_column(self):
        res = make_study_folder(self.tmp)
        self.check_missing("study_plots.py", res, "runs.csv", "rms_position_m")

    def test_missing_workspace_column(self):
        res = make_study_folder(self.tmp)
        self.check_missing("study_plots.py", res, "workspace_scan.csv", "margin_N")

    def test_workspace_only(self):
        res = make_study_folder(self.tmp)
        ws = os.path.join(self.tmp, "scan.csv")
        shutil.move(os.path.join(res, "workspace_scan.csv"), ws)
        os.remove(os.path.join(res, "runs.csv"))
        r = run_script("study_plots.py", res, "--workspace", ws)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.check_images(res, ["workspace_scan"])

    def test_missing_runs_file(self):
        res = os.path.join(self.tmp, "empty")
        os.makedirs(res)
        r = run_script("study_plots.py", res)
        self.assertEqual(r.returncode, 2)
        self.assertIn("runs.csv: file not found", r.stderr)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)


if __name__ == "__main__":
    prog = unittest.main(exit=False, verbosity=2 if "-v" in sys.argv else 1)
    sys.exit(0 if prog.result.wasSuccessful() else 1)
