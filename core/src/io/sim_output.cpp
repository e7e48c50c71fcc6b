#include "cdpr/io/sim_output.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

#include "cdpr/io/atomic_file.hpp"

namespace cdpr {

namespace {
constexpr double kRadToDeg = 180.0 / M_PI;
}

void write_log_csv(const SimResult& r, int m, const std::string& path) {
  std::ostringstream os;
  os.precision(10);
  os << "t_s,xd_m,yd_m,zd_m,qwd,qxd,qyd,qzd,x_m,y_m,z_m,qw,qx,qy,qz,"
        "ex_m,ey_m,ez_m,erx_deg,ery_deg,erz_deg";
  for (int i = 1; i <= m; ++i) os << ",L" << i << "_m";
  for (int i = 1; i <= m; ++i) os << ",t" << i << "_N";
  for (int i = 1; i <= m; ++i) os << ",ta" << i << "_N";
  os << ",clipped,flags\n";
  for (const LogRow& row : r.log) {
    const Quat qd(row.desired.R_world_platform), qa(row.actual.R_world_platform);
    os << row.t_s;
    for (int a = 0; a < 3; ++a) os << ',' << row.desired.p_world[a];
    os << ',' << qd.w() << ',' << qd.x() << ',' << qd.y() << ',' << qd.z();
    for (int a = 0; a < 3; ++a) os << ',' << row.actual.p_world[a];
    os << ',' << qa.w() << ',' << qa.x() << ',' << qa.y() << ',' << qa.z();
    for (int a = 0; a < 6; ++a) os << ',' << (a < 3 ? row.error[a] : row.error[a] * kRadToDeg);
    for (int i = 0; i < m; ++i) os << ',' << row.L_m[i];
    for (int i = 0; i < m; ++i) os << ',' << row.tensions_N[i];
    for (int i = 0; i < m; ++i) os << ',' << row.applied_tensions_N[i];
    os << ',' << (row.tension_clipped ? 1 : 0) << ',' << row.flags << '\n';
  }
  write_file_atomic(path, os.str());
}

nlohmann::json metrics_to_json(const SimResult& r) {
  const Metrics& M = r.metrics;
  auto v6 = [](const Vec6& v) {
    nlohmann::json j;
    const char* names[6] = {"x_m", "y_m", "z_m", "theta_x_deg", "theta_y_deg", "theta_z_deg"};
    for (int k = 0; k < 6; ++k) j[names[k]] = v[k];
    return j;
  };
  nlohmann::json j;
  j["status"] = to_string(r.status);
  if (r.status == RunStatus::Diverged) {
    j["t_diverged_s"] = r.t_diverged_s;
    j["diverged_reason"] = to_string(r.diverged_reason);
  }
  j["rms"] = v6(M.rms);
  j["max"] = v6(M.max);
  j["rms"]["position_m"] = M.rms_position_m;
  j["rms"]["rotation_deg"] = M.rms_rotation_deg;
  j["max"]["position_m"] = M.max_position_m;
  j["max"]["rotation_deg"] = M.max_rotation_deg;
  j["min_tension_N"] = M.min_tension_N;
  j["max_tension_N"] = M.max_tension_N;
  j["time_below_min_s"] = M.time_below_min_s;
  j["td_infeasible_steps"] = M.td_infeasible_steps;
  // Only when some step was infeasible, so that clean runs keep their records.
  if (M.td_infeasible_steps > 0) j["td_first_infeasible_s"] = M.td_first_infeasible_s;
  if (M.td_rate_limit_dropped >= 0) j["td_rate_limit_dropped"] = M.td_rate_limit_dropped;
  j["max_internal_force_N"] = M.max_internal_force_N;
  j["rms_internal_force_N"] = M.rms_internal_force_N;
  j["simulated_s"] = M.simulated_s;
  j["steps"] = r.steps;
  j["plant_step_s"] = r.plant_step_s;
  j["substeps_per_sample"] = r.substeps_per_sample;
  j["gain_scale"] = r.gain_scale;
  if (std::isfinite(r.spectral_radius)) j["spectral_radius"] = r.spectral_radius;
  if (!r.linear_analysis_untrusted.empty())
    j["linear_analysis_untrusted"] = r.linear_analysis_untrusted;
  if (!r.linear_analysis_notes.empty()) j["linear_analysis_notes"] = r.linear_analysis_notes;
  if (r.interference.checked > 0)
    j["interference"] = {{"checked_steps", r.interference.checked},
                         {"steps", r.interference.samples},
                         {"cable_cable_steps", r.interference.cable_cable_samples},
                         {"cable_platform_steps", r.interference.cable_platform_samples},
                         {"min_cable_distance_m", r.interference.min_cable_distance_m}};
  // Only with an estimator in the loop, so that true-pose runs keep their records.
  const EstimatorStats& E = r.estimator;
  if (E.calls > 0)
    j["estimator"] = {{"calls", E.calls},
                      {"failed", E.failed},
                      {"inconsistent", E.inconsistent},
                      {"mean_fk_us", E.mean_fk_us},
                      {"max_fk_us", E.max_fk_us},
                      {"mean_iterations", E.mean_iterations},
                      {"rms_position_m", E.rms_position_m},
                      {"max_position_m", E.max_position_m},
                      {"rms_rotation_deg", E.rms_rotation_deg},
                      {"max_rotation_deg", E.max_rotation_deg}};
  const StabilityVerdict& V = r.stability;
  j["stability"] = {{"class", to_string(V.cls)},
                    {"reason", V.reason},
                    {"tail_start_s", V.tail_start_s},
                    {"tail_min_tension_N", V.tail_min_tension_N},
                    {"tail_negative_samples", V.tail_negative_samples},
                    {"oscillation_position", V.oscillation_position},
                    {"oscillation_rotation", V.oscillation_rotation},
                    {"tail_rms_position_m", V.tail_rms_position_m},
                    {"tail_rms_rotation_rad", V.tail_rms_rotation_rad}};
  j["wall_s"] = r.wall_s;
  return j;
}

namespace {

// A time as the sentence shows it: four significant digits, as t = 2.9 s or 3.134 s.
std::string seconds(double t) {
  char b[32];
  std::snprintf(b, sizeof b, "t = %.4g s", t);
  return b;
}

double number_or(const nlohmann::json& j, const char* key, double fallback) {
  return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>() : fallback;
}

// A length bound in the unit a reader thinks in: 5 cm, 2 mm, 1.5 m.
std::string length(double m) {
  char b[32];
  if (m >= 1.0)
    std::snprintf(b, sizeof b, "%.4g m", m);
  else if (m >= 0.01)
    std::snprintf(b, sizeof b, "%.4g cm", m * 100.0);
  else
    std::snprintf(b, sizeof b, "%.4g mm", m * 1000.0);
  return b;
}

}  // namespace

std::string why_in_words(const nlohmann::json& m, double diverge_position_m,
                         double diverge_rotation_rad) {
  if (!m.is_object()) return std::string();
  const std::string status = m.value("status", std::string("ok"));
  std::string cls;
  std::string reason;
  if (m.contains("stability") && m["stability"].is_object()) {
    cls = m["stability"].value("class", std::string());
    reason = m["stability"].value("reason", std::string());
  }
  const bool diverged = status == "diverged" || cls == "diverged";
  if (!diverged && cls != "limit_cycle") return std::string();
  std::vector<std::string> parts;
  const double infeasible = number_or(m, "td_infeasible_steps", 0.0);
  if (infeasible > 0) {
    char b[160];
    const double t0 = number_or(m, "td_first_infeasible_s", -1.0);
    if (t0 >= 0)
      std::snprintf(b, sizeof b, "the tension distribution was infeasible from %s (%.0f steps)",
                    seconds(t0).c_str(), infeasible);
    else
      std::snprintf(b, sizeof b, "the tension distribution was infeasible in %.0f steps",
                    infeasible);
    parts.push_back(b);
  }
  if (diverged) {
    const std::string why = m.value("diverged_reason", reason);
    const double t = number_or(m, "t_diverged_s", -1.0);
    const std::string at = t >= 0 ? " at " + seconds(t) : std::string();
    char b[160];
    if (why == "position error above bound") {
      parts.push_back("the position error passed " + length(diverge_position_m) + at);
    } else if (why == "rotation error above bound") {
      std::snprintf(b, sizeof b, "the rotation error passed %.4g rad (%.4g deg)",
                    diverge_rotation_rad, diverge_rotation_rad * kRadToDeg);
      parts.push_back(b + at);
    } else if (why == "non-finite state") {
      parts.push_back("the state became non-finite (NaN or infinite)" + at);
    } else if (why == "no catenary equilibrium") {
      parts.push_back("a sagging cable had no catenary equilibrium" + at);
    } else {
      parts.push_back((why.empty() ? std::string("it was stopped") : why) + at);
    }
  } else if (!reason.empty()) {
    parts.insert(parts.begin(), reason);
  }
  std::string out = diverged ? "diverged: " : "limit_cycle: ";
  for (std::size_t k = 0; k < parts.size(); ++k)
    out += (k == 0 ? "" : k + 1 == parts.size() ? " and " : ", ") + parts[k];
  return out;
}

std::string why_in_words(const SimResult& r, const SimOptions& o) {
  return why_in_words(metrics_to_json(r), o.diverge_position_m, o.diverge_rotation_rad);
}

}  // namespace cdpr
