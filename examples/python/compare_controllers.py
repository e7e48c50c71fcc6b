"""The four controllers of the paper on its helix, as a study, and a figure of their errors.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/compare_controllers.py [OUT_DIR]
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import cdpr  # noqa: E402

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
out = sys.argv[1] if len(sys.argv) > 1 else "results/python_compare"
spec = {
    "name": "python_compare",
    "base": {
        "robot": os.path.join(ROOT, "studies", "robots", "kntu_cdrpm.json"),
        "trajectory": {"type": "helix"},
        "simulator": {"dt_s": 5e-5, "log_rate_hz": 0},
    },
    "axes": [{"path": "controller.type", "values": ["joint", "workspace", "idc", "integrated"]}],
}
runs = cdpr.study.run(spec, out=out, threads=2)["runs"]

fig, ax = plt.subplots(1, 2, figsize=(8, 3))
for a, col, unit in zip(ax, ["max_position_m", "max_rotation_deg"], ["m", "deg"]):
    a.bar(list(runs["controller"]), runs[col])
    a.set_yscale("log")
    a.set_ylabel(f"{col.split('_')[1]} error, max ({unit})")
fig.tight_layout()
fig.savefig(os.path.join(out, "compare_controllers.png"), dpi=120)
print("wrote", os.path.join(out, "compare_controllers.png"))
