#!/usr/bin/python3
"""The whole-loop stability validation: figure and report.

Usage:
    /usr/bin/python3 plots/whole_loop_plots.py DIR

Reads DIR/validation.json (`cdpr stability-validate SCENARIO --out DIR`) and writes into DIR:
    boundary_vs_bandwidth.png, .svg
                  the boundary gain scale s* of the linearised whole loop against the velocity
                  filter's bandwidth of the forward-kinematics estimator, one panel per
                  controller, one line per drive and rate; the true pose at the right edge
                  ("true"); a hollow marker where the simulations at 0.95 s* and 1.05 s* did not
                  bracket the boundary
    REPORT.md     what was run, the agreement count, the table of every combination, the rows
                  without a boundary and the disagreements with their reasons
validation.json: rows[] with controller, estimator, velocity_bandwidth_hz (null: true pose),
drive, rate_hz, outcome ("boundary", "stable at every scale", "unstable at every scale",
"refused: ..."), and for a boundary boundary_gain_scale, rho_at_0.95, rho_at_1.05,
loop_states, agrees, marginal, sim_below / sim_above {stable, class, early, late, periods}.
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
matplotlib.rcParams["svg.hashsalt"] = "cdpr"  # reproducible SVG ids
import matplotlib.pyplot as plt  # noqa: E402


def fail(path, what):
    sys.exit(f"whole_loop_plots.py: {path}: {what}")


def load(folder):
    path = os.path.join(folder, "validation.json")
    try:
        with open(path, encoding="utf-8") as f:
            doc = json.load(f)
    except OSError as e:
        fail(path, f"cannot read ({e.strerror}); expected the output of cdpr stability-validate")
    except json.JSONDecodeError as e:
        fail(path, f"not JSON ({e.msg} at line {e.lineno})")
    rows = doc.get("rows")
    if not isinstance(rows, list):
        fail(path, "rows: expected a list of combinations")
    for i, r in enumerate(rows):
        for key in ("controller", "estimator", "drive", "rate_hz", "outcome"):
            if key not in r:
                fail(path, f"rows[{i}].{key}: missing")
    return doc, path


def figure(rows, folder):
    ctrls = list(dict.fromkeys(r["controller"] for r in rows))
    bws = sorted({r["velocity_bandwidth_hz"] for r in rows if r.get("velocity_bandwidth_hz")})
    true_x = (max(bws) * 2.0) if bws else 1.0
    ncol = min(4, len(ctrls))
    nrow = (len(ctrls) + ncol - 1) // ncol
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.6 * ncol, 3.0 * nrow), squeeze=False,
                             sharey=True)
    series = sorted({(r["drive"], r["rate_hz"]) for r in rows})
    styles = {d: s for d, s in zip(sorted({d for d, _ in series}), ("-", "--", ":"))}
    rates = sorted({rt for _, rt in series})
    colours = {rt: plt.cm.viridis(i / max(1, len(rates) - 1)) for i, rt in enumerate(rates)}
    for k, c in enumerate(ctrls):
        ax = axes[k // ncol][k % ncol]
        for drive, rate in series:
            pts = [r for r in rows if r["controller"] == c and r["drive"] == drive
                   and r["rate_hz"] == rate and r["outcome"] == "boundary"]
            pts.sort(key=lambda r: r.get("velocity_bandwidth_hz") or true_x)
            xs = [r.get("velocity_bandwidth_hz") or true_x for r in pts]
            ys = [r["boundary_gain_scale"] for r in pts]
            if not xs:
                continue
            ax.plot(xs, ys, styles[drive], color=colours[rate], lw=1.2,
                    label=f"{drive}, {rate / 1000:g} kHz")
            for x, y, r in zip(xs, ys, pts):
                ax.plot([x], [y], "o", color=colours[rate], ms=4,
                        mfc=colours[rate] if r["agrees"] else "white")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(c, fontsize=9)
        ticks = bws + [true_x]
        ax.set_xticks(ticks)
        ax.set_xticklabels([f"{b:g}" for b in bws] + ["true"], fontsize=7)
        ax.minorticks_off()
        ax.grid(True, which="both", lw=0.3, alpha=0.5)
        if k % ncol == 0:
            ax.set_ylabel("boundary gain scale s*")
        if k // ncol == nrow - 1:
            ax.set_xlabel("velocity filter bandwidth, Hz")
    for k in range(len(ctrls), nrow * ncol):
        axes[k // ncol][k % ncol].axis("off")
    handles, labels = axes[0][0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="lower right", fontsize=7, frameon=False)
    fig.suptitle("Whole-loop boundary gain scale (filled: bracketed by the simulations)",
                 fontsize=10)
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(folder, f"boundary_vs_bandwidth.{ext}"), dpi=130,
                    metadata={"Date": None} if ext == "svg" else None)
    plt.close(fig)


def g4(v):
    return "" if v is None else (f"{v:.4g}" if isinstance(v, (int, float)) else str(v))


def report(doc, rows, folder):
    s = doc.get("summary", {})
    out = ["# Whole-loop stability: does the linear verdict predict the simulation?", "",
           f"Made by `build/studies/cdpr stability-validate {doc.get('scenario', '?')} --out "
           f"{folder}` and `/usr/bin/python3 plots/whole_loop_plots.py {folder}`. Method: "
           "docs/MODEL.md §Whole-loop stability. Data: `validation.csv`, `validation.json`; "
           "figure: `boundary_vs_bandwidth.png`.", "",
           f"Each combination of controller, estimator (the true pose, or forward kinematics "
           f"with a velocity filter of the given bandwidth), drive (ideal, or WireX's IPAnema "
           f"winch on a 2e5 N rope with the stretch compensated) and control rate, with "
           f"{doc.get('delay_samples', '?')} sample(s) of delay, over "
           f"{doc.get('poses', '?')} frozen poses of the paper helix: the boundary gain scale "
           "s* of the linearised whole loop, then the nonlinear loop at 0.95 s* and 1.05 s*, "
           "held still at the worst frozen pose, tested twice: the simulator itself "
           "(`Simulator`) from a 1e-6 offset of the pose, and the simulator's own periods "
           "(`loop_periods`) from a seeded perturbation of every loop state (1e-7 of each "
           "coordinate's size), which excites modes that live mostly in the observer, the "
           "filter or the drums. Each compares the largest platform speed (the first) or "
           "loop-state increment per period (the second) between the windows [0.2 N, 0.4 N) "
           "and [0.8 N, N] periods: speeds and increments vanish at the loop's equilibrium "
           "wherever it settles, where the pose error would tend to the equilibrium's own "
           "offset. A side is stable when both tests decay (and the simulator's class is "
           "stable), unstable when either grows, diverges or goes into a limit cycle; above "
           "s* at a pose where the distribution's active set switches, the simulator is also "
           "started from three other offset directions. The adaptive law is simulated with "
           "its parameters frozen (adaptation gains 0), the assumption its analysis states.", "",
           "## Summary", "",
           f"- {s.get('combinations', len(rows))} combinations; "
           f"{s.get('boundaries', '?')} with a boundary below the largest scale searched;",
           f"- {s.get('agree', '?')} of those bracketed by the simulations;",
           f"- {s.get('marginal_disagreements', 0)} disagreements at a marginal mode "
           "(every side the simulation disagrees on has |ρ - 1| < 2e-4: too slow for the "
           "longest run, 20000 periods, to grow or decay by e^4);",
           f"- {s.get('stable_at_every_scale', '?')} stable at every scale searched, "
           f"{s.get('unstable_at_every_scale', '?')} unstable at every scale, "
           f"{s.get('refused', '?')} refused (the reason in the table).", "",
           "## Where they disagree, and why", ""]
    other = [r for r in rows if r["outcome"] == "boundary" and not r.get("agrees")
             and not r.get("marginal")]
    for r in other:
        sb, sa = r.get("sim_below", {}), r.get("sim_above", {})
        why = ("the frozen pose is a degenerate vertex of the tension distribution, where the "
               "verdict is the worst piece's (docs/MODEL.md §Whole-loop stability): the "
               "switched loop the simulation follows is stable where that piece alone is not, "
               "so the linear boundary is conservative here"
               if "active set switches" in r.get("notes", "") and sa.get("stable")
               else "not explained")
        out.append(f"- {r['controller']}, {r['estimator']}, {r['drive']}, {r['rate_hz']:g} Hz: "
                   f"ρ = {r.get('rho_at_0.95', 0):.6g} / {r.get('rho_at_1.05', 0):.6g}, simulated "
                   f"{'stable' if sb.get('stable') else 'not stable'} / "
                   f"{'stable' if sa.get('stable') else 'not stable'}: {why}.")
    if not other:
        out.append("- none beyond the marginal ones.")
    out += ["", "Unstable at every scale: every gain scaled by s down to 2^-40 of the largest "
            "leaves parts of a law that the scale does not reach, the extended-state "
            "observer's own bandwidth (`idc_eso`) and the ratio Λ = K_pw / K_vw of the "
            "adaptive law's reference acceleration (M Λ ė, a velocity feedback through the "
            "filtered velocity), which is where those rows are.", "",
            ]
    out += [
           "## Every combination", "",
           "| controller | estimator | drive | rate Hz | outcome | s* | ρ at 0.95 s* | ρ at 1.05 s* "
           "| states | simulated at 0.95 s* | simulated at 1.05 s* | agrees |",
           "|---|---|---|---:|---|---:|---:|---:|---:|---|---|---|"]
    for r in rows:
        b = r["outcome"] == "boundary"
        sb, sa = r.get("sim_below", {}), r.get("sim_above", {})

        def sim(v, lp):
            return (f"{v.get('class', '')}, {'decays' if v.get('stable') else 'not stable'}; "
                    f"loop {'decays' if lp.get('stable') else 'not stable'}")
        outcome = r["outcome"] if len(r["outcome"]) < 140 else r["outcome"][:137] + "..."
        out.append(
            f"| {r['controller']} | {r['estimator']} | {r['drive']} | {r['rate_hz']:g} | "
            f"{outcome.replace('|', '/')} | {g4(r.get('boundary_gain_scale')) if b else ''} | "
            f"{g4(r.get('rho_at_0.95')) if b else ''} | {g4(r.get('rho_at_1.05')) if b else ''} | "
            f"{r.get('loop_states', '') if b else ''} | "
            f"{sim(sb, r.get('loop_below', {})) if b else ''} | "
            f"{sim(sa, r.get('loop_above', {})) if b else ''} | "
            f"{('yes' if r.get('agrees') else ('no (marginal)' if r.get('marginal') else 'no')) if b else ''} |")
    with open(os.path.join(folder, "REPORT.md.tmp"), "w", encoding="utf-8") as f:
        f.write("\n".join(out) + "\n")
    os.replace(os.path.join(folder, "REPORT.md.tmp"), os.path.join(folder, "REPORT.md"))


def main(argv):
    if len(argv) != 2:
        sys.exit(__doc__)
    folder = argv[1]
    doc, _ = load(folder)
    rows = doc["rows"]
    figure(rows, folder)
    report(doc, rows, folder)
    print(f"whole_loop_plots.py: wrote {folder}/boundary_vs_bandwidth.png, .svg and REPORT.md")


if __name__ == "__main__":
    main(sys.argv)
