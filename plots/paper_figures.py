#!/usr/bin/python3
"""The paper's Figs. 4-7 from a study results folder (default results/paper).

Usage:
    /usr/bin/python3 plots/paper_figures.py [RESULTS_DIR] [--robot PATH] [--run-id N]
                                            [--instant-s T] [--out DIR]

Writes into DIR (default RESULTS_DIR), each as .png and .svg:
    fig4_path      desired path in 3-D inside the frame, the eight cables at one instant
    fig5_errors    the integrated controller's tracking errors per DOF (µm, deg) against time
    fig6_tensions  the cable tensions against time, with t_min
    fig7_norms     2-norm and ∞-norm of the errors per DOF for each controller (log scale)
and the section "paper_figures" of RESULTS_DIR/FIGURES.md (images with one-line captions).

Reads:
    RESULTS_DIR/runs.csv        columns run_id, controller, status
    RESULTS_DIR/norms.csv       columns group, controller, norm, stability (stable |
                                limit_cycle | diverged; older tables: status ok | diverged),
                                x_m, y_m, z_m, theta_x_deg, theta_y_deg, theta_z_deg (rows with
                                group == "base")
    RESULTS_DIR/logs/run_<id>.csv   of the integrated run (or --run-id): columns t_s, xd_m, yd_m,
                                zd_m, x_m, y_m, z_m, qw, qx, qy, qz, ex_m, ey_m, ez_m, erx_deg,
                                ery_deg, erz_deg, t1_N .. t<m>_N (m = number of cables)
    the robot JSON              frame.half_length_m/half_width_m/half_height_m,
                                cables[i].frame_anchor_m/platform_anchor_m, tension_N.min/max;
                                the study's own copy, RESULTS_DIR/inputs/base.json's "robot"
                                (a file in inputs/, checked against inputs.json's sha256, or
                                inline) unless --robot is given; missing or altered: an error.
A missing file or column: one line on stderr naming it, exit code 2, no image written.
"""

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.ticker import LogLocator, MaxNLocator  # noqa: E402

import common as C  # noqa: E402

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DOFS = ["x_m", "y_m", "z_m", "theta_x_deg", "theta_y_deg", "theta_z_deg"]
DOF_LABELS = ["x", "y", "z", "θx", "θy", "θz"]
LOG_ERR = ["ex_m", "ey_m", "ez_m", "erx_deg", "ery_deg", "erz_deg"]


# ---------------------------------------------------------------------------------------------
def find_robot(results, robot_arg):
    """The robot of the study in `results`: --robot, or the copy the study made in
    RESULTS_DIR/inputs/ (never another file, so a figure cannot draw the wrong robot)."""
    if robot_arg:
        return C.load_robot(C.require_file(robot_arg)), robot_arg
    return C.study_robot(results)


def pick_run(results, run_id):
    """The integrated run with a log (or --run-id): returns (run_id, log path)."""
    path = os.path.join(results, "runs.csv")
    _, runs = C.read_csv(path, ["run_id", "controller", "status"])
    ids = runs["run_id"]
    if run_id is not None:
        if str(run_id) not in ids:
            raise C.InputError(f"{C.display_path(path)}: no run with run_id {run_id}")
        cand = [str(run_id)]
    else:
        cand = [i for i, c in zip(ids, runs["controller"]) if c == "integrated"]
        if not cand:
            raise C.InputError(f"{C.display_path(path)}: column 'controller': no 'integrated' run")
    for i in cand:
        log = os.path.join(results, "logs", f"run_{i}.csv")
        if os.path.isfile(log):
            return i, log
    raise C.InputError(f"{C.display_path(os.path.join(results, 'logs', f'run_{cand[0]}.csv'))}: "
                       "file not found (the integrated run's time series)")


def load_log(path, n_cables):
    need = (["t_s", "xd_m", "yd_m", "zd_m", "x_m", "y_m", "z_m", "qw", "qx", "qy", "qz"]
            + LOG_ERR + [f"t{i + 1}_N" for i in range(n_cables)])
    _, table = C.read_csv(path, need)
    if C.nrows(table) < 2:
        raise C.InputError(f"{C.display_path(path)}: fewer than 2 rows")
    return {c: C.floats(table, c, path) for c in need}


# ---------------------------------------------------------------------------------------------
def box_edges(half):
    hx, hy, hz = half
    corners = np.array([[sx * hx, sy * hy, sz * hz] for sx in (-1, 1) for sy in (-1, 1)
                        for sz in (-1, 1)])
    edges = []
    for i in range(8):
        for j in range(i + 1, 8):
            if np.sum(np.abs(corners[i] - corners[j]) > 1e-12) == 1:
                edges.append((corners[i], corners[j]))
    return edges


def fig4_path(robot, log, instant_s, run_label):
    t = log["t_s"]
    if instant_s is None:
        instant_s = 0.5 * (t[0] + t[-1])
    k = int(np.argmin(np.abs(t - instant_s)))
    p = np.array([log["x_m"][k], log["y_m"][k], log["z_m"][k]])
    R = C.quat_to_matrix(log["qw"][k], log["qx"][k], log["qy"][k], log["qz"][k])
    b_world = p + robot["b"] @ R.T
    a = robot["a"]
    path = np.stack([log["xd_m"], log["yd_m"], log["zd_m"]], axis=1)

    fig = plt.figure(figsize=(11, 5.2))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    for e0, e1 in box_edges(robot["half"]):
        ax.plot(*zip(e0, e1), color="0.55", linewidth=0.8, linestyle="-")
    for i in range(len(a)):
        st = C.series_style(i)
        ax.plot([a[i, 0], b_world[i, 0]], [a[i, 1], b_world[i, 1]], [a[i, 2], b_world[i, 2]],
                color=st["color"], linestyle=st["linestyle"], linewidth=1.0)
        ax.scatter(*a[i], color=st["color"], marker=st["marker"], s=18, depthshade=False)
        ax.text(*(a[i] * 1.06), f"A{i + 1}", fontsize=7)
    _platform(ax, robot, p, R)
    ax.plot(path[:, 0], path[:, 1], path[:, 2], color="#c2410c", linewidth=1.6,
            label="desired path")
    ax.set_box_aspect(tuple(robot["half"]))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title(f"Frame, cables at t = {t[k]:.2f} s")
    ax.view_init(elev=22, azim=-58)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(5))
    handles = [Line2D([], [], color="#c2410c", linewidth=1.6, label="desired path"),
               Line2D([], [], color="0.55", linewidth=0.8, label="frame"),
               Line2D([], [], color="k", linewidth=1.0, linestyle="--",
                      label="cables A_i to B_i (actual pose)"),
               Line2D([], [], color="k", linewidth=0.9, label="platform")]
    ax.legend(handles=handles, loc="upper left", fontsize=7)

    ax2 = fig.add_subplot(1, 2, 2, projection="3d")
    ax2.plot(path[:, 0], path[:, 1], path[:, 2], color="#c2410c", linewidth=1.6,
             label="desired path")
    ax2.scatter(*path[0], color="k", marker="o", s=25, depthshade=False, label="start")
    ax2.scatter(*path[-1], color="k", marker="s", s=25, depthshade=False, label="end")
    ax2.scatter(*p, color="#1f5fa8", marker="D", s=25, depthshade=False,
                label=f"platform at t = {t[k]:.2f} s")
    span = np.ptp(path, axis=0)
    span = np.where(span < 1e-9, 1e-3, span)
    ax2.set_box_aspect(tuple(span / span.max()))
    ax2.set_xlabel("x (m)")
    ax2.set_ylabel("y (m)")
    ax2.set_zlabel("z (m)")
    ax2.set_title("Desired path (close-up)")
    ax2.legend(loc="upper left", fontsize=7)
    ax2.view_init(elev=22, azim=-58)
    for axis in (ax2.xaxis, ax2.yaxis, ax2.zaxis):
        axis.set_major_locator(MaxNLocator(5))
    fig.suptitle(f"Fig. 4  Desired path in the workspace ({run_label})")
    fig.subplots_adjust(left=0.0, right=0.96, bottom=0.02, top=0.86, wspace=0.05)
    return fig, t[k]


def _platform(ax, robot, p, R):
    """The platform drawn as the box through its anchors (axis-aligned in the body frame)."""
    b = robot["b"]
    lo, hi = b.min(axis=0), b.max(axis=0)
    if np.any(hi - lo < 1e-9):
        ax.scatter(*p, color="k", marker="D", s=20)
        return
    for e0, e1 in box_edges((hi - lo) / 2):
        c = (hi + lo) / 2
        w0, w1 = p + R @ (e0 + c), p + R @ (e1 + c)
        ax.plot(*zip(w0, w1), color="k", linewidth=0.9)


def fig5_errors(log, run_label):
    t = log["t_s"]
    fig, axes = plt.subplots(3, 2, figsize=(10, 7), sharex=True)
    every = max(1, len(t) // 12)
    for j in range(3):
        ax = axes[j, 0]
        ax.plot(t, log[LOG_ERR[j]] * 1e6, **C.series_style(j, markevery=every))
        ax.set_ylabel(f"e_{DOF_LABELS[j]} (µm)")
        ax = axes[j, 1]
        ax.plot(t, log[LOG_ERR[3 + j]], **C.series_style(3 + j, markevery=every))
        ax.set_ylabel(f"e_{DOF_LABELS[3 + j]} (deg)")
        for a in axes[j]:
            a.ticklabel_format(axis="y", style="sci", scilimits=(-3, 4), useMathText=True)
            a.axhline(0.0, color="0.5", linewidth=0.6)
    axes[0, 0].set_title("Position error")
    axes[0, 1].set_title("Orientation error")
    for a in axes[-1]:
        a.set_xlabel("time t (s)")
    fig.suptitle(f"Fig. 5  Tracking error of the {C.controller_name('integrated')} controller "
                 f"({run_label})")
    fig.tight_layout()
    return fig


def fig6_tensions(robot, log, run_label):
    t = log["t_s"]
    m = len(robot["a"])
    fig, (ax, axz) = plt.subplots(2, 1, figsize=(9, 7), sharex=True,
                                  gridspec_kw=dict(height_ratios=(2.2, 1)))
    every = max(1, len(t) // 10)
    t_min = robot["t_min"]
    lo = min(np.nanmin(log[f"t{i + 1}_N"]) for i in range(m))
    for a in (ax, axz):
        for i in range(m):
            st = C.series_style(i, markevery=(i * every // m, every))
            a.plot(t, log[f"t{i + 1}_N"], label=f"t{i + 1}", zorder=3, **st)
        a.axhline(t_min, color="0.6", linewidth=4.0, alpha=0.6, zorder=1,
                  label=f"t_min = {t_min:g} N")
        if lo < 0:
            a.axhline(0.0, color="0.3", linewidth=0.8)
    axz.set_ylim(min(lo, t_min) - 0.1 * t_min - 1.0, t_min + max(2.0, 0.5 * t_min))
    ax.set_ylabel("cable tension (N)")
    axz.set_ylabel("tension (N), near t_min")
    axz.set_xlabel("time t (s)")
    ax.set_title(f"Fig. 6  Actuator forces, {C.controller_name('integrated')} controller "
                 f"({run_label}); lowest {lo:.3g} N")
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, ncol=min(m + 1, 9), loc="lower center", frameon=False)
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    return fig


def load_norms(results):
    path = os.path.join(results, "norms.csv")
    header, tab = C.read_csv(path, ["group", "controller", "norm"] + DOFS)
    # newer tables carry the run's stability class (stable | limit_cycle | diverged), older
    # ones its status (ok | diverged); "ok" below stands for either good verdict
    if "stability" in header:
        verdict = ["ok" if v == "stable" else v.replace("_", " ") for v in tab["stability"]]
    elif "status" in header:
        verdict = tab["status"]
    else:
        raise C.InputError(f"{C.display_path(path)}: missing column 'stability' (or the older "
                           "'status')")
    rows = {}
    for i in range(C.nrows(tab)):
        if tab["group"][i] != "base":
            continue
        vals = []
        for d in DOFS:
            try:
                vals.append(C.to_float(tab[d][i]))
            except ValueError:
                raise C.InputError(f"{C.display_path(path)}: column '{d}': not a number: "
                                   f"'{tab[d][i]}'")
        rows[(tab["controller"][i], tab["norm"][i])] = (np.array(vals), verdict[i])
    if not rows:
        raise C.InputError(f"{C.display_path(path)}: column 'group': no rows with group 'base'")
    return rows


def fig7_norms(norms):
    ctrls = sorted({c for c, _ in norms}, key=C.controller_sort_key)
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.2))
    scale = np.array([1e6, 1e6, 1e6, 1, 1, 1])
    notes = []
    for r, (norm, nlabel) in enumerate((("2", "2-norm (RMS)"), ("inf", "∞-norm (max |e|)"))):
        for cidx, (sl, unit, title) in enumerate(((slice(0, 3), "µm", "position"),
                                                  (slice(3, 6), "deg", "orientation"))):
            ax = axes[r, cidx]
            n_dof = 3
            width = 0.8 / max(1, len(ctrls))
            for k, c in enumerate(ctrls):
                st = C.controller_style(c)
                if (c, norm) not in norms:
                    continue
                vals, status = norms[(c, norm)]
                v = (vals * scale)[sl]
                x = np.arange(n_dof) + (k - (len(ctrls) - 1) / 2) * width
                ok = np.isfinite(v) & (v > 0)
                label = C.controller_name(c) + ("" if status == "ok" else f" ({status})")
                ax.bar(x[ok], v[ok], width=width * 0.95, color=st["face"], edgecolor="k",
                       hatch=st["hatch"], linewidth=0.7, label=label)
                for xi, ok_i in zip(x, ok):
                    if not ok_i:
                        ax.text(xi, 0.02, "n/a", transform=ax.get_xaxis_transform(),
                                ha="center", fontsize=6, rotation=90)
                if status != "ok":
                    notes.append(f"{C.controller_name(c)}: {status}")
            ax.set_yscale("log")
            ax.yaxis.set_major_locator(LogLocator(base=10, numticks=15))
            ax.set_xticks(np.arange(n_dof))
            ax.set_xticklabels(DOF_LABELS[sl])
            ax.set_ylabel(f"{nlabel} ({unit})")
            ax.set_title(f"{nlabel}, {title} error")
            ax.grid(True, which="major", axis="y")
            ax.grid(False, axis="x")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), frameon=False)
    fig.suptitle("Fig. 7  Comparison of error norms between the control topologies (log scale)")
    fig.tight_layout(rect=(0, 0.05, 1, 0.97))
    return fig


# ---------------------------------------------------------------------------------------------
def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("results", nargs="?", default=os.path.join("results", "paper"),
                    help="study results folder (default results/paper)")
    ap.add_argument("--robot", help="robot JSON (default: from manifest.json)")
    ap.add_argument("--run-id", type=int, help="run whose log is plotted (default: integrated)")
    ap.add_argument("--instant-s", type=float, help="time of the cables in Fig. 4 (default: "
                    "middle of the log)")
    ap.add_argument("--out", help="output folder (default: RESULTS_DIR)")
    args = ap.parse_args(argv)
    results = args.results
    if not os.path.isdir(results):
        raise C.InputError(f"{C.display_path(results)}: results folder not found")
    out_dir = args.out or results

    # Load and check every input before drawing anything.
    robot, robot_path = find_robot(results, args.robot)
    run_id, log_path = pick_run(results, args.run_id)
    log = load_log(log_path, len(robot["a"]))
    norms = load_norms(results)

    label = f"run {run_id}"
    outs = C.Outputs(out_dir)
    f4, t_inst = fig4_path(robot, log, args.instant_s, label)
    outs.add(f4, "fig4_path", f"Fig. 4: desired path inside the frame, with the "
             f"{len(robot['a'])} cables at t = {t_inst:.2f} s of {label} (actual pose).")
    outs.add(fig5_errors(log, label), "fig5_errors",
             f"Fig. 5: tracking errors of the Integrated (cascade) controller per DOF, "
             f"position in µm, orientation in deg ({label}).")
    outs.add(fig6_tensions(robot, log, label), "fig6_tensions",
             f"Fig. 6: cable tensions of the Integrated (cascade) controller against time, with "
             f"t_min = {robot['t_min']:g} N ({label}).")
    outs.add(fig7_norms(norms), "fig7_norms",
             "Fig. 7: 2-norm and ∞-norm of the tracking errors per DOF for each controller "
             "(base group, log scale).")
    written = outs.commit()
    md = C.write_figures_md(out_dir, "paper_figures", "Paper figures (plots/paper_figures.py)",
                            outs.figures)
    for w in written:
        print(os.path.join(out_dir, w))
    print(md)
    return 0


if __name__ == "__main__":
    C.main_guard(main)
