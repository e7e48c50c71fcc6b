#!/usr/bin/env bash
# Issue 18, calibration restores the advantage: for each anchor seed, the paper helix under the
# IDC controller whose model has 3 mm (sigma per axis) frame-anchor errors, logged at 1 kHz
# (true-pose feedback; IDC because it tracks well despite the error and runs 20x faster than
# the integrated controller, whose cables fight at 3 mm); `cdpr identify --fit calibration`
# fits the frame anchors from that log's poses and lengths, starting from the erroneous model
# (written by `cdpr simulate --model-out`); then studies/sensitivity_anchor_calibration.json
# runs IDC and integrated with the calibrated model (results/sensitivity_anchor_error/
# calibrated/). Run by scripts/paper.sh after studies/sensitivity_anchor_error.json.
# Usage: scripts/anchor_calibration.sh [THREADS]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
B=build/studies/cdpr
THREADS="${1:-0}"
OUT=results/sensitivity_anchor_error/calibration
mkdir -p "$OUT"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
for seed in 1 2 3; do
  # The scenario of the experiment: the study's base with the 3 mm model of this seed.
  cat >"$OUT/experiment_seed$seed.json" <<JSON
{
  "name": "anchor calibration experiment, seed $seed",
  "description": "The paper helix under IDC with 3 mm anchor errors (anchor_seed $seed) in its model; the log (true poses and lengths) feeds cdpr identify --fit calibration.",
  "robot": "../../../studies/robots/kntu_cdrpm.json",
  "controller": {
    "type": "idc",
    "Kpw": 10000.0, "Kvw": 1000.0, "Kpj": 200000.0, "Kvj": 20000.0,
    "tension_distribution": "exact", "tension_guard": "none",
    "model": {"anchor_error_m": 0.003, "anchor_seed": $seed}
  },
  "trajectory": {"type": "helix"},
  "plant": {"cable_model": "inertial", "slack_cables": true},
  "simulator": {"dt_s": 5e-05, "log_rate_hz": 1000}
}
JSON
  "$B" simulate "$OUT/experiment_seed$seed.json" --out "$TMP/seed$seed" --quiet \
    --model-out "$OUT/model_seed$seed.json"
  "$B" identify "$TMP/seed$seed/log.csv" --robot "$OUT/model_seed$seed.json" --fit calibration \
    --out "$OUT/estimates_seed$seed.json"
done
"$B" study studies/sensitivity_anchor_calibration.json --fresh --threads "$THREADS" \
  --out results/sensitivity_anchor_error/calibrated
