// The verdicts of the paper's claims table (study_tables.cpp, paper_claims), as pure functions
// of the run norms so that their thresholds can be tested on their own.
#pragma once

namespace cdpr::study::verdicts {

/// "integrated: position error < 4 µm": the ∞-norm of the Euclidean position error (m).
inline bool position_holds(double max_position_m) { return max_position_m < 4e-6; }
/// "integrated: orientation error < 4e-5 deg": the ∞-norm of the rotation-vector error (deg).
inline bool rotation_holds(double max_rotation_deg) { return max_rotation_deg < 4e-5; }
/// "tensions always positive".
inline bool tensions_positive(double min_tension_N) { return min_tension_N > 0.0; }

/// How much lower `ours` is than `reference`, in percent: 100 (1 - ours / reference).
inline double reduction_percent(double ours, double reference) {
  return 100.0 * (1.0 - ours / reference);
}
/// "integrated 80% below IDC" for one norm.
inline bool reduction_holds(double ours, double idc) {
  return reduction_percent(ours, idc) >= 80.0;
}

/// "about x" of a cited value, taken as within a factor of 2 (exclusive).
inline bool about(double value, double cited) { return value > 0.5 * cited && value < 2.0 * cited; }
/// Joint-space PD: about 1.5 mm and about 0.35e-3 deg (cited from [26]).
inline bool joint_position_about(double max_position_m) { return about(max_position_m, 1.5e-3); }
inline bool joint_rotation_about(double max_rotation_deg) {
  return about(max_rotation_deg, 0.35e-3);
}

}  // namespace cdpr::study::verdicts
