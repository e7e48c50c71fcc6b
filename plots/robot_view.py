#!/usr/bin/python3
"""3-D view of a robot at its home pose (p = 0, R = I).

Usage:
    /usr/bin/python3 plots/robot_view.py ROBOT.json --out DIR

Writes DIR/robot_view.png and .svg and the section "robot_view" of DIR/FIGURES.md: the frame
anchors (filled triangles) and the box they span, the cables from their exit points to the
platform anchors (one colour per cable), the platform as the box its anchors span (a robot file
need not put its anchors on the platform cube) and its origin G, and, where the robot file has
pulleys, each pulley's circle in its swivelled plane, with a second panel zoomed on the pulley of
cable 1 (a pulley of 0.1 m is invisible on a 17 m frame).

Reads: the robot JSON (frame half sizes, cables[i].frame_anchor_m, platform_anchor_m and the
optional pulley {radius_m, axis}); the exit points follow docs/MODEL.md §Pulleys
(plots/robot_geometry.py).
"""

import argparse
import itertools
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common as C  # noqa: E402
from robot_geometry import cable_geometry  # noqa: E402

plt = C.plt


def _box_edges(lo, hi):
    corners = [np.array([x, y, z]) for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
               for z in (lo[2], hi[2])]
    for i, j in itertools.combinations(range(8), 2):
        if np.count_nonzero(corners[i] != corners[j]) == 1:
            yield corners[i], corners[j]


def _circle(g, n=60):
    u = np.linspace(0, 2 * math.pi, n)
    return np.array([g["M"] + g["r"] * (math.cos(t) * g["xp"] + math.sin(t) * g["axis"])
                     for t in u])


def _draw(ax, robot, geo, zoom=None):
    a = np.array([g["a"] for g in geo])
    B = np.array([g["B"] for g in geo])
    for p, q in _box_edges(a.min(axis=0), a.max(axis=0)):
        ax.plot(*zip(p, q), color="0.7", lw=0.6, ls="--")
    for p, q in _box_edges(B.min(axis=0), B.max(axis=0)):
        ax.plot(*zip(p, q), color="0.25", lw=0.9)
    for i, g in enumerate(geo):
        st = C.series_style(i)
        ax.plot(*zip(g["C"], g["B"]), color=st["color"], lw=1.0, ls=st["linestyle"],
                label=f"cable {i + 1}")
        if g["M"] is not None:
            ax.plot(*_circle(g).T, color=st["color"], lw=1.2)
            ax.scatter(*g["C"], color=st["color"], marker="o", s=10)
    ax.scatter(*a.T, marker="^", color="k", s=18, label="frame anchors")
    ax.scatter(*B.T, marker="s", color="0.3", s=10, label="platform anchors")
    ax.scatter(0, 0, 0, marker="+", color="r", s=40, label="G (p = 0)")
    if zoom is not None:
        c, w = zoom
        ax.set_xlim(c[0] - w, c[0] + w)
        ax.set_ylim(c[1] - w, c[1] + w)
        ax.set_zlim(c[2] - w, c[2] + w)
    else:
        lo, hi = np.minimum(a.min(axis=0), B.min(axis=0)), np.maximum(a.max(axis=0),
                                                                      B.max(axis=0))
        ax.set_box_aspect(np.maximum(hi - lo, 1e-3 * np.max(hi - lo)))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("robot")
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    robot = C.read_json(args.robot)
    C.parse_robot(robot, args.robot)  # the fields every plot needs, with file-and-field errors
    geo = cable_geometry(robot)
    pulleys = [g for g in geo if g["M"] is not None]
    fig = plt.figure(figsize=(11 if pulleys else 7, 5.5))
    ax = fig.add_subplot(1, 2 if pulleys else 1, 1, projection="3d")
    _draw(ax, robot, geo)
    fig.suptitle(robot.get("name", os.path.basename(args.robot)), fontsize=10)
    ax.legend(loc="upper left", fontsize=6, ncol=2)
    if pulleys:
        g = geo[0] if geo[0]["M"] is not None else pulleys[0]
        ax2 = fig.add_subplot(1, 2, 2, projection="3d")
        _draw(ax2, robot, geo, zoom=(g["M"], 3 * g["r"]))
        ax2.set_title(f"pulley of cable {geo.index(g) + 1}: radius {g['r']:g} m, "
                      f"wrap {math.degrees(g['wrap']):.1f}°", fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    outs = C.Outputs(args.out)
    caption = ("3-D view at the home pose (p = 0, R = I): frame anchors (▲) and their box "
               "(dashed), cables from their exit points to the platform anchors, the platform "
               "as the box of its anchors, G (+)")
    if pulleys:
        caption += (f"; {len(pulleys)} pulleys drawn in their swivelled planes, the right panel "
                    "zoomed on one")
    else:
        caption += "; no pulleys in the robot file"
    outs.add(fig, "robot_view", caption + f" ({os.path.basename(args.robot)}).")
    outs.commit()
    C.write_figures_md(args.out, "robot_view", "Robot (plots/robot_view.py)", outs.figures)
    return 0


if __name__ == "__main__":
    C.main_guard(main)
