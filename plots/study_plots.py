#!/usr/bin/python3
"""Plots of a parameter study (sweeps, heat maps, stability boundary) and workspace maps.

Usage:
    /usr/bin/python3 plots/study_plots.py RESULTS_DIR [--workspace CSV]... [--out DIR]

Writes into DIR (default RESULTS_DIR), each as .png and .svg, and the section "study_plots" of
RESULTS_DIR/FIGURES.md:
    sweep_<axis>                for every numeric axis of runs.csv (not controller.type) with two
                                or more values: six panels (RMS and max position error in µm, RMS
                                and max rotation error in deg, lowest tension in N, time below
                                t_min in s) against the axis, one line per controller; the line
                                is the median over the other axes' values and the band their
                                min..max; diverged points are marked ×; log scales where values
                                span decades (symlog when the axis also has a 0); a seventh panel, the max internal force in N
                                (docs/MODEL.md §Metrics), when runs.csv has max_internal_force_N
                                and some value is > 0 (runs at 0 left out)
    heatmap_<a>__<b>_<metric>   for every pair of numeric axes: median rms_position_m (µm) and
                                rms_rotation_deg (deg) over the grid, one panel per controller,
                                diverged cells hatched
    stability_<axis>            for an axis whose path ends with "rate_hz": the fraction of
                                diverged runs against the rate, one line per controller, and
                                the lowest stable rate (the lowest rate at and above which no
                                run of that controller diverged)
    workspace_<csv stem>        for every --workspace CSV and every RESULTS_DIR/workspace*.csv:
                                the wrench-feasible region and its margin as a map (2 varying
                                coordinates: one map; 3: slices along the last one)

Reads:
    RESULTS_DIR/runs.csv   columns run_id, <axis paths> (the columns between run_id and
                           controller), controller, status, rms_position_m, max_position_m,
                           rms_rotation_deg, max_rotation_deg, min_tension_N, time_below_min_s
                           (status: ok | diverged | failed; a failed run is left out)
    workspace CSV          columns x_m, y_m, z_m, feasible (0/1), margin_N (N; -inf when
                           rank-deficient), and optionally rx_rad, ry_rad, rz_rad: the output of
                           `cdpr workspace ROBOT.json --out FILE.csv` (write_scan_csv in
                           core/src/workspace.cpp)
runs.csv may be absent when workspace CSVs are given. A missing file or column: one line on
stderr naming it, exit code 2, no image written.
"""

import argparse
import glob
import math
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.colors import LogNorm, Normalize  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

import common as C  # noqa: E402

# (column, label, scale to display unit)
METRICS = [
    ("rms_position_m", "RMS position error (µm)", 1e6),
    ("max_position_m", "max position error (µm)", 1e6),
    ("rms_rotation_deg", "RMS rotation error (deg)", 1.0),
    ("max_rotation_deg", "max rotation error (deg)", 1.0),
    ("min_tension_N", "lowest tension (N)", 1.0),
    ("time_below_min_s", "time below t_min (s)", 1.0),
]
# Plotted as a seventh panel when runs.csv has the column and some run a value > 0 (older
# results have no such column); zeros (controllers without a joint term) are left out.
OPTIONAL_METRICS = [("max_internal_force_N", "max internal force (N)", 1.0)]
HEAT_METRICS = [("rms_position_m", "RMS position error (µm)", 1e6),
                ("rms_rotation_deg", "RMS rotation error (deg)", 1.0)]
REQUIRED = ["run_id", "controller", "status"] + [m[0] for m in METRICS]
WS_REQUIRED = ["x_m", "y_m", "z_m", "feasible", "margin_N"]
LOG_SPAN_DECADES = 1.0  # a log scale when the positive values span more than this


def slug(text):
    return re.sub(r"[^A-Za-z0-9]+", "_", text).strip("_") or "axis"


def axis_label(path):
    """'simulator.control.rate_hz' -> 'simulator.control.rate (Hz)'."""
    units = {"_hz": "Hz", "_s": "s", "_m": "m", "_N": "N", "_rad": "rad", "_deg": "deg",
             "_kg": "kg", "_us": "µs", "_m_s2": "m/s²", "_kg_m2": "kg m²"}
    for suf in sorted(units, key=len, reverse=True):
        if path.endswith(suf):
            return f"{path[:-len(suf)]} ({units[suf]})"
    return f"{path} (-)"


# ---------------------------------------------------------------------------------------------
class Runs:
    """runs.csv: the axis columns, numeric axes and the rows."""

    def __init__(self, path):
        self.path = path
        header, tab = C.read_csv(path, REQUIRED)
        i0, i1 = header.index("run_id"), header.index("controller")
        self.axes = header[i0 + 1:i1]
        self.n = C.nrows(tab)
        self.tab = tab
        self.controller = tab["controller"]
        self.status = tab["status"]
        self.metric = {}
        for m, _, _ in METRICS:
            self.metric[m] = C.floats(tab, m, path)
        self.panels = list(METRICS)
        for m, label, scale in OPTIONAL_METRICS:
            if m in header:
                v = C.floats(tab, m, path)
                if np.any(np.nan_to_num(v) > 0):
                    self.metric[m] = np.where(v > 0, v, np.nan)
                    self.panels.append((m, label, scale))
        self.numeric_axes = []
        self.axis_values = {}
        for a in self.axes:
            if a == "controller.type":
                continue
            vals = tab[a]
            if C.is_numeric_column(vals):
                v = C.floats(tab, a, path)
                if len(set(v.tolist())) >= 2:
                    self.numeric_axes.append(a)
                    self.axis_values[a] = v
        self.controllers = sorted(set(self.controller), key=C.controller_sort_key)


def _agg(values):
    v = np.asarray([x for x in values if np.isfinite(x)])
    if v.size == 0:
        return math.nan, math.nan, math.nan
    return float(np.median(v)), float(v.min()), float(v.max())


def _use_log(values):
    v = [x for x in values if np.isfinite(x)]
    return bool(v) and min(v) > 0 and C.decades(v) > LOG_SPAN_DECADES


def _zero_and_decades(values):
    """Values >= 0 with a 0 and positive values spanning decades: a symlog axis (linear to the
    smallest positive value), so that 0 and the small values both show."""
    v = [x for x in values if np.isfinite(x)]
    pos = [x for x in v if x > 0]
    return bool(pos) and min(v) == 0 and len(pos) >= 2 and C.decades(pos) > LOG_SPAN_DECADES


def sweep_figure(runs, axis):
    xs_all = runs.axis_values[axis]
    xvals = sorted(set(xs_all.tolist()))
    ncol = (len(runs.panels) + 1) // 2
    fig, axes = plt.subplots(2, ncol, figsize=(4 * ncol, 7))
    for ax in axes.flat[len(runs.panels):]:
        ax.set_visible(False)
    any_div = False
    for p, (m, label, scale) in enumerate(runs.panels):
        ax = axes.flat[p]
        plotted = []
        for c in runs.controllers:
            st = C.controller_style(c)
            med, lo, hi, xok, xdiv = [], [], [], [], []
            for x in xvals:
                sel = [i for i in range(runs.n) if runs.controller[i] == c and xs_all[i] == x]
                ok = [runs.metric[m][i] * scale for i in sel if runs.status[i] == "ok"]
                div = [i for i in sel if runs.status[i] == "diverged"]
                if ok:
                    a, b, d = _agg(ok)
                    if np.isfinite(a):
                        xok.append(x)
                        med.append(a)
                        lo.append(b)
                        hi.append(d)
                if div:
                    xdiv.append(x)
            if xok:
                ax.plot(xok, med, color=st["color"], linestyle=st["linestyle"],
                        marker=st["marker"], markersize=4, label=C.controller_name(c))
                if any(h > l for h, l in zip(hi, lo)):
                    ax.fill_between(xok, lo, hi, color=st["color"], alpha=0.12, linewidth=0,
                                    hatch=st["hatch"] or None)
                plotted += med + lo + hi
            if xdiv:
                any_div = True
                ax.plot(xdiv, [0.97] * len(xdiv), transform=ax.get_xaxis_transform(),
                        linestyle="none", marker="x", markersize=7, color=st["color"])
        if _use_log(xvals):
            ax.set_xscale("log")
        elif _zero_and_decades(xvals):
            lo, hi = min(x for x in xvals if x > 0), max(xvals)
            ax.set_xscale("symlog", linthresh=lo, linscale=0.5)
            ax.set_xticks([0.0] + [10.0 ** k for k in range(math.ceil(math.log10(lo)),
                                                            math.floor(math.log10(hi)) + 1)])
        if plotted and _use_log(plotted):
            ax.set_yscale("log")
        ax.set_xlabel(axis_label(axis))
        ax.set_ylabel(label)
        ax.set_title(label.split(" (")[0])
    handles = [Line2D([], [], color=C.controller_style(c)["color"],
                      linestyle=C.controller_style(c)["linestyle"],
                      marker=C.controller_style(c)["marker"], markersize=4,
                      label=C.controller_name(c)) for c in runs.controllers]
    if any_div:
        handles.append(Line2D([], [], color="k", marker="x", linestyle="none",
                              label="diverged (some runs)"))
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), frameon=False)
    others = [a for a in runs.axes if a not in (axis, "controller.type")]
    sub = f"; median over {', '.join(others)} (band: min..max)" if others else ""
    fig.suptitle(f"Sweep of {axis}{sub}")
    fig.tight_layout(rect=(0, 0.05, 1, 0.96))
    return fig


def heatmap_figure(runs, ax_a, ax_b, metric):
    m, label, scale = metric
    va, vb = runs.axis_values[ax_a], runs.axis_values[ax_b]
    xa, xb = sorted(set(va.tolist())), sorted(set(vb.tolist()))
    ctrls = runs.controllers
    grids, divs = {}, {}
    for c in ctrls:
        g = np.full((len(xb), len(xa)), np.nan)
        d = np.zeros((len(xb), len(xa)), dtype=bool)
        for j, b in enumerate(xb):
            for i, a in enumerate(xa):
                sel = [k for k in range(runs.n) if runs.controller[k] == c and va[k] == a
                       and vb[k] == b]
                ok = [runs.metric[m][k] * scale for k in sel if runs.status[k] == "ok"]
                g[j, i] = _agg(ok)[0]
                d[j, i] = any(runs.status[k] == "diverged" for k in sel)
        grids[c], divs[c] = g, d
    finite = np.concatenate([g[np.isfinite(g)] for g in grids.values()]) if grids else []
    if len(finite) and finite.min() > 0 and C.decades(finite) > LOG_SPAN_DECADES:
        norm = LogNorm(vmin=finite.min(), vmax=finite.max())
    elif len(finite):
        norm = Normalize(vmin=finite.min(), vmax=finite.max() if finite.max() > finite.min()
                         else finite.min() + 1)
    else:
        norm = Normalize(0, 1)
    ncol = min(len(ctrls), 4)
    nrow = int(math.ceil(len(ctrls) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.3 * ncol + 2.2, 3.2 * nrow + 1.8),
                             squeeze=False)
    mesh = None
    for k, c in enumerate(ctrls):
        ax = axes.flat[k]
        g = np.ma.masked_invalid(grids[c])
        ax.grid(False)
        mesh = ax.pcolormesh(np.arange(len(xa) + 1) - 0.5, np.arange(len(xb) + 1) - 0.5, g,
                             cmap="viridis", norm=norm, shading="flat")
        for j in range(len(xb)):
            for i in range(len(xa)):
                if divs[c][j, i]:
                    ax.add_patch(plt.Rectangle((i - 0.5, j - 0.5), 1, 1, fill=False,
                                               hatch="xxx", edgecolor="#b91c1c", linewidth=0))
                if len(xa) * len(xb) <= 64 and np.isfinite(grids[c][j, i]):
                    v = grids[c][j, i]
                    bright = norm(v) > 0.6 if np.isfinite(norm(v)) else False
                    ax.text(i, j, f"{v:.2g}", ha="center", va="center", fontsize=6,
                            color="k" if bright else "w")
        ax.set_xticks(range(len(xa)))
        ax.set_xticklabels([f"{v:.3g}" for v in xa], rotation=45, fontsize=7)
        ax.set_yticks(range(len(xb)))
        ax.set_yticklabels([f"{v:.3g}" for v in xb], fontsize=7)
        ax.set_xlabel(axis_label(ax_a))
        ax.set_ylabel(axis_label(ax_b))
        ax.set_title(C.controller_name(c))
        ax.grid(False)
    for k in range(len(ctrls), nrow * ncol):
        axes.flat[k].set_visible(False)
    legend = [Patch(facecolor="white", edgecolor="#b91c1c", hatch="xxx",
                    label="some runs diverged"),
              Patch(facecolor="white", edgecolor="0.5", label="blank: no stable run")]
    _colorbar_layout(fig, mesh, label, legend, nrow)
    fig.suptitle(f"{label.split(' (')[0]}: {ax_a} × {ax_b} (median over other axes)")
    return fig


def _colorbar_layout(fig, mesh, label, legend, nrow):
    """Fixed layout: panels left, colour bar right, legend below (no overlaps)."""
    w, h = fig.get_size_inches()
    bottom = 1.25 / h
    top = 1 - 0.55 / h
    fig.subplots_adjust(left=0.75 / w, right=1 - 1.35 / w, bottom=bottom, top=top,
                        wspace=0.45, hspace=0.55 if nrow > 1 else 0.2)
    cax = fig.add_axes([1 - 1.15 / w, bottom, 0.18 / w, top - bottom])
    cax.grid(False)
    cb = fig.colorbar(mesh, cax=cax)
    cb.set_label(label)
    fig.legend(handles=legend, loc="lower center", ncol=len(legend), frameon=False,
               fontsize=8, bbox_to_anchor=(0.5, 0.0))


def stability_figure(runs, axis):
    xs = runs.axis_values[axis]
    rates = sorted(set(xs.tolist()))
    fig, ax = plt.subplots(figsize=(8, 4.8))
    lowest = {}
    for c in runs.controllers:
        st = C.controller_style(c)
        frac = []
        for r in rates:
            sel = [i for i in range(runs.n) if runs.controller[i] == c and xs[i] == r
                   and runs.status[i] in ("ok", "diverged")]
            frac.append(sum(runs.status[i] == "diverged" for i in sel) / len(sel) if sel
                        else math.nan)
        low = None
        for r, f in zip(reversed(rates), reversed(frac)):
            if np.isfinite(f) and f == 0:
                low = r
            elif np.isfinite(f):
                break
        lowest[c] = low
        txt = f"lowest stable {low:.3g} Hz" if low is not None else "no stable rate"
        ax.plot(rates, frac, color=st["color"], linestyle=st["linestyle"], marker=st["marker"],
                markersize=5, label=f"{C.controller_name(c)} ({txt})")
        if low is not None:
            ax.axvline(low, color=st["color"], linestyle=st["linestyle"], linewidth=0.8,
                       alpha=0.6)
    if _use_log(rates):
        ax.set_xscale("log")
    ax.set_ylim(-0.05, 1.05)
    ax.set_xlabel(axis_label(axis))
    ax.set_ylabel("fraction of runs diverged (-)")
    ax.set_title(f"Stability boundary against {axis} (vertical lines: lowest stable rate)")
    ax.legend(loc="best")
    fig.tight_layout()
    return fig, lowest


# ---------------------------------------------------------------------------------------------
def load_workspace(path):
    header, tab = C.read_csv(path, WS_REQUIRED)
    cols = {c: C.floats(tab, c, path) for c in WS_REQUIRED}
    for c in ("rx_rad", "ry_rad", "rz_rad"):
        if c in header:
            cols[c] = C.floats(tab, c, path)
    if C.nrows(tab) == 0:
        raise C.InputError(f"{C.display_path(path)}: no rows")
    return cols


def workspace_figure(ws, name):
    coords = [c for c in ("x_m", "y_m", "z_m", "rx_rad", "ry_rad", "rz_rad")
              if c in ws and len(np.unique(ws[c])) > 1]
    feas = ws["feasible"] > 0.5
    margin = np.where(np.isfinite(ws["margin_N"]), ws["margin_N"], np.nan)
    frac = float(np.mean(feas))
    label = {"x_m": "x (m)", "y_m": "y (m)", "z_m": "z (m)", "rx_rad": "rx (rad)",
             "ry_rad": "ry (rad)", "rz_rad": "rz (rad)"}
    if len(coords) == 0:
        return None
    if len(coords) == 1:
        c = coords[0]
        order = np.argsort(ws[c])
        fig, ax = plt.subplots(figsize=(7, 4))
        ax.plot(ws[c][order], margin[order], color="k", marker="o", markersize=3)
        ax.axhline(0, color="0.4", linestyle="--", linewidth=0.8)
        x = ws[c][order]
        ax.fill_between(x, 0, 1, where=~feas[order], transform=ax.get_xaxis_transform(),
                        facecolor="none", edgecolor="0.5", hatch="///", linewidth=0,
                        label="infeasible")
        ax.set_xlabel(label[c])
        ax.set_ylabel("wrench-feasibility margin (N)")
        ax.legend()
        ax.set_title(f"Workspace {name}: feasible fraction {frac:.3f}")
        fig.tight_layout()
        return fig
    cx, cy = coords[0], coords[1]
    slices = [None]
    if len(coords) >= 3:
        cz = coords[2]
        zs = np.unique(ws[cz])
        if len(zs) > 6:
            zs = zs[np.round(np.linspace(0, len(zs) - 1, 6)).astype(int)]
        slices = list(zs)
    finite = margin[np.isfinite(margin)]
    if finite.size:
        vmax = max(abs(finite.min()), abs(finite.max()), 1e-9)
        norm = Normalize(vmin=-vmax if finite.min() < 0 else 0.0, vmax=vmax)
    else:
        norm = Normalize(-1, 1)
    n = len(slices)
    ncol = min(n, 3)
    nrow = int(math.ceil(n / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.4 * ncol + 2.2, 3.8 * nrow + 1.8),
                             squeeze=False)
    mesh = None
    for k, zval in enumerate(slices):
        ax = axes.flat[k]
        sel = np.ones(len(feas), dtype=bool) if zval is None else (ws[coords[2]] == zval)
        xs, ys = np.unique(ws[cx][sel]), np.unique(ws[cy][sel])
        M = np.full((len(ys), len(xs)), np.nan)
        F = np.zeros((len(ys), len(xs)))
        D = np.zeros((len(ys), len(xs)), dtype=bool)
        ix = np.searchsorted(xs, ws[cx][sel])
        iy = np.searchsorted(ys, ws[cy][sel])
        for i, j, mv, fv in zip(ix, iy, margin[sel], feas[sel]):
            if np.isfinite(M[j, i]):
                M[j, i] = min(M[j, i], mv) if np.isfinite(mv) else M[j, i]
                F[j, i] = min(F[j, i], float(fv))
            else:
                M[j, i] = mv
                F[j, i] = float(fv)
                D[j, i] = not np.isfinite(mv)
        ex = _edges(xs)
        ey = _edges(ys)
        ax.grid(False)
        mesh = ax.pcolormesh(ex, ey, np.ma.masked_invalid(M), cmap="viridis", norm=norm,
                             shading="flat")
        # rank-deficient / no data: grey; infeasible cells: hatched; boundary: black contour
        ax.set_facecolor("0.8")
        for j in range(len(ys)):
            for i in range(len(xs)):
                if F[j, i] < 0.5:
                    ax.add_patch(plt.Rectangle((ex[i], ey[j]), ex[i + 1] - ex[i],
                                               ey[j + 1] - ey[j], fill=False, hatch="///",
                                               edgecolor="w", linewidth=0))
        if len(xs) > 1 and len(ys) > 1 and 0 < F.sum() < F.size:
            ax.contour(xs, ys, F, levels=[0.5], colors="k", linewidths=1.2)
        ax.set_xlabel(label[cx])
        ax.set_ylabel(label[cy])
        ax.set_title("all" if zval is None else f"{label[coords[2]].split(' ')[0]} = {zval:.3g} "
                     f"{label[coords[2]].split(' ')[1].strip('()')}")
        ax.set_aspect("equal" if cx.endswith("_m") == cy.endswith("_m") else "auto")
        ax.grid(False)
    for k in range(n, nrow * ncol):
        axes.flat[k].set_visible(False)
    legend = [Patch(facecolor="0.3", edgecolor="w", hatch="///", label="infeasible"),
              Line2D([], [], color="k", linewidth=1.2, label="feasible boundary"),
              Patch(facecolor="0.8", edgecolor="0.5", label="rank-deficient / no data")]
    _colorbar_layout(fig, mesh, "wrench-feasibility margin (N)", legend, nrow)
    fig.suptitle(f"Workspace {name}: feasible fraction {frac:.3f}")
    return fig


def _edges(v):
    v = np.asarray(v, dtype=float)
    if len(v) == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = (v[1:] + v[:-1]) / 2
    return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])


# ---------------------------------------------------------------------------------------------
def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("results", help="study results folder (with runs.csv)")
    ap.add_argument("--workspace", action="append", default=[],
                    help="workspace scan CSV (repeatable); RESULTS_DIR/workspace*.csv are "
                         "plotted too")
    ap.add_argument("--out", help="output folder (default: RESULTS_DIR)")
    args = ap.parse_args(argv)
    results = args.results
    if not os.path.isdir(results):
        raise C.InputError(f"{C.display_path(results)}: results folder not found")
    out_dir = args.out or results
    ws_files = list(args.workspace)
    for f in sorted(glob.glob(os.path.join(results, "workspace*.csv"))):
        if os.path.abspath(f) not in [os.path.abspath(w) for w in ws_files]:
            ws_files.append(f)
    runs_path = os.path.join(results, "runs.csv")

    # Load and check every input before drawing anything.
    runs = Runs(runs_path) if (os.path.isfile(runs_path) or not ws_files) else None
    workspaces = [(f, load_workspace(f)) for f in ws_files]

    outs = C.Outputs(out_dir)
    notes = []
    if runs is not None:
        for a in runs.numeric_axes:
            outs.add(sweep_figure(runs, a), f"sweep_{slug(a)}",
                     f"Sweep of {a}: errors and tensions per controller (median over the other "
                     "axes, band min..max, × diverged).")
        na = runs.numeric_axes
        for i in range(len(na)):
            for j in range(i + 1, len(na)):
                for metric in HEAT_METRICS:
                    outs.add(heatmap_figure(runs, na[i], na[j], metric),
                             f"heatmap_{slug(na[i])}__{slug(na[j])}_{metric[0]}",
                             f"Heat map of {metric[1]} over {na[i]} × {na[j]} per controller "
                             "(hatched: some runs diverged).")
        for a in na:
            if a.endswith("rate_hz"):
                fig, lowest = stability_figure(runs, a)
                low = "; ".join(f"{C.controller_name(c)} "
                                + (f"{v:.3g} Hz" if v is not None else "none")
                                for c, v in lowest.items())
                outs.add(fig, f"stability_{slug(a)}",
                         f"Stability boundary: fraction of diverged runs against {a}; lowest "
                         f"stable rate: {low}.")
        if not runs.numeric_axes:
            notes.append(f"{C.display_path(runs_path)}: no numeric sweep axis, no sweep plots")
    for f, ws in workspaces:
        stem = os.path.splitext(os.path.basename(f))[0]
        name = stem if stem.startswith("workspace") else f"workspace_{stem}"
        fig = workspace_figure(ws, stem)
        if fig is None:
            notes.append(f"{C.display_path(f)}: a single pose, no map")
            continue
        outs.add(fig, name, f"Workspace map from {os.path.basename(f)}: wrench-feasible region "
                 f"(unhatched, inside the black boundary) and margin (N).")
    written = outs.commit()
    md = C.write_figures_md(out_dir, "study_plots", "Study plots (plots/study_plots.py)",
                            outs.figures)
    for n in notes:
        print(f"note: {n}", file=sys.stderr)
    for w in written:
        print(os.path.join(out_dir, w))
    print(md)
    return 0


if __name__ == "__main__":
    C.main_guard(main)
