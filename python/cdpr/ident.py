"""Identification: dynamic parameter fits and kinematic calibration (Ceres), synthetic samples
and the log reader. See core/include/cdpr/ident/identification.hpp for the models and the
honest-status rules (IdResult.success, failure_reason)."""

from ._cdpr import (  # noqa: F401
    DynSample,
    KinSample,
    IdResult,
    IdentificationLog,
    read_identification_log,
    synthesize_dynamics,
    identify_dynamics,
    calibrate_kinematics,
)
