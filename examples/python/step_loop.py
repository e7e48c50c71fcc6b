"""A host loop that runs its own controller at 1 kHz against the simulated robot: every
step() is one control period, the host reads the measurement and sets the command.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/step_loop.py
"""
import os

import numpy as np

import cdpr

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
sim = cdpr.Simulator(cdpr.scenario({
    "robot": os.path.join(ROOT, "studies", "robots", "kntu_cdrpm.json"),
    "trajectory": {"type": "helix", "duration_s": 4.0},
    "simulator": {"control": {"mode": "sampled", "rate_hz": 1000}, "t_end_s": 4.5},
}))
robot = sim.scenario.controller_robot
# The host's law: workspace PD with mass feedforward. Gains for 1 kHz sampling: the rotation's
# damping over the inertia (Kv T / I) must stay well below 1.
Kp = np.array([2000.0] * 3 + [20.0] * 3)  # N/m, N m/rad
Kv = np.array([100.0] * 3 + [1.0] * 3)  # N s/m, N m s/rad
M = np.diag([robot.mass_kg] * 3 + list(np.diag(robot.inertia_kg_m2)))

while not sim.done:
    y, ref = sim.measurement, sim.reference
    e = cdpr.pose_error(ref.pose, y.pose)
    F = robot.gravity_wrench(y.pose.R) + M @ ref.accel + Kp * e + Kv * (ref.twist - y.twist)
    W = cdpr.inverse_kinematics(robot, y.pose).W
    t, td = cdpr.distribute_tensions("exact", W, F, robot=robot)
    sim.set_command(t)
    sim.step()

res = sim.result()
print(f"{res.status}: max position error {res.metrics['max']['position_m']:.3e} m, "
      f"max rotation error {res.metrics['max']['rotation_deg']:.3e} deg, "
      f"{sim.plant_steps} plant steps, {len(res.log['t_s'])} log rows")
print("tensions", np.round(sim.commanded_tensions, 2))
