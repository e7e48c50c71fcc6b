#!/usr/bin/python3
"""Cable geometry of a robot file at a pose, in numpy, for the plot and spec scripts.

`cable_geometry(robot, p, R)` returns, per cable, the frame anchor a_i, the platform anchor
B_i = p + R b_i, the exit point C_i of the cable from its pulley (a_i without a pulley), the
pulley centre M_i (None without one), the unit vector s_i from C_i toward B_i and the length
L_i = r_i beta_i + |B_i - C_i|: the construction of docs/MODEL.md §Pulleys, written again here
from the document (not from the C++ code), so that a plot of it is an independent picture.
"""

import math

import numpy as np


def _unit(v):
    return v / np.linalg.norm(v)


def cable_geometry(robot, p=np.zeros(3), R=np.eye(3)):
    out = []
    for c in robot["cables"]:
        a = np.asarray(c["frame_anchor_m"], float)
        B = p + R @ np.asarray(c["platform_anchor_m"], float)
        pulley = c.get("pulley")
        r = float(pulley.get("radius_m", 0.0)) if pulley else 0.0
        if r <= 0.0:
            s = _unit(B - a)
            out.append({"a": a, "B": B, "C": a, "M": None, "s": s, "r": 0.0,
                        "axis": None, "L": float(np.linalg.norm(B - a)), "wrap": 0.0})
            continue
        z = _unit(np.asarray(pulley.get("axis", [0, 0, 1]), float))
        d0 = B - a
        horiz = d0 - z * (z @ d0)
        xp = _unit(horiz)
        rho, h = float(xp @ d0), float(z @ d0)
        M = a + r * xp
        bx, bz = rho - r, h  # B - M in the pulley plane (along x_P, along z)
        d = math.hypot(bx, bz)
        f = math.sqrt(max(d * d - r * r, 0.0))
        ex, ez = bx / d, bz / d
        b3 = math.atan2(f, r)  # e turned toward z by beta_3 gives the radius to C
        mx = ex * math.cos(b3) - ez * math.sin(b3)
        mz = ex * math.sin(b3) + ez * math.cos(b3)
        C = M + r * (mx * xp + mz * z)
        wrap = (math.pi - math.atan2(mz, mx)) % (2 * math.pi)
        out.append({"a": a, "B": B, "C": C, "M": M, "s": _unit(B - C), "r": r, "axis": z,
                    "xp": xp, "L": r * wrap + float(np.linalg.norm(B - C)), "wrap": wrap})
    return out
