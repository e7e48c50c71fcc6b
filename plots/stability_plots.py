#!/usr/bin/python3
"""Plots of the sampled-data stability analysis and of the realistic-rate studies.

Usage:
    /usr/bin/python3 plots/stability_plots.py DIR
    /usr/bin/python3 plots/stability_plots.py --realistic HELIX_DIR [POSES_DIR]

DIR mode reads DIR/stability.json (`cdpr stability SCENARIO --out DIR`) and writes into DIR,
each as .png and .svg, and the section "stability_plots" of DIR/FIGURES.md:
    stability_curve   spectral radius of the linearised one-period map against the control
                      rate, one line per controller, rho = 1, each controller's boundary
                      (min_stable_rate_hz) marked and the simulated classes at 0.95x and
                      1.05x of it in the legend; log x and log y
    stability_map     gain scale x rate heat map of the spectral radius, one panel per
                      controller; log10(rho) on a diverging colormap centred at rho = 1 (blue
                      stable, red unstable), the boundary min_stable_rate_hz per gain scale as
                      a black line and the paper's gains (scale 1) marked
Reads (stability.json): controllers[] with controller, min_stable_rate_hz (null if none),
curve[] {rate_hz, spectral_radius}, map {rates_hz[], rows[] {gain_scale, spectral_radius[]
(one per rate, null where not computed), min_stable_rate_hz}}; optional: found,
spectral_radius_above/below, simulated_below/above {rate_hz, class}, unstable_mode {dof,
frequency_hz, modulus}, continuous {max_real_part_per_s, rk4_max_step_s}.

--realistic mode reads HELIX_DIR/runs.csv (a study over a rate axis "*rate_hz" and
controller.type on one trajectory) and optionally POSES_DIR/runs.csv (the same at many start
poses: every other axis is a pose), and writes into HELIX_DIR, with the section
"stability_plots_realistic" of HELIX_DIR/FIGURES.md:
    realistic_helix   grouped bars of max position (µm) and max rotation error (deg) per
                      controller at each rate; runs that are not stable are marked
    realistic_poses   the same for the poses study: the bar is the median over the poses whose
                      run is stable, the whisker their interquartile range, and the number of
                      poses that are not stable is written over the bar
    ranking.md, ranking.csv
                      per rate: integrated / IDC ratio of max position and max rotation error
                      on the helix (when both runs are stable), and over the poses where both
                      runs are stable the median ratio and the fraction of poses with
                      integrated < IDC
runs.csv columns: run_id, <axes>, controller, status, max_position_m, max_rotation_deg and
optionally stability (stable | limit_cycle | diverged; without it: status ok -> stable).

A missing file, field or column: one line on stderr naming it, exit code 2, nothing written.
"""

import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.colors import TwoSlopeNorm  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

import common as C  # noqa: E402

CLASSES = C.STABILITY_CLASSES
CLASS_LABEL = {"stable": "stable", "limit_cycle": "limit cycle", "diverged": "diverged",
               "failed": "failed"}
CONTINUOUS_TEXT = "continuous"
RHO_CMAP = "RdBu_r"


# ---------------------------------------------------------------------------------------------
# stability.json
def _field(obj, key, where, path, kind=None):
    """obj[key] with an InputError naming the file and the field path (e.g.
    "controllers[2].curve[0].rate_hz") when absent or of the wrong kind."""
    name = f"{where}.{key}" if where else key
    if not isinstance(obj, dict) or key not in obj:
        raise C.InputError(f"{C.display_path(path)}: missing field '{name}'")
    v = obj[key]
    if kind == "list" and not isinstance(v, list):
        raise C.InputError(f"{C.display_path(path)}: field '{name}': expected an array")
    if kind == "number" and not _is_number(v):
        raise C.InputError(f"{C.display_path(path)}: field '{name}': expected a number")
    if kind == "number?" and v is not None and not _is_number(v):
        raise C.InputError(f"{C.display_path(path)}: field '{name}': expected a number or null")
    return v


def _is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _num(v):
    return float(v) if _is_number(v) else math.nan


def load_stability(path):
    """The fields the figures need, checked: [{controller, min_rate, curve, map, ...}]."""
    d = C.read_json(path)
    ctrls = _field(d, "controllers", "", path, "list")
    if not ctrls:
        raise C.InputError(f"{C.display_path(path)}: field 'controllers': empty array")
    out = []
    for k, c in enumerate(ctrls):
        w = f"controllers[{k}]"
        name = _field(c, "controller", w, path)
        low = _field(c, "min_stable_rate_hz", w, path, "number?")
        curve = _field(c, "curve", w, path, "list")
        pts = []
        for j, p in enumerate(curve):
            pts.append((float(_field(p, "rate_hz", f"{w}.curve[{j}]", path, "number")),
                        _num(_field(p, "spectral_radius", f"{w}.curve[{j}]", path, "number?"))))
        m = _field(c, "map", w, path)
        rates = [float(_field({"r": r}, "r", "", path, "number"))
                 for r in _field(m, "rates_hz", f"{w}.map", path, "list")]
        rows = []
        for j, r in enumerate(_field(m, "rows", f"{w}.map", path, "list")):
            wr = f"{w}.map.rows[{j}]"
            g = float(_field(r, "gain_scale", wr, path, "number"))
            rho = _field(r, "spectral_radius", wr, path, "list")
            if len(rho) != len(rates):
                raise C.InputError(f"{C.display_path(path)}: field '{wr}.spectral_radius': "
                                   f"{len(rho)} values for {len(rates)} rates_hz")
            lo = _field(r, "min_stable_rate_hz", wr, path, "number?")
            rows.append((g, [_num(x) for x in rho], _num(lo)))
        rows.sort(key=lambda r: r[0])
        out.append(dict(controller=name, min_rate=_num(low), curve=sorted(pts),
                        map_rates=rates, map_rows=rows,
                        found=c.get("found", low is not None),
                        gain_scale=_num(c.get("gain_scale", 1.0)),
                        rho_above=_num(c.get("spectral_radius_above")),
                        rho_below=_num(c.get("spectral_radius_below")),
                        sim_below=c.get("simulated_below") or {},
                        sim_above=c.get("simulated_above") or {},
                        mode=c.get("unstable_mode") or {},
                        continuous=c.get("continuous") or {}))
    out.sort(key=lambda c: C.controller_sort_key(c["controller"]))
    return d, out


def _khz(v):
    return f"{v / 1e3:.3g} kHz" if np.isfinite(v) else "none"


def _sim_text(c):
    parts = []
    for key, f in (("sim_below", "0.95×"), ("sim_above", "1.05×")):
        s = c[key]
        if isinstance(s, dict) and "class" in s:
            parts.append(f"{f}: {CLASS_LABEL.get(s['class'], s['class'])}")
    return ", ".join(parts)


def curve_figure(ctrls):
    fig, ax = plt.subplots(figsize=(8.5, 5.2))
    for c in ctrls:
        st = C.controller_style(c["controller"])
        r = [p[0] for p in c["curve"] if np.isfinite(p[1])]
        y = [p[1] for p in c["curve"] if np.isfinite(p[1])]
        sim = _sim_text(c)
        label = (f"{C.controller_name(c['controller'])}: boundary {_khz(c['min_rate'])}"
                 + (f" (simulated {sim})" if sim else ""))
        ax.plot(r, y, color=st["color"], linestyle=st["linestyle"], marker=st["marker"],
                markersize=3.5, label=label)
        if np.isfinite(c["min_rate"]):
            ax.axvline(c["min_rate"], color=st["color"], linestyle=st["linestyle"],
                       linewidth=0.8, alpha=0.7)
            rho = c["rho_above"] if np.isfinite(c["rho_above"]) else 1.0
            ax.plot([c["min_rate"]], [rho], linestyle="none", marker="*", markersize=11,
                    markerfacecolor=st["color"], markeredgecolor="k", markeredgewidth=0.6)
    ax.axhline(1.0, color="#b91c1c", linewidth=1.1)
    ax.text(0.005, 1.0, " ρ = 1", color="#b91c1c", fontsize=8, va="bottom",
            transform=ax.get_yaxis_transform())
    ax.set_xscale("log")
    vals = [p[1] for c in ctrls for p in c["curve"] if np.isfinite(p[1]) and p[1] > 0]
    if vals and C.decades(vals) > 0.3:
        ax.set_yscale("log")
    ax.set_xlabel("control rate (Hz)")
    ax.set_ylabel("spectral radius ρ of the one-period map (-)")
    ax.set_title("Linearised sampled-data stability (ρ < 1 stable; ★ and vertical lines: "
                 "lowest stable rate)")
    ax.legend(loc="upper right", fontsize=7.5)
    fig.tight_layout()
    return fig


def _geom_edges(v):
    """Cell edges of log-spaced centres (geometric midpoints)."""
    v = np.log10(np.asarray(v, dtype=float))
    if len(v) == 1:
        e = np.array([v[0] - 0.5, v[0] + 0.5])
    else:
        mid = (v[1:] + v[:-1]) / 2
        e = np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])
    return 10.0 ** e


def map_figure(ctrls):
    grids = []
    for c in ctrls:
        g = np.array([row[1] for row in c["map_rows"]], dtype=float)
        g = np.where(g > 0, g, np.nan)
        grids.append(np.log10(g))
    finite = np.concatenate([g[np.isfinite(g)] for g in grids]) if grids else np.array([])
    # centred at log10(rho) = 0: the stable side spans its own (small) range, the unstable
    # side its own, so both are readable
    lo = min(float(finite.min()) if finite.size else -1e-3, -1e-4)
    hi = max(float(finite.max()) if finite.size else 1e-3, 1e-4)
    norm = TwoSlopeNorm(vmin=lo, vcenter=0.0, vmax=hi)
    n = len(ctrls)
    ncol = min(n, 2)
    nrow = int(math.ceil(n / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(5.0 * ncol + 2.2, 3.9 * nrow + 1.6),
                             squeeze=False)
    mesh = None
    for k, (c, g) in enumerate(zip(ctrls, grids)):
        ax = axes.flat[k]
        ax.grid(False)
        rates = c["map_rates"]
        scales = [row[0] for row in c["map_rows"]]
        if not rates or not scales:
            ax.set_title(f"{C.controller_name(c['controller'])}: empty map")
            continue
        ex, ey = _geom_edges(rates), _geom_edges(scales)
        ax.set_facecolor("0.8")
        mesh = ax.pcolormesh(ex, ey, np.ma.masked_invalid(g), cmap=RHO_CMAP, norm=norm,
                             shading="flat")
        ax.set_xscale("log")
        ax.set_yscale("log")
        bx = [row[2] for row in c["map_rows"] if np.isfinite(row[2])]
        by = [row[0] for row in c["map_rows"] if np.isfinite(row[2])]
        ax.plot(bx, by, color="k", linewidth=1.6, marker="o", markersize=3.5,
                label="boundary (min_stable_rate_hz)")
        if ey[0] <= 1.0 <= ey[-1]:
            ax.axhline(1.0, color="k", linestyle=":", linewidth=1.0)
            if np.isfinite(c["min_rate"]) and abs(c["gain_scale"] - 1.0) < 1e-12:
                ax.plot([c["min_rate"]], [1.0], linestyle="none", marker="*", markersize=13,
                        markerfacecolor="#facc15", markeredgecolor="k", markeredgewidth=0.7)
        ax.set_xlim(ex[0], ex[-1])
        ax.set_ylim(ey[0], ey[-1])
        ax.set_xlabel("control rate (Hz)")
        ax.set_ylabel("gain scale (-)")
        ax.set_title(f"{C.controller_name(c['controller'])} (paper's gains: "
                     f"{_khz(c['min_rate'])})", fontsize=9)
    for k in range(n, nrow * ncol):
        axes.flat[k].set_visible(False)
    w, h = fig.get_size_inches()
    bottom, top = 1.1 / h, 1 - 0.6 / h
    fig.subplots_adjust(left=0.8 / w, right=1 - 1.5 / w, bottom=bottom, top=top, wspace=0.35,
                        hspace=0.5 if nrow > 1 else 0.2)
    cax = fig.add_axes([1 - 1.25 / w, bottom, 0.18 / w, top - bottom])
    cax.grid(False)
    if mesh is not None:
        cb = fig.colorbar(mesh, cax=cax)
        cb.set_ticks(_rho_ticks(lo, hi))
        cb.set_ticklabels([f"{10 ** t:.6g}" for t in _rho_ticks(lo, hi)])
        cb.set_label("spectral radius ρ (log scale, centred at 1)")
    legend = [Line2D([], [], color="k", linewidth=1.6, marker="o", markersize=3.5,
                     label="lowest stable rate per gain scale"),
              Line2D([], [], color="k", linestyle=":", label="paper's gains (scale 1)"),
              Line2D([], [], linestyle="none", marker="*", markersize=11,
                     markerfacecolor="#facc15", markeredgecolor="k",
                     label="boundary at the paper's gains"),
              Patch(facecolor="0.8", edgecolor="0.5", label="not computed")]
    fig.legend(handles=legend, loc="lower center", ncol=len(legend), frameon=False, fontsize=8)
    fig.suptitle("Stability map: spectral radius over gain scale × control rate "
                 "(blue ρ < 1 stable, red ρ > 1)")
    return fig


def _rho_ticks(lo, hi):
    """Colour-bar ticks (log10 rho) at round values of rho, at most 4 on each side of 1."""
    below = [0.999, 0.998, 0.995, 0.99, 0.98, 0.95, 0.9, 0.8, 0.5, 0.2, 0.1, 0.01]
    above = [1.01, 1.1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 1e4]
    neg = [math.log10(v) for v in below if math.log10(v) >= lo]
    pos = [math.log10(v) for v in above if math.log10(v) <= hi]
    neg = neg[::max(1, int(math.ceil(len(neg) / 4)))]
    pos = pos[::-1][::max(1, int(math.ceil(len(pos) / 4)))][::-1]
    return sorted(neg) + [0.0] + pos


def stability_main(folder):
    if not os.path.isdir(folder):
        raise C.InputError(f"{C.display_path(folder)}: folder not found")
    path = os.path.join(folder, "stability.json")
    d, ctrls = load_stability(path)
    outs = C.Outputs(folder)
    bounds = "; ".join(f"{C.controller_name(c['controller'])} {_khz(c['min_rate'])}"
                       + (f" (simulated {_sim_text(c)})" if _sim_text(c) else "")
                       for c in ctrls)
    scen = d.get("scenario", "")
    outs.add(curve_figure(ctrls), "stability_curve",
             "Spectral radius of the linearised one-period sampled-data map against the "
             f"control rate{' for ' + scen if scen else ''}, ρ = 1 in red; lowest stable rate: "
             f"{bounds}.")
    outs.add(map_figure(ctrls), "stability_map",
             "Stability map: spectral radius over gain scale × control rate per controller "
             "(log colour centred at ρ = 1), the lowest stable rate per gain scale (black) and "
             "the paper's gains (scale 1, dotted; ★ its boundary).")
    written = outs.commit()
    md = C.write_figures_md(folder, "stability_plots",
                            "Sampled-data stability (plots/stability_plots.py)", outs.figures)
    return [os.path.join(folder, w) for w in written] + [md]


# ---------------------------------------------------------------------------------------------
# Realistic-rate studies
REAL_REQUIRED = ["run_id", "controller", "status", "max_position_m", "max_rotation_deg"]
REAL_METRICS = [("max_position_m", "max position error (µm)", 1e6),
                ("max_rotation_deg", "max rotation error (deg)", 1.0)]


class Study:
    """runs.csv of a realistic-rate study: rate axis, the other axes (a pose), class per run."""

    def __init__(self, folder):
        path = os.path.join(folder, "runs.csv")
        self.path = path
        header, tab = C.read_csv(path, REAL_REQUIRED)
        i0, i1 = header.index("run_id"), header.index("controller")
        axes = header[i0 + 1:i1]
        rate_axes = [a for a in axes if a.endswith("rate_hz")]
        if not rate_axes:
            raise C.InputError(f"{C.display_path(path)}: missing column '*rate_hz' (a rate "
                               "axis between run_id and controller)")
        self.rate_axis = rate_axes[0]
        self.other_axes = [a for a in axes if a not in (self.rate_axis, "controller.type")]
        self.n = C.nrows(tab)
        self.controller = tab["controller"]
        self.rate_text = tab[self.rate_axis]
        for i, v in enumerate(self.rate_text):
            if v != CONTINUOUS_TEXT and not C.is_numeric_column([v]):
                raise C.InputError(f"{C.display_path(path)}: line {i + 2}: column "
                                   f"'{self.rate_axis}': not a number or '{CONTINUOUS_TEXT}': "
                                   f"'{v}'")
        self.pose = [tuple(tab[a][i] for a in self.other_axes) for i in range(self.n)]
        self.has_stability = "stability" in header
        self.cls = C.run_classes(header, tab, path)
        self.metric = {m: C.floats(tab, m, path) for m, _, _ in REAL_METRICS}
        self.controllers = sorted(set(self.controller), key=C.controller_sort_key)
        self.rates = sorted(set(self.rate_text), key=_rate_key)
        if self.n == 0:
            raise C.InputError(f"{C.display_path(path)}: no rows")

    def select(self, c, rate):
        return [i for i in range(self.n) if self.controller[i] == c and self.rate_text[i] == rate]


def _rate_key(text):
    return (1, 0.0) if text == CONTINUOUS_TEXT else (0, float(text))


def _rate_label(text):
    if text == CONTINUOUS_TEXT:
        return CONTINUOUS_TEXT
    v = float(text)
    return f"{v / 1e3:g} kHz" if v >= 1e3 else f"{v:g} Hz"


def bars_figure(study, poses):
    """Grouped bars: rates on x, one bar per controller; helix (one run per bar) or poses
    (median over stable poses, IQR whisker, count of not-stable poses above)."""
    ctrls = study.controllers
    rates = study.rates
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.0))
    width = 0.8 / max(len(ctrls), 1)
    seen = set()
    for p, (m, label, scale) in enumerate(REAL_METRICS):
        ax = axes[p]
        tops = []
        for k, c in enumerate(ctrls):
            st = C.controller_style(c)
            for j, r in enumerate(rates):
                x = j - 0.4 + width * (k + 0.5)
                sel = study.select(c, r)
                if not sel:
                    continue
                good = [study.metric[m][i] * scale for i in sel
                        if study.cls[i] == "stable" and np.isfinite(study.metric[m][i])]
                bad = [i for i in sel if study.cls[i] != "stable"]
                if poses:
                    if good:
                        med = float(np.median(good))
                        q1, q3 = np.percentile(good, [25, 75])
                        ax.bar(x, med, width, color=st["face"], edgecolor=st["color"],
                               hatch=st["hatch"] or None, linewidth=0.8)
                        ax.errorbar([x], [med], yerr=[[med - q1], [q3 - med]], color="k",
                                    linewidth=0.9, capsize=2)
                        tops.append(q3)
                        tops.append(med)
                    if bad:
                        seen.add("poses")
                        ax.text(x, 0.985, f"{len(bad)}✗", transform=ax.get_xaxis_transform(),
                                ha="center", va="top", fontsize=7, color="#b91c1c")
                else:
                    i = sel[0]
                    v = study.metric[m][i] * scale
                    cls = study.cls[i]
                    if np.isfinite(v):
                        ax.bar(x, v, width, color=st["face"] if cls == "stable" else "white",
                               edgecolor=st["color"] if cls == "stable" else "#b91c1c",
                               hatch=st["hatch"] or None, linewidth=0.8 if cls == "stable"
                               else 1.6, linestyle="-" if cls == "stable" else "--")
                        tops.append(v)
                    if cls != "stable":
                        seen.add(cls)
                        ax.text(x, v if np.isfinite(v) else 0.5,
                                "×" if cls == "diverged" else "○",
                                transform=ax.transData if np.isfinite(v)
                                else ax.get_xaxis_transform(),
                                ha="center", va="bottom", fontsize=10, color="#b91c1c")
        pos = [t for t in tops if np.isfinite(t) and t > 0]
        if pos and C.decades(pos) > 1.0:
            ax.set_yscale("log")
        lo, hi = ax.get_ylim()
        if ax.get_yscale() == "log":
            ax.set_ylim(lo, hi * (hi / lo) ** 0.15)
        else:
            ax.set_ylim(0, hi * 1.15)
        ax.set_xticks(range(len(rates)))
        ax.set_xticklabels([_rate_label(r) for r in rates])
        ax.set_xlabel("control rate")
        ax.set_ylabel(label)
        ax.set_title(label.split(" (")[0])
        ax.grid(False, axis="x")
    handles = [Patch(facecolor=C.controller_style(c)["face"],
                     edgecolor=C.controller_style(c)["color"],
                     hatch=C.controller_style(c)["hatch"] or None,
                     label=C.controller_name(c)) for c in ctrls]
    if "limit_cycle" in seen:
        handles.append(Line2D([], [], linestyle="none", marker="$○$", color="#b91c1c",
                              label="limit cycle (dashed bar)"))
    if "diverged" in seen:
        handles.append(Line2D([], [], linestyle="none", marker="$×$", color="#b91c1c",
                              label="diverged (dashed bar)"))
    if "poses" in seen:
        handles.append(Line2D([], [], linestyle="none", marker="$n✗$", markersize=12,
                              color="#b91c1c", label="n poses not stable"))
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), frameon=False)
    if poses:
        npose = len(set(study.pose))
        fig.suptitle(f"Realistic rates at {npose} start poses: median over the poses whose run "
                     "is stable (whisker: interquartile range)")
    else:
        fig.suptitle("Realistic rates on the helix: one run per bar")
    fig.tight_layout(rect=(0, 0.07, 1, 0.95))
    return fig


def _ratio(a, b):
    return a / b if np.isfinite(a) and np.isfinite(b) and b > 0 else math.nan


def ranking(helix, poses):
    """Rows per rate: helix ratios (both runs stable) and pose statistics."""
    rows = []
    rates = sorted(set(helix.rates) | (set(poses.rates) if poses else set()), key=_rate_key)
    for r in rates:
        row = {"rate_hz": r}
        hi, hd = helix.select("integrated", r), helix.select("idc", r)
        row["helix_integrated_class"] = helix.cls[hi[0]] if hi else ""
        row["helix_idc_class"] = helix.cls[hd[0]] if hd else ""
        both = bool(hi and hd) and helix.cls[hi[0]] == "stable" and helix.cls[hd[0]] == "stable"
        for m, short in (("max_position_m", "position"), ("max_rotation_deg", "rotation")):
            row[f"helix_ratio_max_{short}"] = (_ratio(helix.metric[m][hi[0]],
                                                      helix.metric[m][hd[0]])
                                               if both else math.nan)
        if poses is not None:
            pi = {poses.pose[i]: i for i in poses.select("integrated", r)}
            pd = {poses.pose[i]: i for i in poses.select("idc", r)}
            common = sorted(set(pi) & set(pd))
            pairs = [(pi[k], pd[k]) for k in common
                     if poses.cls[pi[k]] == "stable" and poses.cls[pd[k]] == "stable"]
            row["poses_total"] = len(common)
            row["poses_both_stable"] = len(pairs)
            for m, short in (("max_position_m", "position"), ("max_rotation_deg", "rotation")):
                q = [_ratio(poses.metric[m][a], poses.metric[m][b]) for a, b in pairs]
                q = [x for x in q if np.isfinite(x)]
                row[f"poses_median_ratio_max_{short}"] = float(np.median(q)) if q else math.nan
                row[f"poses_fraction_integrated_below_idc_{short}"] = (
                    sum(x < 1 for x in q) / len(q) if q else math.nan)
        rows.append(row)
    return rows


RANK_COLUMNS = ["rate_hz", "helix_integrated_class", "helix_idc_class",
                "helix_ratio_max_position", "helix_ratio_max_rotation", "poses_total",
                "poses_both_stable", "poses_median_ratio_max_position",
                "poses_median_ratio_max_rotation",
                "poses_fraction_integrated_below_idc_position",
                "poses_fraction_integrated_below_idc_rotation"]


def _cell(v):
    if isinstance(v, float):
        return "" if not np.isfinite(v) else f"{v:.6g}"
    return str(v)


def ranking_csv(rows, with_poses):
    cols = [c for c in RANK_COLUMNS if with_poses or not c.startswith("poses_")]
    lines = [",".join(cols)]
    for r in rows:
        lines.append(",".join(_cell(r.get(c, "")) for c in cols))
    return "\n".join(lines) + "\n"


def _fmt(v, pct=False):
    if not isinstance(v, float) or not np.isfinite(v):
        return "–"
    return f"{100 * v:.0f} %" if pct else f"{v:.3g}"


def _verdict(v):
    if not isinstance(v, float) or not np.isfinite(v):
        return "–"
    return "yes" if v < 1 else "no"


def ranking_md(rows, helix, poses, helix_dir, poses_dir):
    out = ["# Does the paper's ranking (integrated below IDC) survive at real rates?", "",
           "Generated by plots/stability_plots.py --realistic; do not edit by hand.", "",
           f"Ratio = integrated / IDC of the maximum error over the run (< 1: integrated "
           f"better). Helix: `{os.path.basename(os.path.normpath(helix_dir))}/runs.csv`, a "
           "ratio only when both runs are stable."]
    if poses is not None:
        out[-1] += (f" Poses: `{os.path.basename(os.path.normpath(poses_dir))}/runs.csv`, only "
                    "the poses where both runs are stable.")
    out += ["", "| rate | helix classes (integrated / IDC) | helix ratio max position | "
            "helix ratio max rotation |"
            + (" poses both stable | median ratio max position | median ratio max rotation | "
               "integrated < IDC, position | integrated < IDC, rotation |" if poses else ""),
            "| --- | --- | ---: | ---: |" + (" ---: | ---: | ---: | ---: | ---: |" if poses
                                            else "")]
    for r in rows:
        ci = CLASS_LABEL.get(r["helix_integrated_class"], "–")
        cd = CLASS_LABEL.get(r["helix_idc_class"], "–")
        line = (f"| {_rate_label(r['rate_hz'])} | {ci} / {cd} | "
                f"{_fmt(r['helix_ratio_max_position'])} | {_fmt(r['helix_ratio_max_rotation'])} |")
        if poses is not None:
            line += (f" {r['poses_both_stable']} of {r['poses_total']} | "
                     f"{_fmt(r['poses_median_ratio_max_position'])} | "
                     f"{_fmt(r['poses_median_ratio_max_rotation'])} | "
                     f"{_fmt(r['poses_fraction_integrated_below_idc_position'], True)} | "
                     f"{_fmt(r['poses_fraction_integrated_below_idc_rotation'], True)} |")
        out.append(line)
    out += ["", "Integrated below IDC on the helix (position / rotation):"]
    for r in rows:
        out.append(f"- {_rate_label(r['rate_hz'])}: {_verdict(r['helix_ratio_max_position'])} / "
                   f"{_verdict(r['helix_ratio_max_rotation'])}")
    return "\n".join(out) + "\n"


def realistic_main(helix_dir, poses_dir):
    for d in [helix_dir] + ([poses_dir] if poses_dir else []):
        if not os.path.isdir(d):
            raise C.InputError(f"{C.display_path(d)}: results folder not found")
    helix = Study(helix_dir)
    poses = Study(poses_dir) if poses_dir else None
    for s in [helix] + ([poses] if poses else []):
        for c in ("integrated", "idc"):
            if c not in s.controllers:
                raise C.InputError(f"{C.display_path(s.path)}: column 'controller': no "
                                   f"'{c}' run (the ranking compares integrated and idc)")
    rows = ranking(helix, poses)
    outs = C.Outputs(helix_dir)
    outs.add(bars_figure(helix, False), "realistic_helix",
             "Max position and rotation error per controller at each control rate on the "
             "helix (dashed red bar with ○: limit cycle, ×: diverged).")
    if poses is not None:
        outs.add(bars_figure(poses, True), "realistic_poses",
                 f"Max position and rotation error per controller at each rate over "
                 f"{len(set(poses.pose))} start poses: median over the poses whose run is "
                 "stable, whisker the interquartile range, n✗ the poses that are not stable.")
    csv_text = ranking_csv(rows, poses is not None)
    md_text = ranking_md(rows, helix, poses, helix_dir, poses_dir)
    written = outs.commit()
    C.write_atomic(os.path.join(helix_dir, "ranking.csv"), csv_text)
    C.write_atomic(os.path.join(helix_dir, "ranking.md"), md_text)
    md = C.write_figures_md(helix_dir, "stability_plots_realistic",
                            "Realistic rates (plots/stability_plots.py --realistic)",
                            outs.figures)
    return ([os.path.join(helix_dir, w) for w in written]
            + [os.path.join(helix_dir, "ranking.csv"), os.path.join(helix_dir, "ranking.md"), md])


# ---------------------------------------------------------------------------------------------
def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir", nargs="?", help="folder with stability.json (cdpr stability --out)")
    ap.add_argument("--realistic", nargs="+", metavar=("HELIX_DIR", "POSES_DIR"),
                    help="realistic-rate study folders: the helix study and optionally the "
                         "poses study")
    args = ap.parse_args(argv)
    if args.realistic:
        if len(args.realistic) > 2:
            ap.error("--realistic takes HELIX_DIR and at most one POSES_DIR")
        if args.dir:
            ap.error("give either DIR or --realistic")
        written = realistic_main(args.realistic[0],
                                 args.realistic[1] if len(args.realistic) > 1 else None)
    elif args.dir:
        written = stability_main(args.dir)
    else:
        ap.error("give DIR or --realistic HELIX_DIR [POSES_DIR]")
    for w in written:
        print(w)
    return 0


if __name__ == "__main__":
    C.main_guard(main)
