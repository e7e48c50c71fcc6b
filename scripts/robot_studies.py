#!/usr/bin/python3
"""Writes the per-robot study specs studies/robot_<name>_helix.json and
studies/robot_<name>_poses.json from the robot files, by the rules of docs/ROBOTS.md
§Studies on every robot. The gains, the helix and the RK4 step come from `cdpr setup`
(core/src/sim/setup.cpp, the one copy of those rules); this script only adds the study parts:

- the four controllers on `cdpr setup`'s helix, at the smallest of `cdpr setup`'s steps for them
  (each 0.8 x the largest stable RK4 step of that controller's linearised loop, at most 5e-5 s);
- 50-pose sweep: the helix of studies/sensitivity_poses.json (r = h = 0.1 m, T = 2 s, the
  helix study's peak acceleration) from 50 seeded feasible poses in 0.7 x the frame box; the
  disturbance box of the feasibility test is KNTU's (20 N, 2 N m) scaled by the weight (and the
  moment by the platform half size / 0.1 m).

For the KNTU robot these rules give the paper study and studies/sensitivity_poses.json, so it
gets no spec of its own. Usage: /usr/bin/python3 scripts/robot_studies.py [--cdpr PATH] [NAME...]
(default program: build/studies/cdpr).
"""

import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CDPR = os.path.join(ROOT, "build", "studies", "cdpr")

ROBOTS = ["ipanema3", "cogiro", "acrobot", "ipanema1"]
CONTROLLERS = ["joint", "workspace", "idc", "integrated"]
# The disturbance box of the pose sampler, as a fraction of the scaled KNTU box: ACROBOT (a
# suspended 1 kg platform whose weight is all that pulls it down) has too few poses that hold the
# full box for the sampler (50 in 50 000 tries); half the box has enough.
BOX_FACTOR = {"acrobot": 0.5}
M0 = 5.0  # KNTU platform mass (docs/MODEL.md §Default robot)


def setup(robot_path, controller):
    """`cdpr setup ROBOT --controller C`: the scenario it writes."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "scenario.json")
        subprocess.run([CDPR, "setup", robot_path, "--out", out, "--controller", controller,
                        "--quiet"], check=True)
        with open(out) as f:
            return json.load(f)


def r3(x):
    return float("%.4g" % x)


def specs(name):
    path = os.path.join(ROOT, "studies", "robots", name + ".json")
    robot = json.load(open(path))
    m = robot["platform"]["mass_kg"]
    made = {c: setup(path, c) for c in CONTROLLERS}
    sc = made["integrated"]
    ctl = sc["controller"]
    kp, kv, kpj, kvj = ctl["Kpw"], ctl["Kvw"], ctl["Kpj"], ctl["Kvj"]
    h = min(made[c]["simulator"]["dt_s"] for c in CONTROLLERS)
    limiting = min(CONTROLLERS, key=lambda c: made[c]["simulator"]["dt_s"])
    traj = sc["trajectory"]
    r_h, T_h = traj["radius_m"], traj["duration_s"]
    a_min = min(robot["frame"][k] for k in ("half_length_m", "half_width_m", "half_height_m"))
    # The sweep's helix is studies/sensitivity_poses.json's on every robot: scaled like the
    # helix (r = 0.2 x the smallest half size, T = 2 s x sqrt(r / 0.1 m)) its runs would be up to
    # 2.6 times longer (IPAnema 3: 5.1 s at a 2e-5 s step), too long for the main job.
    r_p, T_p = 0.1, 2.0
    bf = BOX_FACTOR.get(name, 1.0)
    f_box = r3(bf * 20.0 * m / M0)
    m_box = r3(bf * 2.0 * (m / M0) * robot["platform"]["half_size_m"] / 0.1)
    steptext = ("RK4 step h = %g s, the smallest of `cdpr setup`'s steps for the four controllers "
                "(here the %s controller's): %s." % (h, limiting,
                                                     made[limiting]["rules"]["step"]))
    controller = {"Kpw": kp, "Kvw": kv, "Kpj": kpj, "Kvj": kvj,
                  "tension_distribution": "exact", "tension_guard": "none"}
    plant = {"cable_model": "inertial", "slack_cables": True}
    ctl_axis = {"path": "controller.type", "values": ["joint", "workspace", "idc", "integrated"]}
    rule = ("Gains (cdpr setup, docs/ROBOTS.md §Studies on every robot): %s. Here K_pw = %s, "
            "K_vw = %s, K_pj = %g N/m, K_vj = %g N s/m." % (sc["rules"]["gains"], kp, kv, kpj,
                                                           kvj))
    ratios = sc["rules"]["layout"][0].upper() + sc["rules"]["layout"][1:] + "."
    helix = {
        "name": "robot_%s_helix" % name,
        "description": "The four controllers on a helix scaled to %s: r = h = %g m (0.4 x the "
                       "smallest frame half size, %g m), T = %g s, from the home pose."
                       % (robot.get("name", name), r_h, a_min, T_h),
        "base": {"robot": "robots/%s.json" % name,
                 "controller": dict(controller, type="integrated"),
                 "trajectory": {"type": "helix", "p0_m": traj["p0_m"], "radius_m": r_h,
                                "height_m": r_h, "duration_s": T_h},
                 "plant": plant, "simulator": {"dt_s": h, "log_rate_hz": 100}},
        "axes": [ctl_axis],
        # The integrated run's time series for Figs. 4-6 only, at 100 Hz (about 1 MB).
        "logs": {"controllers": ["integrated"], "max_runs": 1},
        "claims": "paper",
        "report_notes": [
            "Helix r = h = 0.4 x the smallest frame half size (the paper helix's 0.2 m on the "
            "KNTU robot), starting at rest at the home pose p = 0, R = I, with T = 4 s x "
            "sqrt(r / 0.2 m) (the paper helix's peak acceleration) and its 0.1 rad wobble about "
            "(1,1,1)/sqrt(3); simulated to T + 0.5 s.", rule, ratios,
            "Plant with the robot file's cable inertia, controllers' model the rigid platform, "
            "continuous control, exact minimum-norm tension distribution. " + steptext]}
    poses = {
        "name": "robot_%s_poses" % name,
        "description": "The helix r = h = %g m, T = %g s started from 50 seeded poses of %s's "
                       "feasible workspace (gravity plus a +-%g N, +-%g N m box)."
                       % (r_p, T_p, robot.get("name", name), f_box, m_box),
        "base": {"robot": "robots/%s.json" % name, "controller": controller,
                 "trajectory": {"type": "helix", "radius_m": r_p, "height_m": r_p,
                                "duration_s": T_p},
                 "plant": plant, "simulator": {"dt_s": h, "log_rate_hz": 0}},
        "axes": [{"path": "trajectory.p0_m",
                  "workspace_samples": {"count": 50, "seed": 7, "extent": 0.7,
                                        "wrench_box": [f_box] * 3 + [m_box] * 3}},
                 ctl_axis],
        "report_notes": [
            "The sweep of studies/sensitivity_poses.json on this robot: its helix (r = h = 0.1 m, "
            "T = 2 s, the same peak acceleration as the scaled helix study, not scaled in size "
            "to keep the main job short); poses sampled in 0.7 x the frame box, feasible for gravity plus a disturbance box of (20 N, 2 N m) x m / 5 kg "
            "(the moment also x the platform half size / 0.1 m)" + (
                ", here x %g: the full box leaves too few feasible poses for the sampler" % bf
                if bf != 1.0 else "") + ".", rule, steptext]}
    return helix, poses


def main(args):
    global CDPR
    if args[:1] == ["--cdpr"]:
        CDPR, args = args[1], args[2:]
    for name in args or ROBOTS:
        for spec in specs(name):
            out = os.path.join(ROOT, "studies", spec["name"] + ".json")
            with open(out, "w") as f:
                json.dump(spec, f, indent=2, ensure_ascii=False)
                f.write("\n")
            print(out)


if __name__ == "__main__":
    main(sys.argv[1:])
