"""Cable-driven parallel robots: robots, scenarios, kinematics, tension distribution, workspace,
the closed-loop Simulator, studies, stability and identification (the C++ library `cdpr`).

Every vector and matrix is a numpy float64 array. Bad input raises :class:`ConfigError` (a
``ValueError``) with the message the command-line tool prints.

    import cdpr
    sc = cdpr.load_scenario("studies/scenarios/paper_helix.json")
    res = cdpr.Simulator(sc).run()
    res.metrics["max"]["position_m"], res.log["ex_m"]
"""

import os as _os

from . import _cdpr
from ._cdpr import (  # noqa: F401  (the public API)
    ConfigError,
    OptionError,
    WriteError,
    Pose,
    Robot,
    ControllerConfig,
    Reference,
    Trajectory,
    SimOptions,
    Scenario,
    Kinematics,
    FkResult,
    TdResult,
    PoseCapability,
    Measurement,
    ControlOutput,
    Controller,
    PlantState,
    Result,
    Simulator,
    default_robot,
    load_robot,
    load_scenario,
    inverse_kinematics,
    cable_lengths,
    pose_error,
    forward_kinematics,
    tension_methods,
    controllers,
    trajectory_types,
    disturbance_types,
    cable_models,
    guard_tensions,
    evaluate_pose,
    wrench_closure,
    scan_positions,
    scan_orientations,
    workspace_volume,
    workspace_volume_ray,
    analyse_sampled,
    analyse_continuous,
    min_stable_rate,
    auto_gain_scale,
)
from . import ident, study  # noqa: F401,E402

__all__ = [n for n in dir() if not n.startswith("_")]
build_git_commit = _cdpr.build_git_commit


def robot(source, *, name="<dict>"):
    """A Robot from a robot file's path or from a dict of the same schema (robot_from_json)."""
    if isinstance(source, Robot):
        return source
    if isinstance(source, (str, _os.PathLike)):
        return load_robot(_os.fspath(source))
    if isinstance(source, dict):
        return _cdpr._robot_from_json(source, name)
    raise TypeError(f"robot: expected a path, a dict or a cdpr.Robot, got {type(source).__name__}")


def scenario(source, *, base_dir=".", name="<dict>"):
    """A Scenario from a scenario file's path or from a dict of the same schema; a dict's
    relative paths (its "robot", a csv trajectory) resolve against base_dir."""
    if isinstance(source, Scenario):
        return source
    if isinstance(source, (str, _os.PathLike)):
        return load_scenario(_os.fspath(source))
    if isinstance(source, dict):
        return _cdpr._scenario_from_json(source, name, _os.fspath(base_dir))
    raise TypeError(
        f"scenario: expected a path, a dict or a cdpr.Scenario, got {type(source).__name__}")


def trajectory(source, *, base_dir=".", name="<dict>"):
    """A Trajectory from a dict ({"type": "helix", ...}; see cdpr.trajectory_types())."""
    if not isinstance(source, dict):
        raise TypeError(f"trajectory: expected a dict, got {type(source).__name__}")
    return _cdpr._trajectory_from_json(source, name, _os.fspath(base_dir))


def simulate(source, **kwargs):
    """Runs a scenario (path, dict or Scenario) to the end; returns the Result."""
    return Simulator(scenario(source, **kwargs)).run()


def tension_method_info():
    """Each tension method's name, description and whether it is real-time (allocation-free)."""
    return _cdpr._tension_method_entries()


def controller_info():
    """Each registered controller's name and description."""
    return _cdpr._controller_entries()


def distribute_tensions(method, W, F, t_min=None, t_max=None, *, robot=None):
    """Tensions t with W t = F within the bounds by the named method (see tension_methods()).
    The bounds are arrays, numbers (the same for every cable) or, with robot=, its own.
    Returns (t, TdResult)."""
    import numpy as np

    W = np.asarray(W, dtype=float)
    m = W.shape[1] if W.ndim == 2 else 0
    if robot is not None:
        t_min = robot.t_min_N if t_min is None else t_min
        t_max = robot.t_max_N if t_max is None else t_max
    if t_min is None or t_max is None:
        raise ValueError("distribute_tensions: expected t_min and t_max, or robot=")
    lo = np.broadcast_to(np.asarray(t_min, dtype=float), (m,)).copy()
    hi = np.broadcast_to(np.asarray(t_max, dtype=float), (m,)).copy()
    return _cdpr.distribute_tensions(method, W, np.asarray(F, dtype=float), lo, hi)


def tension_slack(W, F, t_min, t_max):
    """Largest s such that W t = F has a solution with t_min + s <= t <= t_max - s (N)."""
    import numpy as np

    W = np.asarray(W, dtype=float)
    m = W.shape[1] if W.ndim == 2 else 0
    lo = np.broadcast_to(np.asarray(t_min, dtype=float), (m,)).copy()
    hi = np.broadcast_to(np.asarray(t_max, dtype=float), (m,)).copy()
    return _cdpr.tension_slack(W, np.asarray(F, dtype=float), lo, hi)


def register_controller(name, factory, description=""):
    """Registers a controller written in Python under `name`, for scenarios and studies
    ("controller": {"type": name}). factory(model, config) returns an instance of a
    cdpr.Controller subclass built on that model and config (usually the subclass itself).
    Registering a name again replaces its factory; a built-in name is refused."""
    if not callable(factory):
        raise TypeError("register_controller: expected a callable factory(model, config)")
    _cdpr._register_controller(name, factory, description)
