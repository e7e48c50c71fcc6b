// The CSV files of identification (cdpr/ident/identification.hpp): reading a log into samples
// for the fits, and writing the excitation as a trajectory file. The fitting code has no I/O;
// this is its file side, with cdpr/io/ident_json.hpp for the estimates.
//
// Log CSV format (read_identification_log). A header row names the columns, any order, extra
// columns ignored; blank lines and lines starting with '#' are skipped; rows are counted from 1
// (the header). Units are SI. The simulator's log.csv (write_log_csv) is a valid log.
//   t_s                                   time (s), strictly increasing
//   x_m, y_m, z_m, qw, qx, qy, qz         platform pose, p = OG (m) and ^A q_B (w first)
//   t1_N .. tm_N                          cable tensions (N)          [dynamics]
//                                         (the simulator: the controller's commands)
//   ta1_N .. tam_N                        optional applied tensions (N): when present the fit
//                                         uses them instead of t<i>_N (the simulator: the
//                                         command after the plant's slack clipping)
//   clipped                               optional 0/1: the row's applied tensions differ from
//                                         the commands (some cable slack)
//   vx_m_s, vy_m_s, vz_m_s, wx_rad_s, wy_rad_s, wz_rad_s
//                                         optional twist (world frame), all six or none
//   ax_m_s2, ay_m_s2, az_m_s2, alphax_rad_s2, alphay_rad_s2, alphaz_rad_s2
//                                         optional acceleration (world frame), all or none
//   L1_m .. Lm_m                          measured cable lengths (m)  [kinematics]
// Missing twist / acceleration are differentiated from the poses by a local quadratic
// least-squares fit over +-half_window samples (non-uniform times allowed; the rotation through
// log(R_j R_k^T), whose first and second derivatives at t_k are exactly omega and omega_dot).
// The first and last half_window rows are then dropped.
// Excluded samples (counted in IdentificationLog and in the report): a dynamic sample is dropped
// if a row in its differentiation window (the row itself when the log has derivatives) is
// clipped, or has a used tension <= 0 (a slack cable: the taut-cable model does not hold and the
// motion has a kink the local fit smears) or above t_max_N (saturated: a real actuator cannot
// apply that command, so a logged command is not the applied tension).
#pragma once

#include <string>
#include <vector>

#include "cdpr/ident/identification.hpp"
#include "cdpr/model/types.hpp"
#include "cdpr/trajectory/trajectory.hpp"

namespace cdpr {

struct IdentificationLog {
  std::vector<DynSample> dynamics;    ///< empty if the log has no tension columns
  std::vector<KinSample> kinematics;  ///< empty if the log has no length columns
  bool had_derivatives = false;
  bool applied_tensions = false;  ///< the ta<i>_N columns were used
  /// Dynamic samples dropped (or, with exclude_slack_saturated false, kept though they would be):
  int excluded_slack = 0;      ///< clipped or slack in the window
  int excluded_saturated = 0;  ///< a tension above its cable's t_max_N (if given)
};

/// Reads a log CSV (format at the top of this file). num_cables fixes the t_i_N / L_i_m
/// columns. need_dynamics / need_kinematics: the columns required. exclude_slack_saturated
/// false keeps (and still counts) the samples the format's rule would drop (diagnosis only). Throws
/// ConfigError naming the file, the row and column and what was expected.
IdentificationLog read_identification_log(const std::string& path, int num_cables,
                                          bool need_dynamics, bool need_kinematics,
                                          int half_window = 2, const VecM* t_max_N = nullptr,
                                          bool exclude_slack_saturated = true);

/// Writes a trajectory CSV (trajectory.hpp format with twist and acceleration columns) sampled
/// at rate_hz, for use as {"type": "csv"} in a scenario (`cdpr identify --excite`).
void write_trajectory_csv(const Trajectory& traj, double rate_hz, const std::string& path);

}  // namespace cdpr
