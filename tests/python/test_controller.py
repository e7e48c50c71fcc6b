"""A controller written in Python: the built-in IDC composed from the base class's building
blocks gives bit-identical results, in a Simulator and in a study."""

import sys

import numpy as np
import pytest

import cdpr
from conftest import ROOT, short_helix

sys.path.insert(0, str(ROOT / "examples" / "python"))
from python_idc import PythonIdc  # noqa: E402

cdpr.register_controller("py_idc", PythonIdc, "IDC in Python (test)")


def run(controller, **fields):
    sc = cdpr.scenario(short_helix(controller, t_end_s=0.1, **fields))
    return cdpr.Simulator(sc).run()


def same_results(a, b):
    ma = {k: v for k, v in a.metrics.items() if k != "wall_s"}
    mb = {k: v for k, v in b.metrics.items() if k != "wall_s"}
    assert ma == mb
    for name, col in a.log.items():
        np.testing.assert_array_equal(col, b.log[name], err_msg=name)


def test_registered_by_name():
    assert "py_idc" in cdpr.controllers()
    assert any(e["name"] == "py_idc" for e in cdpr.controller_info())


@pytest.mark.parametrize("fields", [{}, {"joint_loop": True}])
def test_python_idc_bit_identical_to_builtin(fields):
    same_results(run("py_idc", **fields), run("idc", **fields))


def test_python_idc_in_a_study(tmp_path):
    spec = {
        "name": "py_idc_study",
        "base": short_helix("idc", t_end_s=0.05),
        "axes": [{"path": "controller.type", "values": ["idc", "py_idc"]}],
    }
    tables = cdpr.study.run(spec, out=str(tmp_path / "out"), threads=2)
    runs = tables["runs"]
    assert list(runs["controller.type"]) == ["idc", "py_idc"]
    for col in ("rms_position_m", "max_position_m", "max_rotation_deg"):
        if col in runs:
            assert runs[col][0] == runs[col][1], col


def test_tensions_only_controller_and_state():
    class Hold(cdpr.Controller):
        def __init__(self, model, config):
            super().__init__(model, config)
            self.calls = 0

        def compute(self, y, ref):
            self.calls += 1
            return np.asarray(self.model.gravity_wrench()[2] / 8 * np.ones(8))

        def reset(self):
            super().reset()
            self.calls = 0

    made = []

    def factory(model, config):
        made.append(Hold(model, config))
        return made[-1]

    cdpr.register_controller("py_hold", factory)
    sc = cdpr.scenario(short_helix("py_hold", t_end_s=0.002))
    res = cdpr.Simulator(sc).run()
    assert res.status in ("ok", "diverged")
    assert made and made[-1].calls > 0


def test_factory_errors():
    cdpr.register_controller("py_bad", lambda model, config: 42)
    with pytest.raises(cdpr.ConfigError, match="cdpr.Controller subclass"):
        cdpr.Simulator(cdpr.scenario(short_helix("py_bad")))
    with pytest.raises(cdpr.ConfigError, match="built-in"):
        cdpr.register_controller("idc", PythonIdc)


def test_python_exception_in_compute_propagates():
    class Broken(cdpr.Controller):
        def compute(self, y, ref):
            raise ZeroDivisionError("broken law")

    cdpr.register_controller("py_broken", Broken)
    with pytest.raises(ZeroDivisionError, match="broken law"):
        cdpr.Simulator(cdpr.scenario(short_helix("py_broken"))).run()


def test_check_period_refuses_a_slow_rate():
    class SlowOnly(PythonIdc):
        def check_period(self, period_s):
            return None if period_s < 1e-3 else f"period {period_s} s: expected < 1 ms"

    cdpr.register_controller("py_slow_only", SlowOnly)
    cdpr.Simulator(cdpr.scenario(short_helix("py_slow_only")))  # continuous: fine
    sampled = short_helix("py_slow_only")
    sampled["simulator"]["control"] = {"mode": "sampled", "rate_hz": 100}
    with pytest.raises(cdpr.ConfigError, match="expected < 1 ms"):
        cdpr.Simulator(cdpr.scenario(sampled))
