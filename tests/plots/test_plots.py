#!/usr/bin/python3
"""Tests of plots/paper_figures.py, plots/study_plots.py, plots/stability_plots.py and
plots/workspace_maps.py (run by
CTest as test "plots").

    /usr/bin/python3 tests/plots/test_plots.py [-v]

Builds small synthetic result folders in a temporary directory (runs.csv, norms.csv,
manifest.json, logs/run_<id>.csv, a robot JSON, a workspace scan CSV, a rate sweep with
"continuous" and the stability / spectral_radius columns, a stability.json, realistic-rate
studies on a helix and at start poses, all with the documented columns and fields), runs each
script as a subprocess with /usr/bin/python3, and checks:
- every expected image exists as PNG (signature bytes, > 5 kB) and SVG, and FIGURES.md;
- re-running gives the same file list and byte-identical images;
- a missing column, field or file gives exit code 2, one line on stderr naming the file and the
  column or field, and leaves no image behind;
- the numbers the scripts derive (lowest all-stable rate, ranking ratios and fractions) against
  the values built into the synthetic data.
Exits non-zero on failure; the closing line is unittest's ("OK" or "FAILED (...)").
"""

import csv
import hashlib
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


def write_inputs(res, robot):
    """DIR/inputs/ as cdpr study writes it: the robot's copy, base.json naming it, inputs.json."""
    inputs = os.path.join(res, "inputs")
    os.makedirs(inputs, exist_ok=True)
    text = json.dumps(robot).encode()
    with open(os.path.join(inputs, "robot.json"), "wb") as f:
        f.write(text)
    with open(os.path.join(inputs, "base.json"), "w") as f:
        json.dump({"robot": "robot.json"}, f)
    with open(os.path.join(inputs, "inputs.json"), "w") as f:
        json.dump([{"path": "robots/robot.json", "resolved": "/x/robots/robot.json",
                    "sha256": hashlib.sha256(text).hexdigest(), "copy": "robot.json"}], f)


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
    write_inputs(res, ROBOT)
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


RATE_AXIS = "simulator.control.rate_hz"
STAB_RATES = ["1000", "3000", "10000", "30000", "continuous"]
# class per controller and rate (the last: continuous); lowest all-stable rate by construction:
# joint 1e4, workspace 3e3, idc none (limit cycle at the top rate), integrated 3e4
STAB_CLASSES = {
    "joint": ["diverged", "limit_cycle", "stable", "stable", "stable"],
    "workspace": ["limit_cycle", "stable", "stable", "stable", "stable"],
    "idc": ["diverged", "stable", "stable", "limit_cycle", "stable"],
    "integrated": ["diverged", "diverged", "limit_cycle", "stable", "stable"],
}


def make_rate_folder(root, with_rho=True):
    """A rate sweep with "continuous", the stability column and (optionally) spectral_radius:
    rho = 1.5 where not stable, 0.99 where stable, except joint at 1e4 Hz (rho 1.02 but
    stable: the one run where the linear and simulated verdicts disagree)."""
    res = os.path.join(root, "results", "rate")
    header = (["run_id", RATE_AXIS, "controller.type", "controller", "status", "stability",
               "t_diverged_s"] + RUN_METRICS + (["spectral_radius"] if with_rho else [])
              + ["error"])
    rows = []
    rid = 0
    for j, rate in enumerate(STAB_RATES):
        for c in CONTROLLERS:
            cls = STAB_CLASSES[c][j]
            status = "diverged" if cls == "diverged" else "ok"
            r = run_row(rid, [rate, c], c, status, scale=1.0 + j)
            rho = "nan" if rate == "continuous" else (
                "1.02" if (c, rate) == ("joint", "10000") else
                "0.99" if cls == "stable" else "1.5")
            rows.append(r[:4] + [status, cls] + r[5:-1] + ([rho] if with_rho else []) + [""])
            rid += 1
    write_csv(os.path.join(res, "runs.csv"), header, rows)
    return res


def make_stability_json(root):
    """stability.json with the documented fields: rho(f) = max(0.999, f_b / f) per controller
    (so min_stable_rate_hz = f_b), a 4 x 5 map with f_b proportional to the gain scale."""
    folder = os.path.join(root, "stab")
    os.makedirs(folder, exist_ok=True)
    bounds = {"joint": 12000.0, "idc": 15000.0, "integrated": 26000.0}
    rates = [1e3 * 2 ** k for k in range(7)]
    map_rates = [500.0, 2e3, 8e3, 3.2e4, 1.28e5]
    ctrls = []
    for c, fb in bounds.items():
        curve = [{"rate_hz": f, "spectral_radius": max(0.999, fb / f)} for f in rates]
        rows = []
        for g in (0.1, 0.5, 1.0, 2.0):
            rho = [max(0.995, g * fb / f) for f in map_rates]
            rho[0] = None if g == 0.1 else rho[0]  # a cell that was not computed
            rows.append({"gain_scale": g, "spectral_radius": rho, "min_stable_rate_hz": g * fb})
        ctrls.append({
            "controller": c, "found": True, "gain_scale": 1.0, "min_stable_rate_hz": fb,
            "rate_below_hz": fb * 0.99, "spectral_radius_above": 0.999,
            "spectral_radius_below": 1.01,
            "simulated_below": {"class": "limit_cycle", "rate_hz": 0.95 * fb},
            "simulated_above": {"class": "stable", "rate_hz": 1.05 * fb},
            "unstable_mode": {"dof": "theta_z", "frequency_hz": fb / 2, "modulus": 1.01},
            "continuous": {"max_real_part_per_s": -10.0, "rk4_max_step_s": 1e-4},
            "curve": curve, "map": {"rates_hz": map_rates, "rows": rows}})
    with open(os.path.join(folder, "stability.json"), "w") as f:
        json.dump({"scenario": "test.json", "controllers": ctrls}, f)
    return folder


REAL_RATES = ["1000", "2000", "4000"]
POSES = [f"[{0.1 * k:.1f};0;0]" for k in range(10)]


def make_realistic_folders(root):
    """Helix study: integrated = 0.5 x IDC in max position and 0.8 x in max rotation, but the
    integrated run diverges at 1 kHz. Poses study: integrated / IDC = 0.5 at poses 0..6, 2.0 at
    7..9 (both errors); at 1 kHz the IDC run of pose 9 is a limit cycle (that pose is left
    out). Expected ranking: helix 1 kHz none, 2 and 4 kHz 0.5 / 0.8; poses median 0.5, fraction
    integrated < IDC 7/9 at 1 kHz and 7/10 at 2 and 4 kHz."""
    helix = os.path.join(root, "results", "realistic_rates")
    poses = os.path.join(root, "results", "realistic_rates_poses")
    base = {"joint": 3e-3, "workspace": 2e-2, "idc": 1e-3, "integrated": 5e-4}
    header = (["run_id", RATE_AXIS, "controller.type", "controller", "status", "stability",
               "t_diverged_s", "max_position_m", "max_rotation_deg", "error"])
    rows = []
    for j, r in enumerate(REAL_RATES):
        for c in CONTROLLERS:
            cls = "diverged" if (c, r) == ("integrated", "1000") else "stable"
            pos = base[c] / (j + 1)
            rot = (0.008 if c == "integrated" else 0.01) / (j + 1)
            rows.append([len(rows), r, c, c, "diverged" if cls == "diverged" else "ok", cls,
                         "", f"{pos:.9g}", f"{rot:.9g}", ""])
    write_csv(os.path.join(helix, "runs.csv"), header, rows)
    header = (["run_id", RATE_AXIS, "trajectory.p0_m", "controller.type", "controller",
               "status", "stability", "t_diverged_s", "max_position_m", "max_rotation_deg",
               "error"])
    rows = []
    for r in REAL_RATES:
        for k, p in enumerate(POSES):
            for c in CONTROLLERS:
                cls = "limit_cycle" if (c, r, k) == ("idc", "1000", 9) else "stable"
                v = 1e-3 * (1 + k)
                if c == "integrated":
                    v *= 0.5 if k < 7 else 2.0
                elif c != "idc":
                    v *= 3.0
                rows.append([len(rows), r, p, c, c, "ok", cls, "", f"{v:.9g}",
                             f"{10 * v:.9g}", ""])
    write_csv(os.path.join(poses, "runs.csv"), header, rows)
    return helix, poses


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

    def test_the_study_robot_or_an_error(self):
        # The robot comes from the study's own inputs/, never from elsewhere: without the copy,
        # or with a copy that is not the one the study ran (sha256), the script names the file.
        res = make_paper_folder(self.tmp)
        copy = os.path.join(res, "inputs", "robot.json")
        with open(copy, "a") as f:
            f.write(" ")
        r = run_script("paper_figures.py", res)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("robot.json: sha256", r.stderr)
        self.assertIn("not the robot the study ran", r.stderr)
        os.remove(copy)
        r = run_script("paper_figures.py", res)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("robot.json", r.stderr)
        self.assertEqual(images(res), [])

    def test_robot_option(self):
        res = make_paper_folder(self.tmp)
        os.remove(os.path.join(res, "manifest.json"))
        shutil.rmtree(os.path.join(res, "inputs"))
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

    def test_norms_with_stability_column(self):
        res = make_paper_folder(self.tmp)
        path = os.path.join(res, "norms.csv")
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
        k = rows[0].index("status")
        rows[0][k] = "stability"
        for r in rows[1:]:
            r[k] = "limit_cycle" if r[1] == "joint" else "stable"
        write_csv(path, rows[0], rows[1:])
        r = run_script("paper_figures.py", res)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.check_images(res, self.STEMS)

    def test_norms_without_verdict(self):
        res = make_paper_folder(self.tmp)
        path = os.path.join(res, "norms.csv")
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
        k = rows[0].index("status")
        write_csv(path, rows[0][:k] + rows[0][k + 1:], [r[:k] + r[k + 1:] for r in rows[1:]])
        r = run_script("paper_figures.py", res)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("norms.csv: missing column 'stability' (or the older 'status')", r.stderr)
        self.assertEqual(images(res), [])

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


class RateStabilityTest(PlotTestBase):
    """study_plots.py on a rate axis with "continuous" and the stability column."""
    STEMS = ["sweep_simulator_control_rate_hz", "stability_simulator_control_rate_hz"]

    def figures_md(self, res):
        with open(os.path.join(res, "FIGURES.md"), encoding="utf-8") as f:
            return f.read()

    def test_continuous_and_classes(self):
        res = make_rate_folder(self.tmp)
        r = run_script("study_plots.py", res)
        self.assertEqual(r.returncode, 0, r.stderr)
        # "continuous" keeps the rate axis numeric: a sweep and a stability figure, no others
        self.check_images(res, self.STEMS)
        self.assertEqual(images(res), sorted(s + e for s in self.STEMS for e in (".png", ".svg")))
        text = self.figures_md(res)
        # lowest all-stable rates by construction (limit cycles count as not stable)
        self.assertIn("every run is stable: Joint-space PD 1e+04 Hz; Workspace PD 3e+03 Hz; "
                      "IDC none; Integrated (cascade) 3e+04 Hz", text)
        self.assertIn("the simulated class decides, not a divergence bound", text)
        # rho < 1 from: joint 3e4 (rho 1.02 at 1e4), workspace 3e3, idc none, integrated 3e4
        self.assertIn("ρ < 1 in every run: Joint-space PD 3e+04 Hz; Workspace PD 3e+03 Hz; "
                      "IDC none; Integrated (cascade) 3e+04 Hz", text)
        self.assertIn("disagree in 1 run: Joint-space PD at 1e+04 Hz (ρ = 1.02, stable)", text)
        self.assertIn("continuous control: every run stable", text)
        self.assertIn("continuous control in its own panel", text)
        self.check_rerun("study_plots.py", res)

    def test_without_spectral_radius(self):
        res = make_rate_folder(self.tmp, with_rho=False)
        r = run_script("study_plots.py", res)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.check_images(res, self.STEMS)
        text = self.figures_md(res)
        self.assertIn("Workspace PD 3e+03 Hz", text)
        self.assertNotIn("ρ < 1", text)

    def test_bad_stability_value(self):
        res = make_rate_folder(self.tmp)
        path = os.path.join(res, "runs.csv")
        with open(path) as f:
            text = f.read()
        with open(path, "w") as f:
            f.write(text.replace(",limit_cycle,", ",wobbly,", 1))
        r = run_script("study_plots.py", res)
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
        self.assertIn("runs.csv: line", r.stderr)
        self.assertIn("column 'stability'", r.stderr)
        self.assertIn("'wobbly'", r.stderr)
        self.assertEqual(images(res), [])

    def test_missing_metric_column(self):
        res = make_rate_folder(self.tmp)
        self.check_missing("study_plots.py", res, "runs.csv", "max_position_m")

    def test_heatmap_with_continuous(self):
        res = make_study_folder(self.tmp)  # no stability column: status decides
        path = os.path.join(res, "runs.csv")
        with open(path) as f:
            text = f.read()
        with open(path, "w") as f:
            f.write(text.replace(",100000,", ",continuous,"))
        r = run_script("study_plots.py", res)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.check_images(res, StudyPlotsTest.STEMS)
        text = self.figures_md(res)
        self.assertIn("(the simulated status decides, not a divergence bound)", text)
        # the highest numeric rate is now 1e4: joint and integrated stable from there
        self.assertIn("Joint-space PD 1e+04 Hz", text)

    def test_lowest_rate(self):
        sys.path.insert(0, PLOTS)
        try:
            import study_plots
        finally:
            sys.path.remove(PLOTS)
        table = {1: True, 2: False, 3: True, 4: None, 5: True}
        self.assertEqual(study_plots.lowest_rate(list(table), table.get), 3)
        self.assertIsNone(study_plots.lowest_rate([1, 2], {1: True, 2: False}.get))
        self.assertEqual(study_plots.lowest_rate([1, 2], {1: True, 2: True}.get), 1)


class StabilityPlotsTest(PlotTestBase):
    STEMS = ["stability_curve", "stability_map"]

    def test_figures_and_rerun(self):
        folder = make_stability_json(self.tmp)
        r = run_script("stability_plots.py", folder)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.check_images(folder, self.STEMS)
        self.assertEqual(images(folder),
                         sorted(s + e for s in self.STEMS for e in (".png", ".svg")))
        with open(os.path.join(folder, "FIGURES.md"), encoding="utf-8") as f:
            text = f.read()
        self.assertIn("<!-- begin stability_plots -->", text)
        self.assertIn("Joint-space PD 12 kHz (simulated 0.95×: limit cycle, 1.05×: stable)", text)
        self.assertIn("Integrated (cascade) 26 kHz", text)
        before = {f: read_bytes(os.path.join(folder, f)) for f in images(folder)}
        r = run_script("stability_plots.py", folder)
        self.assertEqual(r.returncode, 0, r.stderr)
        for f, data in before.items():
            self.assertEqual(read_bytes(os.path.join(folder, f)), data, f"{f} differs on re-run")

    def check_bad(self, folder, edit, message):
        path = os.path.join(folder, "stability.json")
        with open(path) as f:
            d = json.load(f)
        edit(d)
        with open(path, "w") as f:
            json.dump(d, f)
        r = run_script("stability_plots.py", folder)
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        lines = r.stderr.strip().splitlines()
        self.assertEqual(len(lines), 1, r.stderr)
        self.assertIn(f"stability.json: {message}", lines[0])
        self.assertEqual(images(folder), [])
        self.assertFalse(os.path.exists(os.path.join(folder, "FIGURES.md")))

    def test_missing_field(self):
        folder = make_stability_json(self.tmp)
        self.check_bad(folder, lambda d: d["controllers"][1]["map"]["rows"][0].pop("gain_scale"),
                       "missing field 'controllers[1].map.rows[0].gain_scale'")

    def test_missing_curve(self):
        folder = make_stability_json(self.tmp)
        self.check_bad(folder, lambda d: d["controllers"][2].pop("curve"),
                       "missing field 'controllers[2].curve'")

    def test_map_row_length(self):
        folder = make_stability_json(self.tmp)
        self.check_bad(folder,
                       lambda d: d["controllers"][0]["map"]["rows"][1]["spectral_radius"].pop(),
                       "field 'controllers[0].map.rows[1].spectral_radius': 4 values for 5 "
                       "rates_hz")

    def test_missing_file(self):
        folder = os.path.join(self.tmp, "none")
        os.makedirs(folder)
        r = run_script("stability_plots.py", folder)
        self.assertEqual(r.returncode, 2)
        self.assertIn("stability.json: file not found", r.stderr)


class RealisticTest(PlotTestBase):
    STEMS = ["realistic_helix", "realistic_poses"]

    def read_ranking(self, helix):
        with open(os.path.join(helix, "ranking.csv"), newline="") as f:
            return {r["rate_hz"]: r for r in csv.DictReader(f)}

    def test_figures_and_ranking(self):
        helix, poses = make_realistic_folders(self.tmp)
        r = run_script("stability_plots.py", "--realistic", helix, poses)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.check_images(helix, self.STEMS)
        rank = self.read_ranking(helix)
        self.assertEqual(sorted(rank), sorted(REAL_RATES))
        # helix: no ratio where the integrated run diverged, else the built-in 0.5 and 0.8
        self.assertEqual(rank["1000"]["helix_integrated_class"], "diverged")
        self.assertEqual(rank["1000"]["helix_ratio_max_position"], "")
        for rate in ("2000", "4000"):
            self.assertAlmostEqual(float(rank[rate]["helix_ratio_max_position"]), 0.5, places=6)
            self.assertAlmostEqual(float(rank[rate]["helix_ratio_max_rotation"]), 0.8, places=6)
        # poses: pose 9 left out at 1 kHz (IDC limit cycle)
        self.assertEqual(rank["1000"]["poses_both_stable"], "9")
        self.assertEqual(rank["2000"]["poses_both_stable"], "10")
        for rate, frac in (("1000", 7 / 9), ("2000", 0.7), ("4000", 0.7)):
            for q in ("position", "rotation"):
                self.assertAlmostEqual(
                    float(rank[rate][f"poses_fraction_integrated_below_idc_{q}"]), frac, places=5)
                self.assertAlmostEqual(float(rank[rate][f"poses_median_ratio_max_{q}"]), 0.5,
                                       places=6)
        with open(os.path.join(helix, "ranking.md"), encoding="utf-8") as f:
            md = f.read()
        row = "| 1 kHz | diverged / stable | – | – | 9 of 10 | 0.5 | 0.5 | 78 % | 78 % |"
        self.assertIn(row, md)
        with open(os.path.join(helix, "FIGURES.md"), encoding="utf-8") as f:
            self.assertIn("<!-- begin stability_plots_realistic -->", f.read())
        before = {f: read_bytes(os.path.join(helix, f))
                  for f in images(helix) + ["ranking.csv", "ranking.md"]}
        r = run_script("stability_plots.py", "--realistic", helix, poses)
        self.assertEqual(r.returncode, 0, r.stderr)
        for f, data in before.items():
            self.assertEqual(read_bytes(os.path.join(helix, f)), data, f"{f} differs on re-run")

    def test_helix_only(self):
        helix, _ = make_realistic_folders(self.tmp)
        r = run_script("stability_plots.py", "--realistic", helix)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.check_images(helix, ["realistic_helix"])
        self.assertNotIn("poses_total", self.read_ranking(helix)["2000"])

    def test_missing_column(self):
        helix, poses = make_realistic_folders(self.tmp)
        path = os.path.join(poses, "runs.csv")
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
        k = rows[0].index("max_rotation_deg")
        with open(path, "w", newline="") as f:
            csv.writer(f).writerows([r[:k] + r[k + 1:] for r in rows])
        r = run_script("stability_plots.py", "--realistic", helix, poses)
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        lines = r.stderr.strip().splitlines()
        self.assertEqual(len(lines), 1, r.stderr)
        self.assertIn("runs.csv: missing column 'max_rotation_deg'", lines[0])
        self.assertIn("realistic_rates_poses", lines[0])
        self.assertEqual(images(helix), [])
        for f in ("ranking.csv", "ranking.md", "FIGURES.md"):
            self.assertFalse(os.path.exists(os.path.join(helix, f)), f)


def write_workspace_slice(path, z_varies=False):
    """An x-y slice (z too if z_varies) of `cdpr workspace --metrics`: the capacity margin
    falls linearly from 100 N at the centre to 0 at |x| = 0.8, interference where y > 1.1."""
    header = ["x_m", "y_m", "z_m", "rx_rad", "ry_rad", "rz_rad", "full_rank", "wrench_closure",
              "feasible", "margin_N", "lengths_ok", "interference", "cable_cable",
              "cable_platform", "capacity_margin_N", "tension_factor", "cond_W"]
    rows = []
    for z in ((-0.1, 0.1) if z_varies else (0.0,)):
        for j in range(21):
            for i in range(11):
                x, y = -1.0 + 0.2 * i, -2.0 + 0.2 * j
                cm = 100.0 * (1.0 - abs(x) / 0.8)
                inter = 1 if y > 1.1 else 0
                rows.append([f"{x:.6f}", f"{y:.6f}", f"{z:.6f}", "0", "0", "0", 1, 1,
                             1 if cm >= 0 else 0, f"{cm:.6g}", 1, inter, 0, inter,
                             f"{cm:.6g}", "0.5", "7"])
    write_csv(path, header, rows)


class WorkspaceMapsTest(PlotTestBase):
    def test_maps_rerun_and_bad_input(self):
        csv_path = os.path.join(self.tmp, "slice.csv")
        write_workspace_slice(csv_path)
        r = run_script("workspace_maps.py", csv_path, "--title", "test")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.check_images(self.tmp, ["map_slice"])
        with open(os.path.join(self.tmp, "FIGURES.md"), encoding="utf-8") as f:
            text = f.read()
        # 11 x 21 poses; feasible where |x| <= 0.8 (9 columns); interference at y >= 1.2 (5 rows).
        self.assertIn("(189 of 231)", text)
        self.assertIn("(55 poses)", text)
        before = {f: read_bytes(os.path.join(self.tmp, f)) for f in images(self.tmp)}
        r = run_script("workspace_maps.py", csv_path, "--title", "test")
        self.assertEqual(r.returncode, 0, r.stderr)
        for f, data in before.items():
            self.assertEqual(read_bytes(os.path.join(self.tmp, f)), data, f"{f} differs")
        # A missing column, and a scan that is not a slice: exit 2, one line, no image.
        for name, z_varies, drop, needle in (
                ("nocol.csv", False, "capacity_margin_N", "missing column 'capacity_margin_N'"),
                ("cube.csv", True, None, "expected a slice with two varying coordinates")):
            out = os.path.join(self.tmp, name[:-4])
            os.makedirs(out)
            path = os.path.join(out, name)
            write_workspace_slice(path, z_varies)
            if drop:
                with open(path, newline="") as f:
                    rows = list(csv.reader(f))
                k = rows[0].index(drop)
                with open(path, "w", newline="") as f:
                    csv.writer(f).writerows([row[:k] + row[k + 1:] for row in rows])
            r = run_script("workspace_maps.py", path)
            self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
            lines = r.stderr.strip().splitlines()
            self.assertEqual(len(lines), 1, r.stderr)
            self.assertIn(name, lines[0])
            self.assertIn(needle, lines[0])
            self.assertEqual(images(out), [])


class RobotViewTest(PlotTestBase):
    """plots/robot_view.py on a shipped robot with pulleys and one without, and the pulley
    geometry of plots/robot_geometry.py against a case solved by hand."""

    def test_views(self):
        for name in ("ipanema3", "ipanema1"):
            out = os.path.join(self.tmp, name)
            r = run_script("robot_view.py", os.path.join(REPO, "studies", "robots", name + ".json"),
                           "--out", out)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.check_images(out, ["robot_view"])
            with open(os.path.join(out, "FIGURES.md"), encoding="utf-8") as f:
                md = f.read()
            self.assertIn("8 pulleys" if name == "ipanema3" else "no pulleys", md)

    def test_pulley_by_hand(self):
        sys.path.insert(0, PLOTS)
        from robot_geometry import cable_geometry
        # Anchor at 0, swivel axis z, radius 1, B = (1, 0, -2) straight below the centre (1, 0, 0):
        # free length sqrt(2^2 - 1), the radius to the exit point at beta_3 = atan2(sqrt 3, 1) =
        # pi / 3 from the downward direction, so the wrap is 3 pi / 2 - pi / 3 = 7 pi / 6.
        robot = {"cables": [{"frame_anchor_m": [0, 0, 0], "platform_anchor_m": [1, 0, -2],
                             "pulley": {"radius_m": 1.0, "axis": [0, 0, 1]}},
                            {"frame_anchor_m": [0, 0, 0], "platform_anchor_m": [1, 0, -2]}]}
        g = cable_geometry(robot)
        self.assertAlmostEqual(g[0]["wrap"], 7 * math.pi / 6, places=12)
        self.assertAlmostEqual(g[0]["L"], 7 * math.pi / 6 + math.sqrt(3), places=12)
        c = g[0]["C"]
        self.assertAlmostEqual(c[0], 1 + math.sin(math.pi / 3), places=12)
        self.assertAlmostEqual(c[2], -math.cos(math.pi / 3), places=12)
        # Without a pulley: the straight length.
        self.assertAlmostEqual(g[1]["L"], math.sqrt(5), places=12)


# Robustness studies (plots/robustness.py): three controllers whose RMS errors are built in, so
# that the best per condition and the estimator's extra error are known.
ROB_CTRL = {"idc": 3e-6, "integrated": 2e-6, "idc_eso+joint_loop": 1e-6}


def make_robustness_folder(tmp):
    root = os.path.join(tmp, "robustness")
    cols = ["run_id", "controller", "status", "stability", "rms_position_m", "max_position_m",
            "rms_rotation_deg", "min_tension_N"]

    def write(study, extra_cols, rows):
        os.makedirs(os.path.join(root, study))
        with open(os.path.join(root, study, "runs.csv"), "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(cols[:1] + extra_cols + cols[1:])
            for k, (extra, ctrl, rms, tmin) in enumerate(rows):
                w.writerow([k] + extra + [ctrl, "ok", "stable", rms, 2 * rms, 1e-4, tmin])

    rows = []
    for a in (0.1, 1.0):
        for td in ("exact", "max_margin"):
            for c, e in ROB_CTRL.items():
                rows.append((["[%g;%g;%g;%g;%g;%g]" % (a, a, a, a / 10, a / 10, a / 10), td], c,
                             e * a, (-5.0 if td == "exact" and c != "idc" else 90.0)))
    write("disturbance", ["plant.disturbance.amplitude", "controller.tension_distribution"], rows)
    write("mass_mismatch", ["controller.model.mass_scale"],
          [([s], c, e * abs(s - 1) * 100, 10.0) for s in (0.9, 1.0, 1.1)
           for c, e in ROB_CTRL.items()])
    # FK doubles IDC's error and leaves the others unchanged.
    write("noise", ["simulator.control.noise_length_m", "simulator.control.estimator"],
          [([n, est], c, e * (2 if est != "true_pose" and c == "idc" else 1), 10.0)
           for n in (0.0, 1e-6) for est in ("true_pose", "forward_kinematics")
           for c, e in ROB_CTRL.items()])
    return root


class RobustnessTest(PlotTestBase):
    def test_figures_verdicts_and_rerun(self):
        root = make_robustness_folder(self.tmp)
        r = run_script("robustness.py", root)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.check_images(root, ["ranking", "error_vs_disturbance"])
        with open(os.path.join(root, "verdicts.json"), encoding="utf-8") as f:
            v = json.load(f)
        self.assertTrue(all(b["best"] == "idc_eso+joint_loop" for b in v["best"]))
        self.assertEqual(len(v["best"]), 2 + 2 + 4)  # 2 amplitudes, 2 mismatches, 2 x 2 noise
        for b in v["best"]:
            self.assertAlmostEqual(b["ratio"], 2.0, places=9)  # integrated / best
        extra = {(e["controller"], e["noise_m"]): e["extra"] for e in v["estimator"]}
        self.assertAlmostEqual(extra[("idc", 0.0)], 1.0, places=9)
        self.assertAlmostEqual(extra[("integrated", 1e-6)], 0.0, places=9)
        t = {e["controller"]: e for e in v["tensions"]}
        self.assertEqual(t["integrated"]["exact_min_N"], -5.0)
        self.assertEqual(t["integrated"]["max_margin_min_N"], 90.0)
        self.check_rerun("robustness.py", root)

    def test_missing_column(self):
        root = make_robustness_folder(self.tmp)
        self.check_missing("robustness.py", root, os.path.join("noise", "runs.csv"),
                           "simulator.control.estimator")
        self.assertFalse(os.path.exists(os.path.join(root, "VERDICTS.md")))


if __name__ == "__main__":
    prog = unittest.main(exit=False, verbosity=2 if "-v" in sys.argv else 1)
    sys.exit(0 if prog.result.wasSuccessful() else 1)
