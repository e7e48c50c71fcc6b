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
                                is the median over the stable runs of the other axes' values
                                and the band their min..max; limit cycles are marked by an open
                                circle, diverged runs by ×; log scales where values span
                                decades; a rate axis holding "continuous" keeps its numbers on
                                the x axis and shows continuous control in a narrow panel of
                                its own at the right; symlog x when the axis also has a 0
    heatmap_<a>__<b>_<metric>   for every pair of numeric axes: median rms_position_m (µm) and
                                rms_rotation_deg (deg) over the grid, one panel per controller,
                                cells with a non-stable run hatched ("continuous" a named
                                column)
    stability_<axis>            for an axis whose path ends with "rate_hz": max position error
                                of every run against the rate, marker by class (filled stable,
                                open limit cycle, × diverged), and with a spectral_radius column
                                the linearised one-period map's spectral radius with rho = 1;
                                the caption names per controller the lowest rate from which on
                                every run is stable (the class decides, not a divergence bound)
                                and the lowest rate from which on rho < 1
    poses_<axis>                for a study without numeric axes and an axis of 10 or more
                                other values (trajectory.p0_m from workspace_samples): max
                                position and rotation error of each controller's stable runs,
                                sorted, log scale; the legend counts the runs not stable
    workspace_<csv stem>        for every --workspace CSV and every RESULTS_DIR/workspace*.csv:
                                the wrench-feasible region and its margin as a map (2 varying
                                coordinates: one map; 3: slices along the last one)

Reads:
    RESULTS_DIR/runs.csv   columns run_id, <axis paths> (the columns between run_id and
                           controller), controller, status, rms_position_m, max_position_m,
                           rms_rotation_deg, max_rotation_deg, min_tension_N, time_below_min_s
                           (status: ok | diverged | failed; a failed run is left out), and
                           optionally stability (stable | limit_cycle | diverged; without it
                           the class is taken from status) and spectral_radius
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
HEAT_METRICS = [("rms_position_m", "RMS position error (µm)", 1e6),
                ("rms_rotation_deg", "RMS rotation error (deg)", 1.0)]
REQUIRED = ["run_id", "controller", "status"] + [m[0] for m in METRICS]
WS_REQUIRED = ["x_m", "y_m", "z_m", "feasible", "margin_N"]
LOG_SPAN_DECADES = 1.0  # a log scale when the positive values span more than this
CLASSES = C.STABILITY_CLASSES
CONTINUOUS_TEXT = "continuous"  # the rate axis value of continuous control
CONTINUOUS = math.inf  # its internal key: sorts last, never drawn at a number
# marker per class: stable filled, limit cycle open, diverged x
CLASS_LABEL = {"stable": "stable", "limit_cycle": "limit cycle", "diverged": "diverged"}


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
    """runs.csv: the axis columns, numeric axes, the stability class and the rows.

    A rate axis may hold "continuous" next to numbers (continuous control, a mode of its own):
    such an axis is still numeric; its continuous runs have the axis value CONTINUOUS (inf,
    never drawn as a number) and are drawn apart from the numeric rates.
    """

    def __init__(self, path):
        self.path = path
        header, tab = C.read_csv(path, REQUIRED)
        i0, i1 = header.index("run_id"), header.index("controller")
        self.axes = header[i0 + 1:i1]
        self.n = C.nrows(tab)
        self.tab = tab
        self.controller = tab["controller"]
        self.status = tab["status"]
        # Class of every run: the stability column when present (stable | limit_cycle |
        # diverged), else from the older status (ok -> stable, diverged -> diverged).
        self.has_stability = "stability" in header
        self.cls = C.run_classes(header, tab, path)
        self.metric = {}
        for m, _, _ in METRICS:
            self.metric[m] = C.floats(tab, m, path)
        self.spectral = (C.floats(tab, "spectral_radius", path) if "spectral_radius" in header
                         else None)
        self.numeric_axes = []
        self.axis_values = {}
        self.axis_continuous = {}
        for a in self.axes:
            if a == "controller.type":
                continue
            vals = tab[a]
            cont = [v == CONTINUOUS_TEXT for v in vals]
            nums = [v for v, c in zip(vals, cont) if not c]
            if nums and C.is_numeric_column(nums):
                v = np.array([CONTINUOUS if c else C.to_float(x) for x, c in zip(vals, cont)])
                if len(set(v.tolist())) >= 2:
                    self.numeric_axes.append(a)
                    self.axis_values[a] = v
                    self.axis_continuous[a] = any(cont)
        self.controllers = sorted(set(self.controller), key=C.controller_sort_key)

    def stable(self, i):
        return self.cls[i] == "stable"

    def not_stable(self, i):
        return self.cls[i] in ("limit_cycle", "diverged")


# ---------------------------------------------------------------------------------------------
# Pose sweeps: an axis of many non-numeric values (e.g. trajectory.p0_m from workspace_samples).
POSE_METRICS = [("max_position_m", "max position error (µm)", 1e6),
                ("max_rotation_deg", "max rotation error (deg)", 1.0)]


def pose_axes(runs):
    """Non-numeric axes (not controller.type) with 10 or more values, in a study without a
    numeric axis: each value is one case, so the figure ranks the cases per controller."""
    if runs.numeric_axes:
        return []
    return [a for a in runs.axes
            if a != "controller.type" and len(set(runs.tab[a])) >= 10]


def poses_figure(runs, axis):
    fig, axs = plt.subplots(1, 2, figsize=(9, 3.6))
    for ax, (m, label, scale) in zip(axs, POSE_METRICS):
        for c in runs.controllers:
            idx = [i for i in range(runs.n) if runs.controller[i] == c and runs.stable(i)]
            v = np.sort(runs.metric[m][idx] * scale)
            v = v[np.isfinite(v)]
            n_bad = sum(1 for i in range(runs.n) if runs.controller[i] == c and runs.not_stable(i))
            st = C.controller_style(c)
            ax.plot(np.arange(1, len(v) + 1), v, color=st["color"], linestyle=st["linestyle"],
                    marker=st["marker"], markersize=3,
                    label=C.controller_name(c) + (f" ({n_bad} not stable)" if n_bad else ""))
        ax.set_yscale("log")
        ax.set_xlabel(f"{axis} values, sorted per controller (stable runs)")
        ax.set_ylabel(label)
    axs[0].legend(fontsize=7)
    fig.tight_layout()
    return fig


def _agg(values):
    v = np.asarray([x for x in values if np.isfinite(x)])
    if v.size == 0:
        return math.nan, math.nan, math.nan
    return float(np.median(v)), float(v.min()), float(v.max())


def _use_log(values):
    v = [x for x in values if np.isfinite(x)]
    return bool(v) and min(v) > 0 and C.decades(v) > LOG_SPAN_DECADES


def _panels(fig, nrow, ncol, continuous, sharex=False):
    """nrow x ncol panels; with `continuous` (a bool, or one per panel) a panel has a narrow
    panel to its right (same y axis) for the continuous-control runs.
    Returns [(ax, cont_ax or None)]."""
    outer = fig.add_gridspec(nrow, ncol)
    out = []
    first = None
    flags = continuous if isinstance(continuous, list) else [continuous] * (nrow * ncol)
    for r in range(nrow):
        for c in range(ncol):
            if flags[r * ncol + c]:
                inner = outer[r, c].subgridspec(1, 2, width_ratios=[7, 1], wspace=0.06)
                ax = fig.add_subplot(inner[0], sharex=first if sharex else None)
                cax = fig.add_subplot(inner[1], sharey=ax)
                cax.set_xlim(-1, 1)
                cax.set_xticks([0])
                cax.set_xticklabels([CONTINUOUS_TEXT], fontsize=7)
                cax.tick_params(axis="y", labelleft=False)
                cax.grid(False, axis="x")
            else:
                ax = fig.add_subplot(outer[r, c], sharex=first if sharex else None)
                cax = None
            first = first or ax
            out.append((ax, cax))
    return out


def _cont_offset(k, n):
    """x position of controller k of n in a continuous panel (x from -1 to 1)."""
    return 0.0 if n <= 1 else -0.6 + 1.2 * k / (n - 1)


def _headroom(ax, frac=0.14):
    """Room above the data for the class markers along the top (log or linear y)."""
    lo, hi = ax.get_ylim()
    if ax.get_yscale() == "log" and lo > 0:
        ax.set_ylim(lo, hi * (hi / lo) ** frac)
    else:
        ax.set_ylim(lo, hi + (hi - lo) * frac)


def _mark_not_stable(ax, x, cls, color):
    """Class markers along the top of a panel: limit cycle open circle, diverged x."""
    if not x:
        return
    if cls == "diverged":
        ax.plot(x, [0.97] * len(x), transform=ax.get_xaxis_transform(), linestyle="none",
                marker="x", markersize=7, color=color, clip_on=False)
    else:
        ax.plot(x, [0.91] * len(x), transform=ax.get_xaxis_transform(), linestyle="none",
                marker="o", markersize=6, markerfacecolor="none", markeredgecolor=color,
                clip_on=False)


def _zero_and_decades(values):
    """Values >= 0 with a 0 and positive values spanning decades: a symlog axis (linear up to the
    smallest positive value), so that 0 and the small values both show."""
    v = [x for x in values if np.isfinite(x)]
    pos = [x for x in v if x > 0]
    return bool(pos) and min(v) == 0 and len(pos) >= 2 and C.decades(pos) > LOG_SPAN_DECADES


def sweep_figure(runs, axis):
    xs_all = runs.axis_values[axis]
    cont = runs.axis_continuous.get(axis, False)
    xvals = sorted(set(x for x in xs_all.tolist() if x != CONTINUOUS))
    fig = plt.figure(figsize=(13 if cont else 12, 7))
    panels = _panels(fig, 2, 3, cont)
    seen = set()
    nctrl = len(runs.controllers)
    for p, (m, label, scale) in enumerate(METRICS):
        ax, cax = panels[p]
        plotted = []
        for k, c in enumerate(runs.controllers):
            st = C.controller_style(c)
            med, lo, hi, xok = [], [], [], []
            bad = {"limit_cycle": [], "diverged": []}
            for x in xvals + ([CONTINUOUS] if cont else []):
                sel = [i for i in range(runs.n) if runs.controller[i] == c and xs_all[i] == x]
                ok = [runs.metric[m][i] * scale for i in sel if runs.stable(i)]
                a, b, d = _agg(ok)
                for cls in bad:
                    if any(runs.cls[i] == cls for i in sel):
                        bad[cls].append(x)
                        seen.add(cls)
                if not np.isfinite(a):
                    continue
                if x == CONTINUOUS:
                    xo = _cont_offset(k, nctrl)
                    cax.errorbar([xo], [a], yerr=[[a - b], [d - a]], color=st["color"],
                                 marker=st["marker"], markersize=5, capsize=2, linestyle="none")
                    plotted += [a, b, d]
                    seen.add("continuous")
                    continue
                xok.append(x)
                med.append(a)
                lo.append(b)
                hi.append(d)
            if xok:
                ax.plot(xok, med, color=st["color"], linestyle=st["linestyle"],
                        marker=st["marker"], markersize=4, label=C.controller_name(c))
                if any(h > l for h, l in zip(hi, lo)):
                    ax.fill_between(xok, lo, hi, color=st["color"], alpha=0.12, linewidth=0,
                                    hatch=st["hatch"] or None)
                plotted += med + lo + hi
            for cls, xb in bad.items():
                num = [x for x in xb if x != CONTINUOUS]
                _mark_not_stable(ax, num, cls, st["color"])
                if cax is not None and CONTINUOUS in xb:
                    _mark_not_stable(cax, [_cont_offset(k, nctrl)], cls, st["color"])
        if _use_log(xvals):
            ax.set_xscale("log")
        elif _zero_and_decades(xvals):
            ax.set_xscale("symlog", linthresh=min(x for x in xvals if x > 0))
        if plotted and _use_log(plotted):
            ax.set_yscale("log")
        if seen & {"limit_cycle", "diverged"}:
            _headroom(ax)
        ax.set_xlabel(axis_label(axis))
        ax.set_ylabel(label)
        ax.set_title(label.split(" (")[0])
    handles = [Line2D([], [], color=C.controller_style(c)["color"],
                      linestyle=C.controller_style(c)["linestyle"],
                      marker=C.controller_style(c)["marker"], markersize=4,
                      label=C.controller_name(c)) for c in runs.controllers]
    if "limit_cycle" in seen:
        handles.append(Line2D([], [], color="k", marker="o", markerfacecolor="none",
                              linestyle="none", label="limit cycle (some runs)"))
    if "diverged" in seen:
        handles.append(Line2D([], [], color="k", marker="x", linestyle="none",
                              label="diverged (some runs)"))
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), frameon=False)
    others = [a for a in runs.axes if a not in (axis, "controller.type")]
    sub = f"; median over {', '.join(others)} (band: min..max)" if others else ""
    what = "stable runs" if runs.has_stability else "runs that did not diverge"
    right = "; right: continuous control" if cont else ""
    fig.suptitle(f"Sweep of {axis}{sub}; lines: {what}{right}")
    fig.tight_layout(rect=(0, 0.05, 1, 0.96))
    return fig


NOT_STABLE_TEXT = {True: "some runs not stable (limit cycle or diverged)",
                   False: "some runs diverged"}


def _tick(v):
    """Tick label of an axis value; continuous control is named, not numbered."""
    return CONTINUOUS_TEXT if v == CONTINUOUS else f"{v:.3g}"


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
                ok = [runs.metric[m][k] * scale for k in sel if runs.stable(k)]
                g[j, i] = _agg(ok)[0]
                d[j, i] = any(runs.not_stable(k) for k in sel)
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
        ax.set_xticklabels([_tick(v) for v in xa], rotation=45, fontsize=7)
        ax.set_yticks(range(len(xb)))
        ax.set_yticklabels([_tick(v) for v in xb], fontsize=7)
        ax.set_xlabel(axis_label(ax_a))
        ax.set_ylabel(axis_label(ax_b))
        ax.set_title(C.controller_name(c))
        ax.grid(False)
    for k in range(len(ctrls), nrow * ncol):
        axes.flat[k].set_visible(False)
    legend = [Patch(facecolor="white", edgecolor="#b91c1c", hatch="xxx",
                    label=NOT_STABLE_TEXT[runs.has_stability]),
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


def _class_marker_kw(cls, st):
    """Marker of a run by its class: stable filled, limit cycle open, diverged x."""
    if cls == "stable":
        return dict(marker=st["marker"], markerfacecolor=st["color"], markeredgecolor=st["color"])
    if cls == "limit_cycle":
        return dict(marker=st["marker"], markerfacecolor="white", markeredgecolor=st["color"])
    return dict(marker="x", markeredgecolor=st["color"], markerfacecolor=st["color"])


def lowest_rate(rates, verdict):
    """The lowest rate r with verdict(rate) True at r and at every rate above it (rates with
    verdict None have no runs and are skipped); None if the highest rate fails."""
    low = None
    for r in sorted(rates, reverse=True):
        v = verdict(r)
        if v is None:
            continue
        if not v:
            break
        low = r
    return low


def stability_figure(runs, axis):
    """Per controller: max position error against the rate, marker by class, and (with a
    spectral_radius column) the linearised one-period map's spectral radius with rho = 1.

    Returns (fig, info): info[c] = dict(lowest, lowest_linear, continuous, disagree)."""
    xs = runs.axis_values[axis]
    cont = runs.axis_continuous.get(axis, False)
    rates = sorted(set(x for x in xs.tolist() if x != CONTINUOUS))
    has_rho = runs.spectral is not None
    ncol = 2 if has_rho else 1
    fig = plt.figure(figsize=(6.2 * ncol + (1.0 if cont else 0.0), 5.2))
    panels = _panels(fig, 1, ncol, [cont, False][:ncol])
    ax, cax = panels[0]
    info = {}
    nctrl = len(runs.controllers)
    seen = set()
    ys = []
    for k, c in enumerate(runs.controllers):
        st = C.controller_style(c)
        mine = [i for i in range(runs.n) if runs.controller[i] == c and runs.cls[i] != "failed"]

        def at(r):
            return [i for i in mine if xs[i] == r]

        def all_stable(r):
            sel = at(r)
            return all(runs.stable(i) for i in sel) if sel else None

        def all_rho_below_one(r):
            sel = [i for i in at(r) if np.isfinite(runs.spectral[i])]
            return all(runs.spectral[i] < 1 for i in sel) if sel else None

        low = lowest_rate(rates, all_stable)
        low_lin = lowest_rate(rates, all_rho_below_one) if has_rho else None
        disagree = []
        if has_rho:
            for i in mine:
                rho = runs.spectral[i]
                if xs[i] != CONTINUOUS and np.isfinite(rho) and (rho < 1) != runs.stable(i):
                    disagree.append((xs[i], rho, runs.cls[i]))
        info[c] = dict(lowest=low, lowest_linear=low_lin,
                       continuous=all_stable(CONTINUOUS) if cont else None, disagree=disagree)
        # median line over every run with a value, markers per run by class
        med = []
        for r in rates:
            v = [runs.metric["max_position_m"][i] * 1e6 for i in at(r)]
            med.append(_agg(v)[0])
        ok = [(r, m) for r, m in zip(rates, med) if np.isfinite(m)]
        if ok:
            ax.plot([r for r, _ in ok], [m for _, m in ok], color=st["color"],
                    linestyle=st["linestyle"], linewidth=1.0, alpha=0.8)
        for i in mine:
            y = runs.metric["max_position_m"][i] * 1e6
            seen.add(runs.cls[i])
            target = cax if xs[i] == CONTINUOUS else ax
            x = _cont_offset(k, nctrl) if xs[i] == CONTINUOUS else xs[i]
            if not np.isfinite(y):  # no value (e.g. a run stopped at once): top strip
                _mark_not_stable(target, [x], runs.cls[i], st["color"])
                continue
            ys.append(y)
            target.plot([x], [y], linestyle="none", markersize=6, **_class_marker_kw(runs.cls[i],
                                                                                     st))
        if low is not None:
            ax.axvline(low, color=st["color"], linestyle=st["linestyle"], linewidth=0.8,
                       alpha=0.6)
    if _use_log(rates):
        ax.set_xscale("log")
    if ys and _use_log(ys):
        ax.set_yscale("log")
    _headroom(ax)
    ax.set_xlabel(axis_label(axis))
    ax.set_ylabel("max position error (µm)")
    ax.set_title("Max position error by class (vertical lines: lowest all-stable rate)")
    if has_rho:
        rax = panels[1][0]
        for k, c in enumerate(runs.controllers):
            st = C.controller_style(c)
            mine = [i for i in range(runs.n) if runs.controller[i] == c
                    and runs.cls[i] != "failed" and xs[i] != CONTINUOUS
                    and np.isfinite(runs.spectral[i])]
            med = []
            for r in rates:
                med.append(_agg([runs.spectral[i] for i in mine if xs[i] == r])[0])
            ok = [(r, m) for r, m in zip(rates, med) if np.isfinite(m)]
            if ok:
                rax.plot([r for r, _ in ok], [m for _, m in ok], color=st["color"],
                         linestyle=st["linestyle"], linewidth=1.0, alpha=0.8)
            for i in mine:
                rax.plot([xs[i]], [runs.spectral[i]], linestyle="none", markersize=6,
                         **_class_marker_kw(runs.cls[i], st))
        rax.axhline(1.0, color="#b91c1c", linewidth=1.0, linestyle="-")
        rax.text(0.01, 1.0, " ρ = 1", color="#b91c1c", fontsize=8, va="bottom",
                 transform=rax.get_yaxis_transform())
        vals = runs.spectral[np.isfinite(runs.spectral)]
        if vals.size and vals.min() > 0 and C.decades(vals) > 0.3:
            rax.set_yscale("log")
        if _use_log(rates):
            rax.set_xscale("log")
        rax.set_xlabel(axis_label(axis))
        rax.set_ylabel("spectral radius ρ of the one-period map (-)")
        rax.set_title("Linearised sampled-data map (ρ < 1: stable)")
    handles = [Line2D([], [], color=C.controller_style(c)["color"],
                      linestyle=C.controller_style(c)["linestyle"],
                      marker=C.controller_style(c)["marker"], markersize=5,
                      label=C.controller_name(c)) for c in runs.controllers]
    for cls, kw in (("stable", dict(marker="o", markerfacecolor="k")),
                    ("limit_cycle", dict(marker="o", markerfacecolor="white")),
                    ("diverged", dict(marker="x"))):
        if cls in seen:
            handles.append(Line2D([], [], color="k", linestyle="none", markersize=6,
                                  label=CLASS_LABEL[cls], **kw))
    fig.legend(handles=handles, loc="lower center", ncol=min(len(handles), 7), frameon=False)
    src = "class of each run" if runs.has_stability else "status of each run (no stability column)"
    fig.suptitle(f"Stability against {axis}: {src}" + ("; right: continuous" if cont else ""))
    fig.tight_layout(rect=(0, 0.08, 1, 0.95))
    return fig, info


def _hz(v):
    return f"{v:.3g} Hz" if v is not None else "none"


def stability_caption(runs, axis, info):
    cls = "class" if runs.has_stability else "status (no stability column)"
    parts = [f"Stability against {axis}: max position error per run, marker by {cls} "
             "(filled stable, open limit cycle, × diverged)"]
    if runs.spectral is not None:
        parts[0] += ", and the linearised one-period map's spectral radius with ρ = 1"
    low = "; ".join(f"{C.controller_name(c)} {_hz(v['lowest'])}" for c, v in info.items())
    parts.append(f"lowest rate from which on every run is stable: {low} (the simulated "
                 f"{'class' if runs.has_stability else 'status'} decides, not a divergence "
                 "bound)")
    if runs.spectral is not None:
        lin = "; ".join(f"{C.controller_name(c)} {_hz(v['lowest_linear'])}"
                        for c, v in info.items())
        parts.append(f"lowest rate from which on ρ < 1 in every run: {lin}")
        dis = [(c, d) for c, v in info.items() for d in v["disagree"]]
        if dis:
            groups = {}  # (controller, rate, class) -> rho values, in order of appearance
            for c, (r, rho, k) in dis:
                groups.setdefault((c, r, k), []).append(rho)
            shown = []
            for (c, r, k), rhos in list(groups.items())[:8]:
                lo, hi = min(rhos), max(rhos)
                rr = f"ρ = {lo:.5g}" if lo == hi else f"ρ {lo:.5g}..{hi:.5g}"
                n = f"{len(rhos)} runs, " if len(rhos) > 1 else ""
                shown.append(f"{C.controller_name(c)} at {_tick(r)} Hz ({n}{rr}, "
                             f"{CLASS_LABEL.get(k, k)})")
            more = f" and {len(groups) - 8} more groups" if len(groups) > 8 else ""
            parts.append(f"linear (ρ < 1) and simulated (class stable) verdicts disagree in "
                         f"{len(dis)} run{'s' if len(dis) > 1 else ''}: "
                         f"{'; '.join(shown)}{more}")
        else:
            parts.append("linear and simulated verdicts agree in every run")
    if runs.axis_continuous.get(axis):
        bad = [C.controller_name(c) for c, v in info.items() if v["continuous"] is False]
        parts.append("continuous control: " + ("every run stable" if not bad
                                               else "not stable for " + ", ".join(bad)))
    return "; ".join(parts) + "."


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
                     f"Sweep of {a}: errors and tensions per controller (median over the "
                     "stable runs of the other axes, band min..max; open circle: limit cycle, "
                     "×: diverged" + ("; continuous control in its own panel at the right"
                                      if runs.axis_continuous.get(a) else "") + ").")
        na = runs.numeric_axes
        for i in range(len(na)):
            for j in range(i + 1, len(na)):
                for metric in HEAT_METRICS:
                    outs.add(heatmap_figure(runs, na[i], na[j], metric),
                             f"heatmap_{slug(na[i])}__{slug(na[j])}_{metric[0]}",
                             f"Heat map of {metric[1]} over {na[i]} × {na[j]} per controller "
                             f"(hatched: {NOT_STABLE_TEXT[runs.has_stability]}).")
        for a in na:
            if a.endswith("rate_hz"):
                fig, info = stability_figure(runs, a)
                outs.add(fig, f"stability_{slug(a)}", stability_caption(runs, a, info))
        for a in pose_axes(runs):
            outs.add(poses_figure(runs, a), f"poses_{slug(a)}",
                     f"Errors over the {len(set(runs.tab[a]))} values of {a}: max position and "
                     "rotation error of every stable run per controller, each controller's runs "
                     "sorted (log scale; the legend counts the runs that are not stable).")
        if not runs.numeric_axes and not pose_axes(runs):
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
