#!/usr/bin/env python3
"""Writes the seed corpus tests/fuzz/corpus/<name>/ from the repository's own valid files plus a
few edge cases. Rerun after a schema change: python3 tests/fuzz/make_corpus.py

The harnesses (tests/fuzz/fuzz_targets.cpp) place scenario inputs in scenarios/ of their work
directory next to robots/kntu_cdrpm.json, trajectory.csv and estimates.json, and study specs at
its top, so the relative paths below resolve there."""
import json
import math
import pathlib
import shutil

ROOT = pathlib.Path(__file__).resolve().parents[2]
OUT = ROOT / "tests" / "fuzz" / "corpus"


def write(name, file, text):
    d = OUT / name
    d.mkdir(parents=True, exist_ok=True)
    (d / file).write_text(text)


def main():
    if OUT.exists():
        shutil.rmtree(OUT)
    robot_text = (ROOT / "studies/robots/kntu_cdrpm.json").read_text()
    robot = json.loads(robot_text)

    # Robots: the datasheet robot, the as-built one, and edge cases.
    write("robot", "kntu_cdrpm.json", robot_text)
    write("robot", "true_robot.json", (ROOT / "results/identification/true_robot.json").read_text())
    write("robot", "empty.json", "")
    write("robot", "object.json", "{}")
    r = json.loads(robot_text)
    r["cables"] = r["cables"][:6]
    write("robot", "six_cables.json", json.dumps(r))
    r = json.loads(robot_text)
    r["platform"]["inertia_kg_m2"] = [[1e308, 0, 0], [0, 1e-308, 0], [0, 0, -0.0]]
    write("robot", "extreme_inertia.json", json.dumps(r))
    r = json.loads(robot_text)
    r["cables"][3]["frame_anchor_m"] = r["cables"][2]["frame_anchor_m"]
    r["tension_N"] = {"min": 500, "max": 10}
    write("robot", "degenerate.json", json.dumps(r))
    write("robot", "truncated.json", robot_text[: len(robot_text) // 2])
    # Shared platform anchors, and per-cable tension, length and diameter fields.
    write("robot", "ipanema1.json", (ROOT / "studies/robots/ipanema1.json").read_text())
    r = json.loads(robot_text)
    r["length_m"] = {"min": 0.5, "max": 4.0}
    r["cable_diameter_m"] = 0.003
    r["cables"][1].update({"tension_N": {"min": 20, "max": 300}, "diameter_m": 0.004})
    r["cables"][6].update({"tension_N": {"max": 250}, "length_m": {"min": 1.0}})
    write("robot", "per_cable_limits.json", json.dumps(r))

    # Scenarios (from scenarios/ of the work directory).
    sc = json.loads((ROOT / "studies/scenarios/paper_helix.json").read_text())
    write("scenario", "paper_helix.json", json.dumps(sc, indent=1))
    s = dict(sc, robot=robot)
    s["controller"] = {"type": "idc", "Kpw": 1e4, "Kvw": 1e3, "gain_scale": "auto",
                       "model": {"mass_scale": 0.8, "anchor_error_m": 0.003, "anchor_seed": 7}}
    s["plant"] = {"cable_model": "inertial_with_weight", "slack_cables": False,
                  "disturbance": {"type": "random", "amplitude": [1, 1, 1, 0.1, 0.1, 0.1],
                                  "bandwidth_hz": 5, "seed": 3}}
    s["simulator"] = {"dt_s": 1e-4, "t_end_s": 1.0,
                      "control": {"rate_hz": 1000, "delay_samples": 1, "noise_length_m": 1e-6,
                                  "encoder_resolution_m": 1e-6, "seed": 2},
                      "initial_offset": {"position_m": [0.001, 0, 0], "rotation_rad": [0, 0, 0.01]},
                      "divergence": {"position_m": 0.05, "rotation_rad": 0.5}, "log_rate_hz": 100}
    write("scenario", "inline_robot_idc.json", json.dumps(s, indent=1))
    write("scenario", "csv_path.json", json.dumps(
        {"robot": "../robots/kntu_cdrpm.json",
         "controller": {"type": "joint", "Kpj": 2e5, "Kvj": 2e4, "model": {"identified": "../estimates.json"}},
         "trajectory": {"type": "csv", "path": "../trajectory.csv"},
         "plant": {"cable_model": "massless", "disturbance": {"type": "sine", "amplitude": 2, "frequency_hz": 1}},
         "simulator": {"control": {"mode": "sampled", "rate_hz": 500}}}, indent=1))
    write("scenario", "point_to_point.json", json.dumps(
        {"robot": "../robots/kntu_cdrpm.json",
         "controller": {"type": "workspace", "tension_distribution": "exact", "tension_guard": "null_space_shift"},
         "trajectory": {"type": "point_to_point", "duration_s": 2},
         "plant": {"disturbance": {"type": "step", "amplitude": 1, "start_s": 0.5}}}, indent=1))
    write("scenario", "hold.json", '{"robot": "../robots/kntu_cdrpm.json", "trajectory": {"type": "hold"}}')
    write("scenario", "no_robot.json", '{"trajectory": {"type": "helix", "radius_m": -1}}')

    # Study specs (at the top of the work directory).
    for f in ("paper.json", "sensitivity_rate.json", "sensitivity_poses.json"):
        spec = json.loads((ROOT / "studies" / f).read_text())
        spec.pop("report_notes", None)
        spec.pop("description", None)
        write("study_spec", f, json.dumps(spec, indent=1))
    write("study_spec", "zip_linspace.json", json.dumps(
        {"name": "z", "base": {"robot": "robots/kntu_cdrpm.json", "trajectory": {"type": "helix"}},
         "axes": [{"zip": [{"path": "trajectory.radius_m", "linspace": [0.05, 0.2, 3]},
                           {"path": "controller.model.anchor_seed", "linspace": [1, 3, 3]}]},
                  {"path": "simulator.dt_s", "logspace": [-5, -4, 2]},
                  {"path": "plant.disturbance", "values": [{"delete": True}, {"type": "constant", "amplitude": 1}]}],
         "logs": {"controllers": ["idc"], "max_runs": 2}}, indent=1))
    write("study_spec", "workspace_samples.json", json.dumps(
        {"name": "w", "base": {"robot": "robots/kntu_cdrpm.json"},
         "axes": [{"path": "trajectory", "workspace_samples": {"count": 3, "seed": 2, "extent": 0.5,
                                                               "wrench_box": [1, 1, 1, 0, 0, 0]}}]}, indent=1))
    write("study_spec", "empty_axis.json", '{"base": {"robot": "robots/kntu_cdrpm.json"}, "axes": [{"path": "a", "values": []}]}')

    # Trajectory CSVs: sampled helix-like paths with and without derivative columns.
    def rows(n, dt, vel, acc):
        head = ["t", "x", "y", "z", "qw", "qx", "qy", "qz"]
        if vel: head += ["vx", "vy", "vz", "wx", "wy", "wz"]
        if acc: head += ["ax", "ay", "az", "alphax", "alphay", "alphaz"]
        out = [",".join(head)]
        for i in range(n):
            t = i * dt
            a = 0.1 * math.sin(t)  # rotation angle about z
            row = [t, 0.2 * math.cos(t) - 0.2, 0.2 * math.sin(t), -0.1 + 0.01 * t,
                   math.cos(a / 2), 0, 0, math.sin(a / 2)]
            if vel: row += [-0.2 * math.sin(t), 0.2 * math.cos(t), 0.01, 0, 0, 0.1 * math.cos(t)]
            if acc: row += [-0.2 * math.cos(t), -0.2 * math.sin(t), 0, 0, 0, -0.1 * math.sin(t)]
            out.append(",".join(repr(float(v)) for v in row))
        return "\n".join(out) + "\n"
    write("trajectory_csv", "pose_only.csv", rows(8, 0.25, False, False))
    write("trajectory_csv", "with_twist.csv", rows(6, 0.2, True, False))
    write("trajectory_csv", "with_twist_accel.csv", "# comment line\n" + rows(5, 0.3, True, True) + "\n")
    write("trajectory_csv", "two_rows_crlf.csv", rows(2, 1.0, False, False).replace("\n", "\r\n"))
    write("trajectory_csv", "flipped_quaternion.csv",
          "t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n1,0,0,0,-1,0,0,0\n2,0,0,0,1,0,0,0\n")
    write("trajectory_csv", "bad_time.csv", "t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n0,0,0,0,1,0,0,0\n")

    # Identification logs: the head of a simulator log (poses, lengths, commanded and applied
    # tensions) and reduced variants.
    log = (ROOT / "results/paper/logs/run_0.csv").read_text().splitlines()
    write("ident_log", "sim_log_head.csv", "\n".join(log[:12]) + "\n")
    head = log[0].split(",")
    keep = [i for i, c in enumerate(head) if not c.startswith("ta") and c != "clipped"]
    write("ident_log", "commands_only.csv",
          "\n".join(",".join(r.split(",")[i] for i in keep) for r in log[:9]) + "\n")
    keep = [i for i, c in enumerate(head) if c in ("t_s", "x_m", "y_m", "z_m", "qw", "qx", "qy", "qz")
            or (c.startswith("L") and c.endswith("_m"))]
    write("ident_log", "lengths_only.csv",
          "#lengths\n" + "\n".join(",".join(r.split(",")[i] for i in keep) for r in log[:7]) + "\n")
    write("ident_log", "header_only.csv", log[0] + "\n")
    write("ident_log", "short_row.csv", log[0] + "\n" + log[1][: len(log[1]) // 2] + "\n")


if __name__ == "__main__":
    main()
