"""The Simulator from Python against `cdpr simulate`, stepping, and the numpy layout."""

import json
import subprocess

import numpy as np
import pytest

import cdpr
from conftest import PAPER_HELIX, short_helix

# Keys of metrics.json that are not results of the run.
NOT_RESULTS = {"wall_s", "scenario", "controller"}


def results_of(metrics):
    return {k: v for k, v in metrics.items() if k not in NOT_RESULTS}


def test_paper_helix_metrics_bit_identical_to_cli(cli, tmp_path):
    subprocess.run([cli, "simulate", str(PAPER_HELIX), "--out", str(tmp_path), "--no-log",
                    "--quiet"], check=True, capture_output=True)
    with open(tmp_path / "metrics.json") as f:
        expected = json.load(f)
    sc = cdpr.load_scenario(str(PAPER_HELIX))
    sc.sim.log_rate_hz = 0  # as --no-log
    res = cdpr.Simulator(sc).run()
    assert res.status == "ok"
    # json round trips doubles exactly, so == is bit for bit.
    assert results_of(res.metrics) == results_of(expected)


def test_log_columns_as_in_log_csv(cli, tmp_path):
    sc_dict = short_helix("integrated", t_end_s=0.05)
    path = tmp_path / "sc.json"
    path.write_text(json.dumps(sc_dict))
    subprocess.run([cli, "simulate", str(path), "--out", str(tmp_path), "--quiet"], check=True,
                   capture_output=True)
    with open(tmp_path / "log.csv") as f:
        header = f.readline().strip().split(",")
    csv = np.loadtxt(tmp_path / "log.csv", delimiter=",", skiprows=1)
    log = cdpr.simulate(sc_dict).log
    assert list(log) == header
    n = csv.shape[0]
    for k, name in enumerate(header):
        col = log[name]
        assert col.shape == (n,)
        # The CSV has 10 significant digits.
        np.testing.assert_allclose(col.astype(float), csv[:, k], rtol=1e-9, atol=1e-12)
    assert log["t_s"].dtype == np.float64
    assert log["clipped"].dtype == np.bool_
    assert log["flags"].dtype == np.uint32


def test_step_loop_matches_run():
    sc = cdpr.scenario(short_helix("integrated", t_end_s=0.02))
    a = cdpr.Simulator(sc)
    while a.step() == "running":
        pass
    assert a.status == "finished" and a.done
    b = cdpr.Simulator(sc).run()
    assert results_of(a.result().metrics) == results_of(b.metrics)


def test_state_reference_measurement_and_tensions():
    sc = cdpr.scenario(short_helix("integrated", t_end_s=0.01))
    sim = cdpr.Simulator(sc)
    m = sim.num_cables
    sim.step()
    s = sim.state
    assert s.p.shape == (3,) and s.q.shape == (4,) and s.twist.shape == (6,)
    assert s.p.dtype == np.float64
    ref = sim.reference
    assert ref.pose.R.shape == (3, 3) and ref.accel.shape == (6,)
    y = sim.measurement
    assert y.L.shape == (m,) and y.Ldot.shape == (m,)
    assert np.all(sim.commanded_tensions > 0)
    assert sim.applied_tensions.shape == (m,)
    assert sim.time_s == pytest.approx(sim.plant_step_s)


def test_set_command_holds_host_tensions():
    sc = cdpr.scenario(short_helix("integrated", t_end_s=0.01))
    sim = cdpr.Simulator(sc)
    sim.step()
    t = sim.commanded_tensions.copy()
    sim.set_command(t)
    assert sim.external_control
    sim.step()
    np.testing.assert_array_equal(sim.commanded_tensions, t)
    with pytest.raises(ValueError, match="8"):
        sim.set_command(np.ones(3))
    with pytest.raises(ValueError):
        sim.set_command(np.full(8, np.nan))


def test_numpy_shapes_of_kinematics_and_tensions():
    robot = cdpr.load_robot(str(PAPER_HELIX.parent.parent / "robots" / "kntu_cdrpm.json"))
    pose = cdpr.Pose([0.0, 0.0, -0.1])
    kin = cdpr.inverse_kinematics(robot, pose)
    assert kin.L.shape == (8,) and kin.J.shape == (8, 6) and kin.W.shape == (6, 8)
    assert kin.L.dtype == np.float64
    np.testing.assert_array_equal(kin.L, cdpr.cable_lengths(robot, pose))
    fk = cdpr.forward_kinematics(robot, kin.L, cdpr.Pose([0.01, 0.0, -0.09]))
    assert fk.status == "converged"
    np.testing.assert_allclose(fk.pose.p, pose.p, atol=1e-9)
    F = robot.gravity_wrench()
    methods = cdpr.tension_methods()
    assert "exact" in methods
    for method in methods:
        t, r = cdpr.distribute_tensions(method, kin.W, F, robot=robot)
        assert t.shape == (8,) and t.dtype == np.float64, method
        assert r.residual_N < 1e-6 or not r.success, method
    cap = cdpr.evaluate_pose(robot, pose)
    assert cap.feasible and cap.margin_N > 0
    vol = cdpr.workspace_volume(robot, [-0.3, -0.3, -0.3], [0.3, 0.3, 0.1], 0.1)
    assert 0 < vol["volume_m3"] <= 0.6 * 0.6 * 0.4
    scan = cdpr.scan_positions(robot, [-0.2, -0.2, -0.2], [0.2, 0.2, 0.0], [3, 3, 2])
    assert scan["position_m"].shape == (18, 3) and scan["feasible"].dtype == np.bool_


def test_stability_and_identification_run():
    sc = cdpr.scenario(short_helix("integrated", t_end_s=0.5))
    a = cdpr.analyse_sampled(sc, 20000.0, poses=2)
    assert a["spectral_radius"] > 0
    robot = sc.plant_robot
    samples = cdpr.ident.synthesize_dynamics(robot, sc.trajectory, 50.0)
    # The helix's small wobble leaves the inertia undetermined (IdResult says so): fit the rest.
    r = cdpr.ident.identify_dynamics(robot, samples, fit_inertia=False)
    assert r.success, r.failure_reason
    assert r.estimates["mass_kg"][0] == pytest.approx(robot.mass_kg, rel=1e-6)


def test_kinematic_calibration_from_python_samples():
    robot = cdpr.default_robot()
    rng = np.random.default_rng(1)
    samples = []
    for k in range(30):
        s = cdpr.ident.KinSample()
        s.t_s = float(k)
        s.pose = cdpr.Pose(rng.uniform(-0.15, 0.15, 3) + [0, 0, -0.1])
        s.L_m = cdpr.cable_lengths(robot, s.pose)
        samples.append(s)
    r = cdpr.ident.calibrate_kinematics(robot, samples)
    assert r.success, r.failure_reason
    assert r.estimates["a1_x_m"][0] == pytest.approx(robot.frame_anchors[0, 0], abs=1e-9)
    assert r.to_dict("kinematics")["success"] is True
