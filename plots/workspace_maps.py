#!/usr/bin/python3
"""Workspace slices coloured by the capacity margin, with interference marked.

Usage:
    /usr/bin/python3 plots/workspace_maps.py CSV... [--out DIR] [--title TEXT]

Writes into DIR (default: the folder of the first CSV), each as .png and .svg, and the section
"workspace_maps" of DIR/FIGURES.md:
    map_<csv stem>   for every CSV, a position slice (exactly two of x_m, y_m, z_m vary): the
                     capacity margin (N, docs/MODEL.md §Workspace metrics) from 0 up where the
                     pose is feasible; infeasible poses grey (a negative
                     capacity margin, or a cable outside its length limits); poses with
                     interference (cable-cable or cable-platform) hatched with black dots

Reads:
    CSV  the output of `cdpr workspace ROBOT.json --metrics --out FILE.csv` (columns x_m, y_m,
         z_m, feasible, capacity_margin_N, interference, lengths_ok)
A missing file or column, or a CSV that is not a 2-D slice: one line on stderr naming it, exit
code 2, no image written.
"""

import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.colors import Normalize  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

import common as C  # noqa: E402

REQUIRED = ("x_m", "y_m", "z_m", "feasible", "capacity_margin_N", "interference", "lengths_ok")


def load(path):
    _, tab = C.read_csv(path, REQUIRED)
    cols = {c: np.array(C.floats(tab, c, path)) for c in REQUIRED}
    varying = [c for c in ("x_m", "y_m", "z_m") if len(np.unique(cols[c])) > 1]
    if len(varying) != 2:
        raise C.InputError(f"{C.display_path(path)}: expected a slice with two varying "
                           f"coordinates, got {len(varying)}")
    return cols, varying


def grid(cols, a, b, values):
    ua, ub = np.unique(cols[a]), np.unique(cols[b])
    ia = np.searchsorted(ua, cols[a])
    ib = np.searchsorted(ub, cols[b])
    g = np.full((len(ub), len(ua)), np.nan)
    g[ib, ia] = values
    return ua, ub, g


def edges(u):
    if len(u) == 1:
        return np.array([u[0] - 0.5, u[0] + 0.5])
    mid = 0.5 * (u[1:] + u[:-1])
    return np.concatenate([[2 * u[0] - mid[0]], mid, [2 * u[-1] - mid[-1]]])


def figure(cols, varying, title):
    a, b = varying
    cm = cols["capacity_margin_N"]
    ok = (cols["feasible"] > 0.5) & np.isfinite(cm) & (cm >= 0) & (cols["lengths_ok"] > 0.5)
    ua, ub, margin = grid(cols, a, b, np.where(ok, cm, np.nan))
    _, _, infeasible = grid(cols, a, b, np.where(ok, np.nan, 1.0))
    _, _, inter = grid(cols, a, b, cols["interference"])
    ea, eb = edges(ua), edges(ub)
    span_a, span_b = ea[-1] - ea[0], eb[-1] - eb[0]
    width = 7.0
    height = max(3.0, min(9.0, width * span_b / max(span_a, 1e-9) + 1.2))
    fig, ax = plt.subplots(figsize=(width, height))
    vmax = np.nanmax(margin) if np.isfinite(margin).any() else 1.0
    norm = Normalize(vmin=0.0, vmax=max(vmax, 1e-9))
    ax.grid(False)
    # Rasterised cells keep the SVG small (41 x 41 vector cells are 0.7 MB).
    mesh = ax.pcolormesh(ea, eb, margin, cmap="viridis", norm=norm, shading="flat",
                         rasterized=True)
    ax.pcolormesh(ea, eb, infeasible, cmap="Greys", vmin=0.0, vmax=3.0, shading="flat",
                  rasterized=True)
    if (inter > 0.5).any():
        ax.contourf(ua, ub, (inter > 0.5).astype(float), levels=[0.5, 1.5], colors="none",
                    hatches=[".."])
    ax.set_aspect("equal")
    ax.set_xlabel(a.replace("_m", " (m)"))
    ax.set_ylabel(b.replace("_m", " (m)"))
    fixed = [c for c in ("x_m", "y_m", "z_m") if c not in varying][0]
    ax.set_title(f"{title} {fixed[0]} = {cols[fixed][0]:.3f} m")
    fig.colorbar(mesh, ax=ax, label="capacity margin (N)", shrink=0.8)
    handles = [Patch(facecolor="lightgrey", label="infeasible")]
    if (inter > 0.5).any():
        handles.append(Patch(facecolor="white", hatch="..", label="interference"))
    ax.legend(handles=handles, loc="upper right", fontsize="small", framealpha=0.8)
    fig.tight_layout()
    n = len(cm)
    caption = (f"{title} slice {fixed[0]} = {cols[fixed][0]:.3f} m: capacity margin of the "
               f"feasible poses ({int(ok.sum())} of {n}), infeasible grey, interference dotted "
               f"({int((cols['interference'] > 0.5).sum())} poses)")
    return fig, caption


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("csv", nargs="+")
    ap.add_argument("--out")
    ap.add_argument("--title", default="")
    args = ap.parse_args(argv)
    out = C.Outputs(args.out or os.path.dirname(os.path.abspath(args.csv[0])))
    loaded = [(p, load(p)) for p in args.csv]  # check every input before drawing
    for path, (cols, varying) in loaded:
        stem = "map_" + os.path.splitext(os.path.basename(path))[0]
        fig, caption = figure(cols, varying, args.title)
        out.add(fig, stem, caption)
    for name in out.commit():
        print(os.path.join(out.out_dir, name))
    C.write_figures_md(out.out_dir, "workspace_maps", "Workspace maps", out.figures)
    return 0


if __name__ == "__main__":
    C.main_guard(main)
