"""Errors are Python exceptions with the command-line tool's messages."""

import json
import subprocess

import numpy as np
import pytest

import cdpr
from conftest import ROBOT, short_helix


def test_config_error_is_value_error():
    assert issubclass(cdpr.ConfigError, ValueError)
    assert issubclass(cdpr.OptionError, cdpr.ConfigError)
    assert issubclass(cdpr.WriteError, OSError)


def test_dict_and_file_give_the_cli_message(cli, tmp_path):
    bad = short_helix("idc")
    bad["simulator"]["dt_s"] = -1
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(bad))
    p = subprocess.run([cli, "simulate", str(path), "--out", str(tmp_path / "o"), "--quiet"],
                       capture_output=True, text=True)
    assert p.returncode == 1
    cli_message = p.stderr.strip().removeprefix("cdpr: error: ")
    with pytest.raises(cdpr.ConfigError) as from_file:
        cdpr.load_scenario(str(path))
    assert str(from_file.value) == cli_message
    with pytest.raises(cdpr.ConfigError) as from_dict:
        cdpr.scenario(bad, name=str(path))
    assert str(from_dict.value) == cli_message
    assert "dt_s" in cli_message


def test_unknown_names_list_the_choices():
    with pytest.raises(cdpr.ConfigError, match='expected one of .*"exact"'):
        cdpr.distribute_tensions("nope", np.zeros((6, 8)), np.zeros(6), 10, 500)
    sc = short_helix("no_such_controller")
    with pytest.raises(cdpr.ConfigError, match="no_such_controller"):
        cdpr.scenario(sc)


def test_bad_robot_dict():
    with open(ROBOT) as f:
        robot = json.load(f)
    cdpr.robot(robot)  # valid
    robot["mass_kg"] = -1
    with pytest.raises(cdpr.ConfigError, match="mass_kg"):
        cdpr.robot(robot, name="mine.json")


def test_shapes_and_types_are_checked():
    robot = cdpr.default_robot()
    with pytest.raises(ValueError, match="6 x m"):
        cdpr.distribute_tensions("exact", np.zeros((5, 8)), np.zeros(6), robot=robot)
    with pytest.raises(ValueError, match="1 to 12"):
        cdpr.forward_kinematics(robot, np.ones(20))
    with pytest.raises(cdpr.ConfigError, match="<dict>: expected .* finite"):
        cdpr.scenario({"robot": str(ROBOT), "simulator": {"dt_s": float("nan")}})
    with pytest.raises(TypeError):
        cdpr.scenario(42)
    with pytest.raises(ValueError, match="unit quaternion"):
        cdpr.Pose(q=[2.0, 0, 0, 0])


def test_study_spec_errors_name_the_dict(tmp_path):
    with pytest.raises(cdpr.ConfigError, match="<dict>"):
        cdpr.study.run({"name": "x", "base": short_helix("idc"), "axes": [{"path": "a"}]},
                       out=str(tmp_path / "o"))
