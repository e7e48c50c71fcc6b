#!/usr/bin/python3
"""Writes the per-robot study specs studies/robot_<name>_helix.json and
studies/robot_<name>_poses.json from the robot files, by the rules of docs/ROBOTS.md
§Studies on every robot (the KNTU robot's settings, scaled):

- gains: the paper's, scaled so that every robot has the KNTU robot's closed-loop natural
  frequencies and damping ratios: K_pw, K_vw in translation by m / 5 kg, in rotation axis by axis
  by I_kk / 0.033 kg m^2 (the diagonal of the inertia about the platform origin G, where the
  controllers act), K_pj, K_vj by m / 5 kg;
- helix: r = h = 0.4 x the smallest frame half size (KNTU: 0.2 m), from the home pose, with
  T = 4 s x sqrt(r / 0.2 m) so that the peak acceleration is the paper helix's;
- 50-pose sweep: the helix of studies/sensitivity_poses.json (r = h = 0.1 m, T = 2 s, the
  helix study's peak acceleration) from 50 seeded feasible poses in 0.7 x the frame box; the disturbance box of
  the feasibility test is KNTU's (20 N, 2 N m) scaled by the weight (and the moment by the
  platform half size / 0.1 m).

For the KNTU robot these rules give the paper study and studies/sensitivity_poses.json, so it
gets no spec of its own. Usage: /usr/bin/python3 scripts/robot_studies.py [NAME...]
"""

import json
import math
import os
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "plots"))
from robot_geometry import cable_geometry  # noqa: E402

ROBOTS = ["ipanema3", "cogiro", "acrobot", "ipanema1"]
# The disturbance box of the pose sampler, as a fraction of the scaled KNTU box: ACROBOT (a
# suspended 1 kg platform whose weight is all that pulls it down) has too few poses that hold the
# full box for the sampler (50 in 50 000 tries); half the box has enough.
BOX_FACTOR = {"acrobot": 0.5}
M0, I0 = 5.0, 0.033  # KNTU platform (docs/MODEL.md §Default robot)
KPW, KVW, KPJ, KVJ = 1e4, 1e3, 2e5, 2e4  # the paper's gains


def inertia_about_origin(robot):
    pl = robot["platform"]
    m = pl["mass_kg"]
    inertia = pl["inertia_kg_m2"]
    Ic = (np.eye(3) * inertia if np.isscalar(inertia) else
          np.diag(inertia) if np.ndim(inertia) == 1 else np.asarray(inertia, float))
    c = np.asarray(pl.get("com_m", [0, 0, 0]), float)
    return Ic + m * (c @ c * np.eye(3) - np.outer(c, c))


def gains(robot):
    m = robot["platform"]["mass_kg"]
    IG = np.diag(inertia_about_origin(robot))
    kp = [KPW * m / M0] * 3 + [KPW * i / I0 for i in IG]
    kv = [KVW * m / M0] * 3 + [KVW * i / I0 for i in IG]
    return [float("%.6g" % k) for k in kp], [float("%.6g" % k) for k in kv], \
        float("%.6g" % (KPJ * m / M0)), float("%.6g" % (KVJ * m / M0))


def stiffness_ratios(robot, kp, kpj):
    """Eigenvalues of the joint loop's stiffness at home against K_pw: translation
    K_pj sum s s^T / K_pw,t and rotation K_r^-1/2 (K_pj sum (E x s)(E x s)^T) K_r^-1/2."""
    g = cable_geometry(robot)
    S = sum(np.outer(c["s"], c["s"]) for c in g) * kpj
    E = [np.asarray(cb["platform_anchor_m"], float) for cb in robot["cables"]]
    Rr = sum(np.outer(np.cross(e, c["s"]), np.cross(e, c["s"])) for e, c in zip(E, g)) * kpj
    t = np.linalg.eigvalsh(S) / kp[0]
    kr = np.diag(1.0 / np.sqrt(kp[3:]))
    r = np.linalg.eigvalsh(kr @ Rr @ kr)
    return t.min(), t.max(), r.min(), r.max()


def fastest_rate(robot):
    """Upper estimate of the closed loop's fastest (damping) rate, 1/s, at home with the scaled
    gains: M^-1 (K_vw + K_vj J^T J) has the eigenvalues (K_vw / m)(1 + rho_t) in translation
    and (K_vw,r / I)(1 + rho_r) in rotation, rho the joint loop's stiffness against K_pw
    (K_vj / K_pj = K_vw / K_pw = 0.1 s, and the scaled K_vw / m, K_vw,r / I are the KNTU
    robot's)."""
    kp, _, kpj, _ = gains(robot)
    _, tmax, _, rmax = stiffness_ratios(robot, kp, kpj)
    return max(KVW / M0 * (1 + tmax), KVW / I0 * (1 + rmax))


def step(robot, kntu):
    """RK4 step: the paper's 5e-5 s (just inside RK4's limit for the KNTU robot's integrated
    controller, docs/MODEL.md §Integration) times the KNTU robot's fastest rate over this
    robot's, at most 5e-5 s, rounded down to one significant digit."""
    h = 5e-5 * min(1.0, fastest_rate(kntu) / fastest_rate(robot))
    e = math.floor(math.log10(h))
    return float("%.0e" % (math.floor(h / 10 ** e) * 10 ** e))


def r3(x):
    return float("%.4g" % x)


def specs(name):
    path = os.path.join(ROOT, "studies", "robots", name + ".json")
    robot = json.load(open(path))
    half = robot["frame"]
    a_min = min(half["half_length_m"], half["half_width_m"], half["half_height_m"])
    m = robot["platform"]["mass_kg"]
    kp, kv, kpj, kvj = gains(robot)
    tmin, tmax, rmin, rmax = stiffness_ratios(robot, kp, kpj)
    kntu = json.load(open(os.path.join(ROOT, "studies", "robots", "kntu_cdrpm.json")))
    h = step(robot, kntu)
    r_h = r3(0.4 * a_min)
    T_h = r3(4.0 * math.sqrt(r_h / 0.2))
    # The sweep's helix is studies/sensitivity_poses.json's on every robot: scaled like the
    # helix (r = 0.2 x the smallest half size, T = 2 s x sqrt(r / 0.1 m)) its runs would be up to
    # 2.6 times longer (IPAnema 3: 5.1 s at a 2e-5 s step), too long for the main job.
    r_p, T_p = 0.1, 2.0
    bf = BOX_FACTOR.get(name, 1.0)
    f_box = r3(bf * 20.0 * m / M0)
    m_box = r3(bf * 2.0 * (m / M0) * robot["platform"]["half_size_m"] / 0.1)
    steptext = ("RK4 step h = %g s: the paper's 5e-5 s times the KNTU robot's fastest closed-loop "
                "rate over this robot's (%.3g vs %.3g 1/s at home, the damping of K_vw plus the "
                "joint loop's), at most 5e-5 s, rounded down (scripts/robot_studies.py)."
                % (h, fastest_rate(kntu), fastest_rate(robot)))
    controller = {"Kpw": kp, "Kvw": kv, "Kpj": kpj, "Kvj": kvj,
                  "tension_distribution": "exact", "tension_guard": "none"}
    plant = {"cable_model": "inertial", "slack_cables": True}
    ctl_axis = {"path": "controller.type", "values": ["joint", "workspace", "idc", "integrated"]}
    rule = ("Gains (scripts/robot_studies.py, docs/ROBOTS.md §Studies on every robot): the "
            "paper's, scaled to the KNTU robot's closed-loop natural frequencies and damping "
            "ratios: K_pw, K_vw by m / 5 kg in translation and by I_kk / 0.033 kg m^2 per rotation "
            "axis (inertia about G), K_pj, K_vj by m / 5 kg. Here K_pw = %s, K_vw = %s, K_pj = %g "
            "N/m, K_vj = %g N s/m." % (kp, kv, kpj, kvj))
    ratios = ("Joint loop against K_pw at home (eigenvalues): translation K_pj sum s s^T is "
              "%.3g to %.3g times K_pw, rotation K_pj sum (E x s)(E x s)^T %.3g to %.3g times "
              "K_pw (KNTU robot on the paper's path: 5.6 to 126 and 0.09 to 0.79)."
              % (tmin, tmax, rmin, rmax))
    helix = {
        "name": "robot_%s_helix" % name,
        "description": "The four controllers on a helix scaled to %s: r = h = %g m (0.4 x the "
                       "smallest frame half size, %g m), T = %g s, from the home pose."
                       % (robot.get("name", name), r_h, a_min, T_h),
        "base": {"robot": "robots/%s.json" % name,
                 "controller": dict(controller, type="integrated"),
                 "trajectory": {"type": "helix", "p0_m": [0, 0, 0], "radius_m": r_h,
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


def main(names):
    for name in names or ROBOTS:
        for spec in specs(name):
            out = os.path.join(ROOT, "studies", spec["name"] + ".json")
            with open(out, "w") as f:
                json.dump(spec, f, indent=2, ensure_ascii=False)
                f.write("\n")
            print(out)


if __name__ == "__main__":
    main(sys.argv[1:])
