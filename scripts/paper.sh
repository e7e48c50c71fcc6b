#!/usr/bin/env bash
# Quick-start command 1 (the main job): set up, build, run the paper study and its figures
# (results/paper/), then the sensitivity studies and their figures (results/sensitivity_*/).
# Options: --paper-only   run only the paper study and its figures
#          --threads N    OpenMP threads for the studies (default: all cores)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PAPER_ONLY=0
THREADS=0
while (($#)); do
  case "$1" in
    --paper-only) PAPER_ONLY=1 ;;
    --threads) THREADS="$2"; shift ;;
    *) echo "paper.sh: unknown option $1 (expected --paper-only or --threads N)" >&2; exit 2 ;;
  esac
  shift
done
"$ROOT/scripts/setup.sh"
cd "$ROOT"
# Debian's interpreter (which has python3-matplotlib), timed: every cdpr and plot invocation
# appends its wall and CPU seconds to build/paper_phases.tsv (scripts/profile_main_job.py).
PY="$ROOT/scripts/timed_python"
export CDPR_PHASE_LOG="$ROOT/build/paper_phases.tsv"
: >"$CDPR_PHASE_LOG"
build/studies/cdpr study studies/paper.json --fresh --threads "$THREADS" --out results/paper
"$PY" plots/paper_figures.py results/paper
if ((PAPER_ONLY == 0)); then
  # Workspace maps of the default robot: positions at R = I, orientations at the centre, in
  # the +-10 N, +-1 N m disturbance box these maps were made with (the defaults before they
  # came from the platform's weight; the position box is the default, the frame less the
  # platform).
  build/studies/cdpr workspace studies/robots/kntu_cdrpm.json --force 10 --moment 1 \
    --out results/workspace/position_scan.csv
  build/studies/cdpr workspace studies/robots/kntu_cdrpm.json --mode orientation --force 10 \
    --moment 1 --out results/workspace/orientation_scan.csv
  "$PY" plots/study_plots.py results/workspace --workspace results/workspace/position_scan.csv \
    --workspace results/workspace/orientation_scan.csv
  # Workspace maps and volumes of every shipped robot (results/robots/<name>/workspace/):
  # resolution (grid cell and ray step) about 1/80 of the frame's length.
  for rr in kntu_cdrpm:0.05 ipanema1:0.05 acrobot:0.02 ipanema3:0.1 cogiro:0.1; do
    scripts/robot_workspace.sh "${rr%%:*}" "${rr##*:}"
  done
  for s in sensitivity_duration sensitivity_cable_model sensitivity_mass_mismatch \
           sensitivity_disturbance sensitivity_rate sensitivity_poses \
           realistic_rates realistic_rates_poses sensitivity_anchor_error; do
    build/studies/cdpr study "studies/$s.json" --fresh --threads "$THREADS" --out "results/$s"
    "$PY" plots/study_plots.py "results/$s"
  done
  # Sampled-data stability of the paper's loop (docs/MODEL.md §Stability): boundaries, the
  # spectral radius against rate, a gain-scale x rate map; then the realistic-rate comparison.
  build/studies/cdpr stability studies/scenarios/paper_helix.json --out results/stability \
    --map-scales 0.01 0.02 0.05 0.1 0.2 0.5 1 2
  "$PY" plots/stability_plots.py results/stability
  # Whole-loop stability (docs/MODEL.md §Whole-loop stability): the linear boundary gain scale
  # of every controller x estimator x drive x rate, checked by held simulations at 0.95 and 1.05
  # times it. About 4 min on 2 cores.
  build/studies/cdpr stability-validate studies/scenarios/paper_helix.json \
    --out results/stability/whole_loop --threads "$THREADS"
  "$PY" plots/whole_loop_plots.py results/stability/whole_loop
  "$PY" plots/stability_plots.py --realistic results/realistic_rates results/realistic_rates_poses
  # Every shipped robot (docs/ROBOTS.md §Studies on every robot): its 3-D view at home, the
  # four controllers on a helix scaled to it (with the paper's claims) and the 50-pose sweep,
  # in results/robots/<name>/. The KNTU robot's studies are results/paper and
  # results/sensitivity_poses. About 18 min for the four on 2 cores shared with builds
  # (IPAnema 3 8 min: its 2e-5 s step; the others 2.5 to 4 min).
  "$PY" plots/robot_view.py studies/robots/kntu_cdrpm.json --out results/robots/kntu_cdrpm
  for r in ipanema3 cogiro acrobot ipanema1; do
    "$PY" plots/robot_view.py "studies/robots/$r.json" --out "results/robots/$r"
    build/studies/cdpr study "studies/robot_${r}_helix.json" --fresh --threads "$THREADS" \
      --out "results/robots/$r/helix"
    "$PY" plots/paper_figures.py "results/robots/$r/helix"
    build/studies/cdpr study "studies/robot_${r}_poses.json" --fresh --threads "$THREADS" \
      --out "results/robots/$r/poses"
    "$PY" plots/study_plots.py "results/robots/$r/poses"
  done
  "$PY" scripts/robot_verdicts.py  # results/robots/VERDICTS.md, which docs/FINDINGS.md quotes
  # Anchor errors (issue 18): calibrated anchors against 3 mm, then the thresholds, which
  # results/sensitivity_anchor_error/REPORT.md and docs/FINDINGS.md quote.
  scripts/anchor_calibration.sh "$THREADS"
  "$PY" scripts/anchor_threshold.py results/sensitivity_anchor_error
  # Elastic cables and winches (issue 16, docs/MODEL.md §Elastic cables and winches): the
  # verdicts against the cables' stiffness (with and without stretch compensation), the drums'
  # inertia and their friction, and where each flips (threshold.md). About 15 min on 2 cores.
  for s in sensitivity_cable_stiffness sensitivity_cable_stiffness_compensated \
           sensitivity_winch_inertia sensitivity_winch_friction; do
    build/studies/cdpr study "studies/$s.json" --fresh --threads "$THREADS" --out "results/$s"
    "$PY" plots/study_plots.py "results/$s"
  done
  for s in sensitivity_cable_stiffness sensitivity_cable_stiffness_compensated; do
    "$PY" scripts/claim_threshold.py "results/$s" plant.cable_EA_N --group plant.winch.inertia_kg_m2 --unit N
  done
  "$PY" scripts/claim_threshold.py results/sensitivity_winch_inertia plant.winch.inertia_kg_m2 --unit "kg m^2"
  "$PY" scripts/claim_threshold.py results/sensitivity_winch_friction plant.winch.coulomb_N_m --unit "N m"
  # Sag on a large robot: CoGiRo with straight heavy cables against Irvine's catenary.
  build/studies/cdpr study studies/sensitivity_sag_cogiro.json --fresh --threads "$THREADS" \
    --out results/sensitivity_sag_cogiro
  "$PY" plots/study_plots.py results/sensitivity_sag_cogiro
  "$PY" scripts/claim_threshold.py results/sensitivity_sag_cogiro plant.cable_density_kg_per_m \
    --group plant.cable_model --unit kg/m
  # Which controller wins where (issue 17, docs/MODEL.md §Controllers beyond the paper, §State
  # estimation): disturbance x distribution, mass mismatch, encoder noise x estimator, for
  # eight controllers; the ranking heat map and results/robustness/VERDICTS.md. About 2 min.
  for s in disturbance mass_mismatch noise; do
    build/studies/cdpr study "studies/robustness_$s.json" --fresh --threads "$THREADS" \
      --out "results/robustness/$s"
  done
  "$PY" plots/robustness.py results/robustness
  # Every study's verdicts in one page, generated from the files above.
  "$PY" scripts/verdicts.py
fi
((PAPER_ONLY == 0)) && /usr/bin/python3 scripts/profile_main_job.py  # results/profile_main_job.md
echo "done: see results/paper/REPORT.md and results/paper/FIGURES.md"
