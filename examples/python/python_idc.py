"""The built-in inverse dynamics controller (core/src/control/controllers/idc.cpp) written in
Python from the base class's building blocks: registered as "python_idc", it gives results
bit-identical to "idc" (tests/python/test_controller.py; bench/bench_python.cpp times it).

    import cdpr, python_idc
    cdpr.register_controller("python_idc", python_idc.PythonIdc)
"""
import cdpr


class PythonIdc(cdpr.Controller):
    """t = TD(K_pw e + K_vw edot + M^ xddot_d + G^), plus the joint PD with joint_loop."""

    def compute(self, y, ref):
        self.begin_step(y, ref, True)
        F = self.gravity_wrench(y, ref, True)
        F = self.add_workspace_pd(y, ref, F)
        F = self.add_idc_feedforward(y, ref, F)
        self.distribute(F)
        if self.config.joint_loop:
            self.add_joint_pd(y, ref)
        return self.finish()
