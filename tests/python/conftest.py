"""Shared set-up of the Python package's tests (run by CTest as `python`, PYTHONPATH=build/python)."""

import os
import pathlib

import pytest

ROOT = pathlib.Path(os.environ.get("CDPR_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
CLI = os.environ.get("CDPR_CLI", str(ROOT / "build" / "studies" / "cdpr"))
PAPER_HELIX = ROOT / "studies" / "scenarios" / "paper_helix.json"
ROBOT = ROOT / "studies" / "robots" / "kntu_cdrpm.json"


def short_helix(controller="idc", t_end_s=0.1, **controller_fields):
    """The paper helix cut to t_end_s (a dict scenario; the robot path is absolute)."""
    return {
        "robot": str(ROBOT),
        "controller": {"type": controller, "Kpw": 1e4, "Kvw": 1e3, "Kpj": 2e5, "Kvj": 2e4,
                       **controller_fields},
        "trajectory": {"type": "helix"},
        "plant": {"cable_model": "inertial", "slack_cables": True},
        "simulator": {"dt_s": 5e-5, "log_rate_hz": 1000, "t_end_s": t_end_s},
    }


@pytest.fixture
def cli():
    if not os.path.exists(CLI):
        pytest.skip(f"the command-line tool {CLI} is not built")
    return CLI
