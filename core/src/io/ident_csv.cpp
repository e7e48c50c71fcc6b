// Identification's CSV files (see ident_csv.hpp): the log reader and the excitation's
// trajectory writer.
#include "cdpr/io/ident_csv.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>

#include "cdpr/io/atomic_file.hpp"
#include "cdpr/io/input_limits.hpp"
#include "cdpr/model/errors.hpp"
#include "cdpr/model/so3.hpp"

namespace cdpr {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::stringstream ss(line);
  while (std::getline(ss, cell, ',')) out.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

struct Table {
  std::vector<std::string> header;
  std::map<std::string, std::size_t> col;
  std::vector<std::vector<double>> rows;
  std::vector<long> line_of_row;
};

Table read_table(const std::string& path, const std::vector<std::string>& needed) {
  check_input_file(path, kMaxCsvFileBytes);  // a FIFO or /dev/zero would never end
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open the log file");
  Table t;
  std::string line;
  long lineno = 0;
  bool have_header = false;
  std::vector<std::size_t> used;  // columns we parse
  while (std::getline(in, line)) {
    ++lineno;
    const std::string s = trim(line);
    if (s.empty() || s[0] == '#') continue;
    if (!have_header) {
      t.header = split(s);
      for (std::size_t c = 0; c < t.header.size(); ++c) {
        if (t.col.count(t.header[c]) != 0)
          throw ConfigError(path + ": row " + std::to_string(lineno) + ": column \"" + t.header[c] +
                            "\" appears twice");
        t.col[t.header[c]] = c;
      }
      for (const auto& n : needed)
        if (t.col.count(n) == 0)
          throw ConfigError(path + ": missing column \"" + n + "\" (header row " +
                            std::to_string(lineno) + "; see identification.hpp for the format)");
      for (const auto& kv : t.col) used.push_back(kv.second);
      have_header = true;
      continue;
    }
    const auto cells = split(s);
    if (cells.size() != t.header.size())
      throw ConfigError(path + ": row " + std::to_string(lineno) + ": expected " +
                        std::to_string(t.header.size()) + " values, got " +
                        std::to_string(cells.size()));
    std::vector<double> row(cells.size(), std::numeric_limits<double>::quiet_NaN());
    for (std::size_t c : used) {
      const std::string& cell = cells[c];
      double v = 0.0;
      if (!parse_finite_number(cell, v)) {
        // Only the columns the fit reads must be finite; others may hold anything.
        const bool wanted = std::find(needed.begin(), needed.end(), t.header[c]) != needed.end();
        if (wanted)
          throw ConfigError(path + ": row " + std::to_string(lineno) + ", column " + t.header[c] +
                            ": expected a finite number, got \"" + cell + "\"");
        continue;
      }
      row[c] = v;
    }
    t.rows.push_back(std::move(row));
    t.line_of_row.push_back(lineno);
  }
  if (!have_header) throw ConfigError(path + ": empty log (no header row)");
  return t;
}

// Local quadratic least-squares fit of y(t) around t[k] over [k - h, k + h]: (y', y'').
void local_quadratic(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& y,
                     std::size_t k, int h, Vec3& d1, Vec3& d2) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Matrix<double, 3, 3> B = Eigen::Matrix3d::Zero();  // columns: the 3 components
  for (long j = static_cast<long>(k) - h; j <= static_cast<long>(k) + h; ++j) {
    const auto ju = static_cast<std::size_t>(j);
    const double tau = t[ju] - t[k];
    const Eigen::Vector3d phi(1.0, tau, tau * tau);
    A += phi * phi.transpose();
    B += phi * y[ju].transpose();
  }
  const Eigen::Matrix3d C = A.ldlt().solve(B);  // rows: c0, c1, c2
  d1 = C.row(1).transpose();
  d2 = 2.0 * C.row(2).transpose();
}

}  // namespace

IdentificationLog read_identification_log(const std::string& path, int m, bool need_dynamics,
                                          bool need_kinematics, int half_window,
                                          const VecM* t_max_N, bool exclude_slack_saturated) {
  if (half_window < 1) throw ConfigError(path + ": differentiation half window must be >= 1");
  if (t_max_N != nullptr && t_max_N->size() != m)
    throw ConfigError(path + ": expected " + std::to_string(m) + " cable tension limits, got " +
                      std::to_string(t_max_N->size()));
  std::vector<std::string> needed = {"t_s", "x_m", "y_m", "z_m", "qw", "qx", "qy", "qz"};
  if (need_kinematics)
    for (int i = 1; i <= m; ++i) needed.push_back("L" + std::to_string(i) + "_m");
  // The optional derivative groups: all six or none, checked against the header first.
  const std::vector<std::string> vel = {"vx_m_s",   "vy_m_s",   "vz_m_s",
                                        "wx_rad_s", "wy_rad_s", "wz_rad_s"};
  const std::vector<std::string> acc = {"ax_m_s2",       "ay_m_s2",       "az_m_s2",
                                        "alphax_rad_s2", "alphay_rad_s2", "alphaz_rad_s2"};
  Table probe = read_table(path, {});
  auto group = [&](const std::vector<std::string>& g, const char* what) {
    int present = 0;
    for (const auto& c : g) present += probe.col.count(c) != 0 ? 1 : 0;
    const auto all = static_cast<int>(g.size());
    if (present != 0 && present != all) {
      for (const auto& c : g)
        if (probe.col.count(c) == 0)
          throw ConfigError(path + ": missing column \"" + c + "\" (the " + what +
                            " columns must be all or none)");
    }
    return present == all;
  };
  const bool has_vel = group(vel, "twist"), has_acc = group(acc, "acceleration");
  // Lengths are read when present even for a dynamic fit: they check the robot's geometry.
  bool has_lengths = true;
  for (int i = 1; i <= m; ++i)
    has_lengths = has_lengths && probe.col.count("L" + std::to_string(i) + "_m");
  if (has_lengths && !need_kinematics)
    for (int i = 1; i <= m; ++i) needed.push_back("L" + std::to_string(i) + "_m");
  if (has_vel) needed.insert(needed.end(), vel.begin(), vel.end());
  if (has_acc) needed.insert(needed.end(), acc.begin(), acc.end());
  // Tensions: the applied ones when the log has them (the simulator's ta<i>_N), else t<i>_N.
  std::vector<std::string> applied_cols;
  for (int i = 1; i <= m; ++i) applied_cols.push_back("ta" + std::to_string(i) + "_N");
  const bool has_applied = need_dynamics && group(applied_cols, "applied tension");
  const bool has_clipped = need_dynamics && probe.col.count("clipped") != 0;
  std::vector<std::string> tension_cols;
  for (int i = 1; i <= m; ++i)
    tension_cols.push_back(has_applied ? applied_cols[static_cast<std::size_t>(i - 1)]
                                       : "t" + std::to_string(i) + "_N");
  if (need_dynamics) needed.insert(needed.end(), tension_cols.begin(), tension_cols.end());
  if (has_clipped) needed.emplace_back("clipped");
  const Table t = read_table(path, needed);

  const std::size_t n = t.rows.size();
  const int min_rows = need_dynamics && !(has_vel && has_acc) ? 2 * half_window + 3 : 3;
  if (static_cast<int>(n) < min_rows)
    throw ConfigError(path + ": " + std::to_string(n) + " samples, expected at least " +
                      std::to_string(min_rows) +
                      (need_dynamics ? " (the fit differentiates the poses)" : ""));
  auto get = [&](std::size_t r, const std::string& c) { return t.rows[r][t.col.at(c)]; };
  std::vector<double> time(n);
  std::vector<Pose> pose(n);
  for (std::size_t r = 0; r < n; ++r) {
    time[r] = get(r, "t_s");
    if (r > 0 && !(time[r] > time[r - 1]))
      throw ConfigError(path + ": row " + std::to_string(t.line_of_row[r]) +
                        ", column t_s: expected a time after the previous row's " +
                        std::to_string(time[r - 1]) + " s, got " + std::to_string(time[r]));
    Eigen::Quaterniond q(get(r, "qw"), get(r, "qx"), get(r, "qy"), get(r, "qz"));
    if (std::abs(q.norm() - 1.0) > 1e-3)
      throw ConfigError(
          path + ": row " + std::to_string(t.line_of_row[r]) +
          ", columns qw..qz: expected a unit quaternion, |q| = " + std::to_string(q.norm()));
    q.normalize();
    pose[r].p_world = Vec3(get(r, "x_m"), get(r, "y_m"), get(r, "z_m"));
    pose[r].R_world_platform = q.toRotationMatrix();
  }
  IdentificationLog log;
  log.had_derivatives = has_vel && has_acc;
  if (need_kinematics || has_lengths)
    for (std::size_t r = 0; r < n; ++r) {
      KinSample s;
      s.t_s = time[r];
      s.pose = pose[r];
      s.L_m.resize(m);
      for (int i = 0; i < m; ++i) s.L_m[i] = get(r, "L" + std::to_string(i + 1) + "_m");
      log.kinematics.push_back(s);
    }
  if (need_dynamics) {
    log.applied_tensions = has_applied;
    const auto h = static_cast<std::size_t>(half_window);
    const std::size_t first = log.had_derivatives ? 0 : h;
    const std::size_t last = log.had_derivatives ? n : n - h;
    std::vector<Eigen::Vector3d> pos(n), rot(n);
    for (std::size_t r = 0; r < n; ++r) pos[r] = pose[r].p_world;
    // Per row: 1 slack (clipped or a tension <= 0), 2 saturated (a tension above t_max_N).
    std::vector<int> bad(n, 0);
    for (std::size_t r = 0; r < n; ++r) {
      double lo = INFINITY;
      bool saturated = false;  // some cable above its own t_max_N
      for (std::size_t i = 0; i < tension_cols.size(); ++i) {
        const double ti = get(r, tension_cols[i]);
        lo = std::min(lo, ti);
        saturated |= t_max_N != nullptr && ti > (*t_max_N)[static_cast<Eigen::Index>(i)];
      }
      if ((has_clipped && get(r, "clipped") != 0.0) || !(lo > 0.0))
        bad[r] = 1;
      else if (saturated)
        bad[r] = 2;
    }
    const std::size_t hw = log.had_derivatives ? 0 : h;
    for (std::size_t k = first; k < last; ++k) {
      int worst = 0;
      for (std::size_t j = k - hw; j <= k + hw; ++j)
        if (bad[j] != 0 && (worst == 0 || bad[j] == 1)) worst = bad[j];
      if (worst == 1) ++log.excluded_slack;
      if (worst == 2) ++log.excluded_saturated;
      if (worst != 0 && exclude_slack_saturated) continue;
      DynSample s;
      s.t_s = time[k];
      s.pose = pose[k];
      s.tensions_N.resize(m);
      for (int i = 0; i < m; ++i)
        s.tensions_N[i] = get(k, tension_cols[static_cast<std::size_t>(i)]);
      Vec3 v, a, w, al;
      if (!has_vel || !has_acc) {
        local_quadratic(time, pos, k, half_window, v, a);
        for (std::size_t j = k - h; j <= k + h; ++j)
          rot[j] = log_so3(pose[j].R_world_platform * pose[k].R_world_platform.transpose());
        local_quadratic(time, rot, k, half_window, w, al);
      }
      if (has_vel) {
        v = Vec3(get(k, vel[0]), get(k, vel[1]), get(k, vel[2]));
        w = Vec3(get(k, vel[3]), get(k, vel[4]), get(k, vel[5]));
      }
      if (has_acc) {
        a = Vec3(get(k, acc[0]), get(k, acc[1]), get(k, acc[2]));
        al = Vec3(get(k, acc[3]), get(k, acc[4]), get(k, acc[5]));
      }
      s.twist << v, w;
      s.accel << a, al;
      if (!s.twist.allFinite() || !s.accel.allFinite())
        throw ConfigError(path + ": row " + std::to_string(t.line_of_row[k]) +
                          ", columns t_s, x_m..qz: the velocity or acceleration derived from the "
                          "poses is not finite (values too large or times too close)");
      log.dynamics.push_back(s);
    }
  }
  return log;
}

void write_trajectory_csv(const Trajectory& traj, double rate_hz, const std::string& path) {
  std::ostringstream os;
  os << std::setprecision(17);
  os << "t,x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz,ax,ay,az,alphax,alphay,alphaz\n";
  const auto n = static_cast<long>(std::floor(traj.duration_s() * rate_hz + 1e-9)) + 1;
  Reference ref;
  Eigen::Quaterniond prev = Eigen::Quaterniond::Identity();
  for (long k = 0; k < n; ++k) {
    const double t = std::min(static_cast<double>(k) / rate_hz, traj.duration_s());
    traj.evaluate(t, ref);
    Eigen::Quaterniond q(ref.pose.R_world_platform);
    if (q.dot(prev) < 0) q.coeffs() = -q.coeffs();
    prev = q;
    os << t;
    for (int a = 0; a < 3; ++a) os << ',' << ref.pose.p_world[a];
    os << ',' << q.w() << ',' << q.x() << ',' << q.y() << ',' << q.z();
    for (int a = 0; a < 6; ++a) os << ',' << ref.twist[a];
    for (int a = 0; a < 6; ++a) os << ',' << ref.accel[a];
    os << '\n';
  }
  write_file_atomic(path, os.str());
}

}  // namespace cdpr
