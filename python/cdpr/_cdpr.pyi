# Type stubs of the compiled extension cdpr._cdpr (python/src/*.cpp), for editors and type
# checkers. Arrays are numpy float64 unless stated; m is the robot's number of cables.
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]
ArrayLike = npt.ArrayLike

build_git_commit: str

class ConfigError(ValueError): ...
class OptionError(ConfigError): ...
class WriteError(OSError): ...

class Pose:
    p: Array  # (3,)
    R: Array  # (3, 3), world <- platform
    def __init__(self, p: ArrayLike = ..., R: Optional[ArrayLike] = None,
                 q: Optional[ArrayLike] = None) -> None: ...
    @property
    def q(self) -> Array: ...  # (4,) [w, x, y, z]

class Robot:
    name: str
    num_cables: int
    frame_anchors: Array  # (3, m)
    platform_anchors: Array  # (3, m)
    mass_kg: float
    inertia_kg_m2: Array  # (3, 3)
    com_platform_m: Array  # (3,)
    cable_density_kg_per_m: float
    t_min_N: Array  # (m,)
    t_max_N: Array  # (m,)
    length_min_m: Array
    length_max_m: Array
    gravity_m_s2: Array
    def gravity_wrench(self, R: ArrayLike = ...) -> Array: ...  # (6,)
    def to_dict(self) -> Dict[str, Any]: ...

def default_robot() -> Robot: ...
def load_robot(path: str) -> Robot: ...
def _robot_from_json(robot: Dict[str, Any], source: str) -> Robot: ...

class ControllerConfig:
    type: str
    Kpw: Array  # (6,)
    Kvw: Array  # (6,)
    Kpj: float
    Kvj: float
    tension_distribution: str
    joint_loop: bool
    coriolis_feedforward: bool
    gain_scale: float
    tension_guard: str
    def __init__(self) -> None: ...
    def validate(self) -> None: ...

class Reference:
    pose: Pose
    twist: Array  # (6,) [v; w]
    accel: Array  # (6,)
    t_s: float
    def __init__(self) -> None: ...

class Trajectory:
    duration_s: float
    def evaluate(self, t_s: float) -> Reference: ...

def _trajectory_from_json(trajectory: Dict[str, Any], source: str, base_dir: str) -> Trajectory: ...

class SimOptions:
    dt_s: float
    t_end_s: float
    sampled: bool
    rate_hz: float
    log_rate_hz: float
    progress: bool
    linear_analysis: bool

class Scenario:
    plant_robot: Robot
    controller_robot: Robot
    trajectory: Trajectory
    controller: ControllerConfig
    sim: SimOptions
    def copy(self) -> Scenario: ...

def load_scenario(path: str) -> Scenario: ...
def _scenario_from_json(scenario: Dict[str, Any], source: str, base_dir: str) -> Scenario: ...

class Kinematics:
    E: Array  # (3, m)
    l: Array  # (3, m)
    L: Array  # (m,)
    s: Array  # (3, m)
    J: Array  # (m, 6)
    exit: Array  # (3, m)
    W: Array  # (6, m)

def inverse_kinematics(robot: Robot, pose: Pose) -> Kinematics: ...
def cable_lengths(robot: Robot, pose: Pose) -> Array: ...
def pose_error(desired: Pose, actual: Pose) -> Array: ...

class FkResult:
    status: str  # "converged", "inconsistent", "no convergence", "invalid input"
    pose: Pose
    rms_residual_m: float
    iterations: int
    time_us: float

def forward_kinematics(robot: Robot, lengths: ArrayLike, guess: Pose = ..., solver: str = "lm",
                       max_iterations: int = 50,
                       residual_tolerance_m: float = 1e-7) -> FkResult: ...

class TdResult:
    status: str
    success: bool
    residual_N: float
    iterations: int
    bound_violation_N: float

def tension_methods() -> List[str]: ...
def controllers() -> List[str]: ...
def trajectory_types() -> List[str]: ...
def disturbance_types() -> List[str]: ...
def cable_models() -> List[str]: ...
def _tension_method_entries() -> List[Dict[str, Any]]: ...
def _controller_entries() -> List[Dict[str, Any]]: ...
def distribute_tensions(method: str, W: ArrayLike, F: ArrayLike, t_min: ArrayLike,
                        t_max: ArrayLike) -> Tuple[Array, TdResult]: ...
def guard_tensions(W: ArrayLike, t: ArrayLike, t_min: ArrayLike,
                   t_max: ArrayLike) -> Tuple[Array, TdResult]: ...
def tension_slack(W: ArrayLike, F: ArrayLike, t_min: ArrayLike, t_max: ArrayLike) -> float: ...

class PoseCapability:
    full_rank: bool
    wrench_closure: bool
    feasible: bool
    margin_N: float
    cables_outside_length: int

def evaluate_pose(robot: Robot, pose: Pose,
                  disturbance_half_range: ArrayLike = ...) -> PoseCapability: ...
def wrench_closure(W: ArrayLike) -> bool: ...
def scan_positions(robot: Robot, lo: ArrayLike, hi: ArrayLike, counts: Sequence[int],
                   R: ArrayLike = ..., disturbance_half_range: ArrayLike = ...) -> Dict[str, Any]: ...
def scan_orientations(robot: Robot, p: ArrayLike, max_angle_rad: float, n_per_axis: int,
                      disturbance_half_range: ArrayLike = ...) -> Dict[str, Any]: ...
def workspace_volume(robot: Robot, lo: ArrayLike, hi: ArrayLike, resolution_m: float,
                     R: ArrayLike = ..., disturbance_half_range: ArrayLike = ...,
                     interference_free: bool = False) -> Dict[str, Any]: ...
def workspace_volume_ray(robot: Robot, start: ArrayLike, R: ArrayLike = ...,
                         disturbance_half_range: ArrayLike = ..., level: int = 3,
                         step_m: float = 0.05, max_radius_m: float = 10.0,
                         tolerance_m: float = 1e-4) -> Dict[str, Any]: ...

class Measurement:
    pose: Pose
    twist: Array  # (6,)
    L: Array  # (m,)
    Ldot: Array  # (m,)
    def __init__(self) -> None: ...

class ControlOutput:
    tensions_N: Array  # (m,)
    td_tensions_N: Array  # (m,)
    wrench_request: Array  # (6,)
    td: TdResult
    flags: int

class Controller:
    """Subclass it and define compute(y, ref), returning self.finish() (or m tensions)."""
    config: ControllerConfig
    model: Robot
    output: ControlOutput
    internal_state: Array
    desired_kinematics: Kinematics
    def __init__(self, model: Robot, config: ControllerConfig) -> None: ...
    def compute(self, y: Measurement, ref: Reference) -> Any: ...
    def reset(self) -> None: ...
    def check_period(self, period_s: float) -> Optional[str]: ...
    def begin_step(self, y: Measurement, ref: Reference, uses_pose: bool) -> None: ...
    def gravity_wrench(self, y: Measurement, ref: Reference, uses_pose: bool) -> Array: ...
    def add_workspace_pd(self, y: Measurement, ref: Reference, F: ArrayLike) -> Array: ...
    def add_workspace_pd_error(self, e: ArrayLike, edot: ArrayLike, F: ArrayLike) -> Array: ...
    def add_idc_feedforward(self, y: Measurement, ref: Reference, F: ArrayLike) -> Array: ...
    def distribute(self, F: ArrayLike) -> None: ...
    def add_joint_pd(self, y: Measurement, ref: Reference) -> None: ...
    def finish(self) -> ControlOutput: ...
    def advance_clock(self, ref: Reference) -> float: ...

def _register_controller(name: str, factory: Callable[[Robot, ControllerConfig], Controller],
                         description: str = "") -> None: ...

class PlantState:
    p: Array  # (3,)
    q: Array  # (4,) [w, x, y, z]
    v: Array  # (3,)
    w: Array  # (3,)
    pose: Pose
    twist: Array  # (6,)

class Result:
    status: str  # "ok", "diverged"
    metrics: Dict[str, Any]  # as metrics.json
    log: Dict[str, npt.NDArray[Any]]  # as log.csv: float64 columns, clipped bool, flags uint32
    stability: str
    steps: int
    wall_s: float
    def report(self) -> str: ...

class Simulator:
    status: str  # "running", "finished", "diverged", "cancelled"
    done: bool
    time_s: float
    end_time_s: float
    plant_step_s: float
    control_period_s: float
    plant_steps: int
    state: PlantState
    reference: Reference
    measurement: Measurement
    commanded_tensions: Array  # (m,)
    applied_tensions: Array  # (m,)
    external_control: bool
    num_cables: int
    scenario: Scenario
    def __init__(self, scenario: Scenario) -> None: ...
    def reset(self) -> None: ...
    def step(self) -> str: ...
    def run(self) -> Result: ...
    def cancel(self) -> None: ...
    def result(self) -> Result: ...
    def set_command(self, tensions_N: ArrayLike) -> None: ...
    def use_internal_controller(self) -> None: ...

def analyse_sampled(scenario: Scenario, rate_hz: float, poses: int = 9, gain_scale: float = 1.0,
                    delay_samples: int = -1) -> Dict[str, Any]: ...
def analyse_continuous(scenario: Scenario, poses: int = 9,
                       gain_scale: float = 1.0) -> Dict[str, Any]: ...
def min_stable_rate(scenario: Scenario, poses: int = 9, rel_tol: float = 0.01,
                    rate_min_hz: float = 1.0, rate_max_hz: float = 1e6, gain_scale: float = 1.0,
                    delay_samples: int = -1) -> Dict[str, Any]: ...
def auto_gain_scale(scenario: Scenario, rate_hz: float, margin: float = 2.0,
                    poses: int = 9) -> float: ...

class DynSample:
    t_s: float
    pose: Pose
    twist: Array
    accel: Array
    tensions_N: Array
    def __init__(self) -> None: ...

class KinSample:
    t_s: float
    pose: Pose
    L_m: Array
    def __init__(self) -> None: ...

class IdResult:
    success: bool
    failure_reason: str
    message: str
    estimates: Dict[str, Tuple[float, float]]
    unidentifiable: List[str]
    condition_number: float
    reduced_chi2: float
    relative_residual: float
    num_samples: int
    residual_rms: List[float]
    bias: Array
    def robot(self) -> Robot: ...
    def to_dict(self, kind: str = "dynamics") -> Dict[str, Any]: ...

class IdentificationLog:
    dynamics: List[DynSample]
    kinematics: List[KinSample]
    excluded_slack: int
    excluded_saturated: int

def read_identification_log(path: str, num_cables: int, dynamics: bool = True,
                            kinematics: bool = False, half_window: int = 2) -> IdentificationLog: ...
def synthesize_dynamics(robot: Robot, trajectory: Trajectory, rate_hz: float,
                        cable_inertia: bool = True, cable_weight: bool = False) -> List[DynSample]: ...
def identify_dynamics(robot: Robot, samples: Sequence[DynSample], fit_com: bool = True,
                      fit_inertia: bool = True, fit_density: bool = True, fit_bias: bool = False,
                      loss: str = "none", tension_sigma_N: float = 0.0,
                      cable_inertia: bool = True, cable_weight: bool = False,
                      max_iterations: int = 100) -> IdResult: ...
def calibrate_kinematics(robot: Robot, samples: Sequence[KinSample], mode: str = "measured_poses",
                         fit_frame_anchors: bool = True, fit_platform_anchors: bool = False,
                         fit_offsets: bool = False, loss: str = "none",
                         length_sigma_m: float = 0.0, max_iterations: int = 100) -> IdResult: ...

def _run_study(path: str, label: str, out: str, threads: int, fresh: bool,
               progress: bool) -> Tuple[int, str, str, int]: ...
