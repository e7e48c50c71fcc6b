// Trajectory identities: analytic derivatives against central finite differences, rest at
// both ends, the helix's geometry, CSV round trips and the convergence order of the spline,
// and the exact text of the loaders' error messages.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <new>
#include <random>
#include <string>
#include <vector>

#include "cdpr/io/trajectory_json.hpp"
#include "cdpr/model/so3.hpp"
#include "cdpr/trajectory/trajectory.hpp"
#include "test_util.hpp"

// Counts heap allocations while g_count_allocations is set (to show evaluate() never allocates).
namespace {
std::atomic<bool> g_count_allocations{false};
std::atomic<long> g_allocations{0};
}  // namespace

// noinline: GCC 12 otherwise inlines the replacement delete next to library calls of the
// built-in new and warns -Wmismatched-new-delete, although both replacements pair malloc/free.
__attribute__((noinline)) void* operator new(std::size_t n) {
  if (g_count_allocations.load()) ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
__attribute__((noinline)) void operator delete(void* p) noexcept { std::free(p); }
__attribute__((noinline)) void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace cdpr {
namespace {

constexpr double kPi = 3.14159265358979323846;

Reference at(const Trajectory& traj, double t) {
  Reference r;
  traj.evaluate(t, r);
  return r;
}

/// Central differences of the trajectory itself: v = dp/dt, omega = vee(log(R(t+h) R(t-h)^T))/2h
/// (the world-frame rate, docs/MODEL.md §Conventions), accel = d(twist)/dt. Returns the largest
/// deviation from the analytic twist and acceleration over `times`.
struct FdError {
  double twist = 0.0, accel = 0.0;
};

FdError finite_difference_error(const Trajectory& traj, const std::vector<double>& times,
                                double h) {
  FdError e;
  for (double t : times) {
    const Reference r = at(traj, t), rp = at(traj, t + h), rm = at(traj, t - h);
    Vec6 twist_fd;
    twist_fd.head<3>() = (rp.pose.p_world - rm.pose.p_world) / (2.0 * h);
    twist_fd.tail<3>() =
        log_so3(rp.pose.R_world_platform * rm.pose.R_world_platform.transpose()) / (2.0 * h);
    const Vec6 accel_fd = (rp.twist - rm.twist) / (2.0 * h);
    e.twist = std::max(e.twist, (twist_fd - r.twist).cwiseAbs().maxCoeff());
    e.accel = std::max(e.accel, (accel_fd - r.accel).cwiseAbs().maxCoeff());
  }
  return e;
}

std::vector<double> sample_times(double t0, double t1, int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(t0, t1);
  std::vector<double> ts;
  for (int i = 0; i < count; ++i) ts.push_back(u(rng));
  return ts;
}

double rotation_distance(const Mat3& A, const Mat3& B) { return log_so3(A * B.transpose()).norm(); }

// A helix with non-default values everywhere, so that no default can hide a mistake.
HelixParams odd_helix() {
  HelixParams p;
  p.p0_m = Vec3(0.1, -0.2, 0.05);
  p.R0 = exp_so3(Vec3(0.2, -0.1, 0.3));
  p.radius_m = 0.15;
  p.height_m = -0.1;
  p.turns = 1.25;
  p.duration_s = 3.0;
  p.axis = Vec3(0.0, 2.0, 1.0);  // not unit: make_helix normalises it
  p.amplitude_rad = 0.3;
  return p;
}

// Central differences with h = 1e-5 have truncation error h^2/6 |x'''| (|x'''| is of order
// r (2 pi n / T)^3 * 6 < 100 here, so < 2e-9) and rounding error ~ eps |x| / h ~ 1e-11.
constexpr double kFdStep_s = 1e-5;
constexpr double kFdTol = 1e-7;

TEST(Trajectory, HelixDerivativesMatchFiniteDifferences) {
  for (const HelixParams& p : {HelixParams{}, odd_helix()}) {
    const auto traj = make_helix(p);
    const FdError e =
        finite_difference_error(*traj, sample_times(-0.3, p.duration_s + 0.3, 500, 7), kFdStep_s);
    EXPECT_LT(e.twist, kFdTol) << traj->describe();
    EXPECT_LT(e.accel, kFdTol) << traj->describe();
  }
}

TEST(Trajectory, HelixStartsAndEndsAtRestOnThePath) {
  for (const HelixParams& p : {HelixParams{}, odd_helix()}) {
    const auto traj = make_helix(p);
    EXPECT_DOUBLE_EQ(traj->duration_s(), p.duration_s);
    EXPECT_DOUBLE_EQ(recommended_end_time_s(*traj), p.duration_s + 0.5);
    for (double t : {-1.0, 0.0, p.duration_s, p.duration_s + 1.0}) {
      const Reference r = at(*traj, t);
      EXPECT_EQ(r.twist.cwiseAbs().maxCoeff(), 0.0) << "t = " << t;
      EXPECT_EQ(r.accel.cwiseAbs().maxCoeff(), 0.0) << "t = " << t;
    }
    const Reference r0 = at(*traj, 0.0);
    EXPECT_LT((r0.pose.p_world - p.p0_m).norm(), 1e-15);
    EXPECT_LT(rotation_distance(r0.pose.R_world_platform, p.R0), 1e-15);
    // At t = T: theta = 2 pi n, s = 1.
    const double th = 2.0 * kPi * p.turns;
    const Reference r1 = at(*traj, p.duration_s);
    const Vec3 p1 =
        p.p0_m + Vec3(p.radius_m * (std::cos(th) - 1.0), p.radius_m * std::sin(th), p.height_m);
    EXPECT_LT((r1.pose.p_world - p1).norm(), 1e-14);
    const Mat3 R1 = exp_so3(p.amplitude_rad * std::sin(th) * p.axis.normalized()) * p.R0;
    EXPECT_LT(rotation_distance(r1.pose.R_world_platform, R1), 1e-14);
  }
}

TEST(Trajectory, HelixLiesOnItsCylinderAndWobblesAboutItsAxis) {
  const HelixParams p = odd_helix();
  const auto traj = make_helix(p);
  const Vec3 centre = p.p0_m - Vec3(p.radius_m, 0.0, 0.0);  // the cylinder's axis passes here
  for (double t : sample_times(0.0, p.duration_s, 200, 11)) {
    const Reference r = at(*traj, t);
    const Vec3 d = r.pose.p_world - centre;
    EXPECT_NEAR(std::hypot(d.x(), d.y()), p.radius_m, 1e-15);
    // z rises monotonically from p0.z to p0.z + h with the same s as the angle: z - z0 = h s and
    // theta = 2 pi n s, so (z - z0)/h equals the unwrapped angle / (2 pi n).
    const double s = (r.pose.p_world.z() - p.p0_m.z()) / p.height_m;
    EXPECT_GE(s, -1e-15);
    EXPECT_LE(s, 1.0 + 1e-15);
    const double th = 2.0 * kPi * p.turns * s;
    EXPECT_NEAR(d.x(), p.radius_m * std::cos(th), 1e-14);
    EXPECT_NEAR(d.y(), p.radius_m * std::sin(th), 1e-14);
    // R R0^T is a rotation by A sin(theta) about the fixed axis; omega is along that axis.
    const Vec3 phi = log_so3(r.pose.R_world_platform * p.R0.transpose());
    EXPECT_LT((phi - p.amplitude_rad * std::sin(th) * p.axis.normalized()).norm(), 1e-14);
    EXPECT_LT(r.twist.tail<3>().cross(p.axis).norm(), 1e-15);
  }
}

TEST(Trajectory, HelixRejectsBadParameters) {
  HelixParams p;
  p.axis = Vec3::Zero();
  try {
    make_helix(p);
    FAIL() << "zero axis accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "helix: axis: expected a finite nonzero vector, got [0, 0, 0]");
  }
  p = HelixParams{};
  p.duration_s = 0.0;
  EXPECT_THROW(make_helix(p), ConfigError);
  p = HelixParams{};
  p.R0(0, 0) = 2.0;
  EXPECT_THROW(make_helix(p), ConfigError);
}

TEST(Trajectory, PointToPointDerivativesAndEnds) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Pose a = test::random_pose(rng, 1.0), b = test::random_pose(rng, 1.0);
    const double T = 0.5 + trial * 0.2;
    const auto traj = make_point_to_point(a, b, T);
    const FdError e =
        finite_difference_error(*traj, sample_times(-0.2, T + 0.2, 100, 5), kFdStep_s);
    // Every component is c s(t) with c from dp or phi (omega_fd is exact in form: R(t+h) R(t-h)^T
    // = exp((s(t+h) - s(t-h)) phi)). Central differences err by h^2/6 times the third derivative:
    // |s'''| <= 60/T^3 for the twist and |s''''| <= 360/T^4 for the acceleration.
    const Vec3 phi = log_so3(b.R_world_platform * a.R_world_platform.transpose());
    const double c =
        std::max((b.p_world - a.p_world).cwiseAbs().maxCoeff(), phi.cwiseAbs().maxCoeff());
    const double h2 = kFdStep_s * kFdStep_s / 6.0;
    EXPECT_LT(e.twist, 2.0 * h2 * c * 60.0 / std::pow(T, 3) + 1e-9);
    EXPECT_LT(e.accel, 2.0 * h2 * c * 360.0 / std::pow(T, 4) + 1e-9);
    for (double t : {-1.0, 0.0, T, T + 1.0}) {
      const Reference r = at(*traj, t);
      EXPECT_EQ(r.twist.cwiseAbs().maxCoeff(), 0.0);
      EXPECT_EQ(r.accel.cwiseAbs().maxCoeff(), 0.0);
    }
    EXPECT_LT((at(*traj, 0.0).pose.p_world - a.p_world).norm(), 1e-15);
    EXPECT_LT(rotation_distance(at(*traj, 0.0).pose.R_world_platform, a.R_world_platform), 1e-15);
    EXPECT_LT((at(*traj, T).pose.p_world - b.p_world).norm(), 1e-14);
    EXPECT_LT(rotation_distance(at(*traj, T).pose.R_world_platform, b.R_world_platform), 1e-14);
    // s(1/2) = 1/2 by the quintic's symmetry: halfway in position and in rotation angle.
    const Reference mid = at(*traj, 0.5 * T);
    EXPECT_LT((mid.pose.p_world - 0.5 * (a.p_world + b.p_world)).norm(), 1e-15);
    EXPECT_LT(
        (log_so3(mid.pose.R_world_platform * a.R_world_platform.transpose()) - 0.5 * phi).norm(),
        1e-14);
    // Peak speed of the quintic, s'(1/2) = 15/(8 T).
    EXPECT_NEAR(mid.twist.head<3>().norm(), 15.0 / (8.0 * T) * (b.p_world - a.p_world).norm(),
                1e-13);
  }
  EXPECT_THROW(make_point_to_point(Pose{}, Pose{}, 0.0), ConfigError);
}

TEST(Trajectory, HoldIsConstant) {
  std::mt19937_64 rng(4);
  const Pose x = test::random_pose(rng);
  const auto traj = make_hold(x, 2.0);
  EXPECT_DOUBLE_EQ(recommended_end_time_s(*traj), 2.5);
  for (double t : {-1.0, 0.0, 1.0, 5.0}) {
    const Reference r = at(*traj, t);
    EXPECT_EQ(r.pose.p_world, x.p_world);
    EXPECT_EQ(r.pose.R_world_platform, x.R_world_platform);
    EXPECT_EQ(r.twist, Vec6::Zero());
    EXPECT_EQ(r.accel, Vec6::Zero());
  }
}

// ---------------------------------------------------------------------------------------------
// CSV

class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "cdpr_traj_XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    dir_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    const std::string path = file(name);
    std::ofstream(path) << text;
    return path;
  }
  std::string dir() const { return dir_.string(); }

 private:
  std::filesystem::path dir_;
};

std::string num17(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

/// Samples `traj` at t = 0, dt, ..., T into CSV; `flip_odd` negates the quaternion on odd rows.
std::string helix_csv(const Trajectory& traj, double dt, bool vel, bool acc,
                      bool flip_odd = false) {
  std::string s = "t,x,y,z,qw,qx,qy,qz";
  if (vel) s += ",vx,vy,vz,wx,wy,wz";
  if (acc) s += ",ax,ay,az,alphax,alphay,alphaz";
  s += "\n";
  const int n = static_cast<int>(std::lround(traj.duration_s() / dt));
  for (int i = 0; i <= n; ++i) {
    const double t = i * dt;
    const Reference r = at(traj, t);
    Quat q(r.pose.R_world_platform);
    if (flip_odd && (i % 2 == 1)) q.coeffs() = -q.coeffs();
    s += num17(t);
    for (int k = 0; k < 3; ++k) s += "," + num17(r.pose.p_world[k]);
    for (double c : {q.w(), q.x(), q.y(), q.z()}) s += "," + num17(c);
    if (vel)
      for (int k = 0; k < 6; ++k) s += "," + num17(r.twist[k]);
    if (acc)
      for (int k = 0; k < 6; ++k) s += "," + num17(r.accel[k]);
    s += "\n";
  }
  return s;
}

struct Deviation {
  double pose = 0.0, twist = 0.0, accel = 0.0;
};

/// Largest deviation of `b` from `a` over `times`; the pose deviation is the larger of the
/// position error (m) and the rotation angle error (rad).
Deviation deviation(const Trajectory& a, const Trajectory& b, const std::vector<double>& times) {
  Deviation d;
  for (double t : times) {
    const Reference ra = at(a, t), rb = at(b, t);
    d.pose = std::max({d.pose, (ra.pose.p_world - rb.pose.p_world).norm(),
                       rotation_distance(ra.pose.R_world_platform, rb.pose.R_world_platform)});
    d.twist = std::max(d.twist, (ra.twist - rb.twist).cwiseAbs().maxCoeff());
    d.accel = std::max(d.accel, (ra.accel - rb.accel).cwiseAbs().maxCoeff());
  }
  return d;
}

bool identical(const Reference& a, const Reference& b) {
  return a.pose.p_world == b.pose.p_world && a.pose.R_world_platform == b.pose.R_world_platform &&
         a.twist == b.twist && a.accel == b.accel;
}

std::vector<double> grid(double t0, double t1, int count) {
  std::vector<double> ts;
  for (int i = 0; i <= count; ++i) ts.push_back(t0 + (t1 - t0) * i / count);
  return ts;
}

TEST(TrajectoryCsv, RoundTripWithAllDerivativeColumns) {
  TempDir tmp;
  const auto helix = make_helix(odd_helix());
  const double dt = 0.01;
  const auto csv = load_csv_trajectory(tmp.write("h.csv", helix_csv(*helix, dt, true, true)));
  EXPECT_DOUBLE_EQ(csv->duration_s(), helix->duration_s());
  // At the samples the quintic Hermite pieces reproduce pose, twist and acceleration exactly
  // (up to the 17-digit text and the quaternion's rounding).
  const Deviation at_knots = deviation(*helix, *csv, grid(0.0, 3.0, 300));
  EXPECT_LT(at_knots.pose, 1e-14);
  EXPECT_LT(at_knots.twist, 1e-12);
  EXPECT_LT(at_knots.accel, 1e-11);
  // Between samples the two-point Hermite error is f^(6)(xi) tau^3 (h - tau)^3 / 6!, at most
  // h^6 |f^(6)| / 46080: about 2e-13 m here (|f^(6)| ~ 1e4 for this helix). Its k-th derivative
  // is O(h^(6-k)); the bounds below allow a factor 100 over those estimates.
  const Deviation between = deviation(*helix, *csv, sample_times(0.0, 3.0, 2000, 9));
  EXPECT_LT(between.pose, 1e-11);
  EXPECT_LT(between.twist, 1e-8);
  EXPECT_LT(between.accel, 1e-5);
  // And the orders themselves, halving the spacing: 6, 5 and 4.
  const auto coarse =
      load_csv_trajectory(tmp.write("h2.csv", helix_csv(*helix, 2.0 * dt, true, true)));
  const Deviation between2 = deviation(*helix, *coarse, sample_times(0.0, 3.0, 2000, 9));
  const double pose_order = std::log2(between2.pose / between.pose);
  const double twist_order = std::log2(between2.twist / between.twist);
  const double accel_order = std::log2(between2.accel / between.accel);
  EXPECT_GT(pose_order, 5.5);
  EXPECT_GT(twist_order, 4.5);
  EXPECT_GT(accel_order, 3.5);
  std::printf(
      "quintic Hermite convergence, dt 0.02 -> 0.01 s: orders pose %.2f, twist %.2f, "
      "accel %.2f\n",
      pose_order, twist_order, accel_order);
  // Before the start and after the end: the end poses, at rest.
  const Reference before = at(*csv, -1.0), after = at(*csv, 10.0);
  EXPECT_LT((before.pose.p_world - odd_helix().p0_m).norm(), 1e-15);
  EXPECT_LT((after.pose.p_world - at(*helix, 3.0).pose.p_world).norm(), 1e-15);
  EXPECT_EQ(before.twist, Vec6::Zero());
  EXPECT_EQ(after.accel, Vec6::Zero());
}

TEST(TrajectoryCsv, SplineDerivativesConvergeAtTheClassicalOrders) {
  // The interpolating natural cubic spline has errors O(dt^4) in value, O(dt^3) in slope and
  // O(dt^2) in curvature (Hall & Meyer, J. Approx. Theory 16, 1976). The helix has zero
  // acceleration at both ends, so the natural end condition is exact and the orders hold up to
  // the ends. Observed (dt = 0.02 -> 0.01): pose 4.0, twist 3.0, acceleration 2.0.
  TempDir tmp;
  const auto helix = make_helix(odd_helix());
  const std::vector<double> ts = sample_times(0.0, 3.0, 3000, 13);
  std::vector<Deviation> dev;
  for (double dt : {0.04, 0.02, 0.01}) {
    const auto csv = load_csv_trajectory(tmp.write("h.csv", helix_csv(*helix, dt, false, false)));
    dev.push_back(deviation(*helix, *csv, ts));
  }
  for (std::size_t k = 1; k < dev.size(); ++k) {
    const double pose_order = std::log2(dev[k - 1].pose / dev[k].pose);
    const double twist_order = std::log2(dev[k - 1].twist / dev[k].twist);
    const double accel_order = std::log2(dev[k - 1].accel / dev[k].accel);
    EXPECT_GT(pose_order, 3.7);
    EXPECT_GT(twist_order, 2.7);
    EXPECT_GT(accel_order, 1.7);
    EXPECT_LT(accel_order, 2.3);  // and not better: the spline's curvature is piecewise linear
    std::printf("spline convergence, dt %.3g -> %.3g s: orders pose %.2f, twist %.2f, accel %.2f\n",
                0.08 / std::pow(2.0, k), 0.04 / std::pow(2.0, k), pose_order, twist_order,
                accel_order);
  }
  EXPECT_LT(dev.back().pose, 1e-6);
}

TEST(TrajectoryCsv, MissingGroupComesFromTheSpline) {
  // Samples and velocities given, accelerations from the spline: the given data are matched
  // exactly at the samples, the acceleration converges like the spline's curvature.
  TempDir tmp;
  const auto helix = make_helix(odd_helix());
  const auto csv = load_csv_trajectory(tmp.write("h.csv", helix_csv(*helix, 0.01, true, false)));
  const Deviation at_knots = deviation(*helix, *csv, grid(0.0, 3.0, 300));
  EXPECT_LT(at_knots.pose, 1e-14);
  EXPECT_LT(at_knots.twist, 1e-12);
  const Deviation between = deviation(*helix, *csv, sample_times(0.0, 3.0, 1000, 17));
  EXPECT_LT(between.accel, 1e-2);
  // Accelerations given, velocities from the spline.
  const auto acc_only =
      load_csv_trajectory(tmp.write("a.csv", helix_csv(*helix, 0.01, false, true)));
  const Deviation acc_knots = deviation(*helix, *acc_only, grid(0.0, 3.0, 300));
  EXPECT_LT(acc_knots.pose, 1e-14);
  EXPECT_LT(acc_knots.accel, 1e-11);
  EXPECT_LT(deviation(*helix, *acc_only, sample_times(0.0, 3.0, 1000, 17)).twist, 1e-4);
}

TEST(TrajectoryCsv, QuaternionSignFlipsDoNotMatter) {
  TempDir tmp;
  const auto helix = make_helix(odd_helix());
  const auto plain = load_csv_trajectory(tmp.write("a.csv", helix_csv(*helix, 0.05, false, false)));
  const auto flipped =
      load_csv_trajectory(tmp.write("b.csv", helix_csv(*helix, 0.05, false, false, true)));
  // After the loader's sign fix the spline sees bitwise the same data, so the results are equal.
  for (double t : sample_times(-0.1, 3.1, 500, 19))
    EXPECT_TRUE(identical(at(*plain, t), at(*flipped, t)));
}

TEST(TrajectoryCsv, SmoothingKeepsStraightLinesAndTendsToLeastSquares) {
  TempDir tmp;
  // A straight line at constant speed has zero penalty and zero residual: every lambda returns it.
  std::string line = "t,x,y,z,qw,qx,qy,qz\n";
  for (int i = 0; i <= 10; ++i)
    line += num17(0.1 * i) + "," + num17(0.3 * 0.1 * i) + ",1,-0.5,1,0,0,0\n";
  const auto straight = load_csv_trajectory(tmp.write("line.csv", line), 0.5);
  for (double t : sample_times(0.0, 1.0, 100, 23)) {
    const Reference r = at(*straight, t);
    EXPECT_NEAR(r.pose.p_world.x(), 0.3 * t, 1e-12);
    EXPECT_NEAR(r.twist[0], 0.3, 1e-10);
    EXPECT_NEAR(r.accel[0], 0.0, 1e-8);
    EXPECT_LT(r.twist.tail<3>().norm() + r.accel.tail<3>().norm(), 1e-15);
  }
  // As lambda -> infinity the smoothing spline tends to the least-squares straight line.
  std::mt19937_64 rng(29);
  std::uniform_real_distribution<double> noise(-0.01, 0.01);
  std::string noisy = "t,x,y,z,qw,qx,qy,qz\n";
  std::vector<double> ts, xs;
  for (int i = 0; i <= 20; ++i) {
    ts.push_back(0.05 * i);
    xs.push_back(std::sin(3.0 * ts.back()) + noise(rng));
    noisy += num17(ts.back()) + "," + num17(xs.back()) + ",0,0,1,0,0,0\n";
  }
  double tm = 0, xm = 0;
  const double count = static_cast<double>(ts.size());
  for (std::size_t i = 0; i < ts.size(); ++i) tm += ts[i] / count, xm += xs[i] / count;
  double stt = 0, stx = 0;
  for (std::size_t i = 0; i < ts.size(); ++i)
    stt += (ts[i] - tm) * (ts[i] - tm), stx += (ts[i] - tm) * (xs[i] - xm);
  const double slope = stx / stt;
  const auto smooth = load_csv_trajectory(tmp.write("noisy.csv", noisy), 1e9);
  for (double t : ts) {
    EXPECT_NEAR(at(*smooth, t).pose.p_world.x(), xm + slope * (t - tm), 1e-7);
    EXPECT_NEAR(at(*smooth, t).twist[0], slope, 1e-6);
  }
}

TEST(TrajectoryCsv, CommentsBlankLinesAndColumnOrder) {
  TempDir tmp;
  const auto traj = load_csv_trajectory(tmp.write("c.csv",
                                                  "# made by hand\n"
                                                  "qw, qx, qy, qz, z, y, x, t\n"
                                                  "\n"
                                                  "1, 0, 0, 0, 3, 2, 1, 0\n"
                                                  "# a comment\n"
                                                  "1, 0, 0, 0, 3, 2, +1.5, 1\n"));
  // Two samples: the natural spline is the straight line between them.
  const Reference r = at(*traj, 0.5);
  EXPECT_NEAR(r.pose.p_world.x(), 1.25, 1e-15);
  EXPECT_NEAR(r.twist[0], 0.5, 1e-15);
  EXPECT_EQ(r.pose.p_world.y(), 2.0);
  EXPECT_EQ(r.pose.p_world.z(), 3.0);
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string csv_error(const TempDir& tmp, const std::string& text, double smoothing = 0.0) {
  const std::string path = tmp.write("traj.csv", text);
  const std::string msg = error_of([&] { load_csv_trajectory(path, smoothing); });
  const std::string prefix = path + ": ";
  return msg.rfind(prefix, 0) == 0 ? msg.substr(prefix.size()) : "(no file name) " + msg;
}

TEST(TrajectoryCsv, ErrorMessages) {
  TempDir tmp;
  const std::string head = "t,x,y,z,qw,qx,qy,qz\n";
  const std::string rest = "0,0,0,1,0,0,0";  // x..qz of a valid row
  EXPECT_EQ(csv_error(tmp, head + "0," + rest + "\n0.1," + rest + "\n0.3," + rest + "\n0.2," +
                               rest + "\n"),
            "row 5: t: times must increase, got 0.2 after 0.3");
  EXPECT_EQ(csv_error(tmp, head + "0," + rest + "\n0," + rest + "\n"),
            "row 3: t: times must increase, got 0 after 0");
  EXPECT_EQ(csv_error(tmp, head + "0,0,0,0,1.1,0,0,0\n1," + rest + "\n"),
            "row 2: qw, qx, qy, qz: expected a unit quaternion (norm within 1e-6 of 1), got "
            "norm 1.1");
  EXPECT_EQ(csv_error(tmp, "t,x,y,z,qw,qy\n"),
            "missing columns: qx, qz (required: t, x, y, z, qw, qx, qy, qz)");
  EXPECT_EQ(csv_error(tmp, "t,x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy\n"),
            "velocity columns must be all of vx, vy, vz, wx, wy, wz or none; missing: wz");
  EXPECT_EQ(csv_error(tmp, "t,x,y,z,qw,qx,qy,qz,ax,alphaz\n"),
            "acceleration columns must be all of ax, ay, az, alphax, alphay, alphaz or none; "
            "missing: ay, az, alphax, alphay");
  EXPECT_EQ(csv_error(tmp, "t,x,y,z,qw,qx,qy,qz,speed\n"),
            "row 1: unknown column \"speed\" (known: t, x, y, z, qw, qx, qy, qz, vx, vy, vz, wx, "
            "wy, wz, ax, ay, az, alphax, alphay, alphaz)");
  EXPECT_EQ(csv_error(tmp, "t,x,y,z,qw,qx,qy,qz,x\n"), "row 1: duplicate column \"x\"");
  EXPECT_EQ(csv_error(tmp, head + "0,nan,0,0,1,0,0,0\n"),
            "row 2: x: expected a finite number, got nan");
  EXPECT_EQ(csv_error(tmp, head + "0,0,inf,0,1,0,0,0\n"),
            "row 2: y: expected a finite number, got inf");
  EXPECT_EQ(csv_error(tmp, head + "0,0,0,1e,1,0,0,0\n"), "row 2: z: expected a number, got \"1e\"");
  EXPECT_EQ(csv_error(tmp, head + "0,0,0,,1,0,0,0\n"), "row 2: z: expected a number, got \"\"");
  EXPECT_EQ(csv_error(tmp, head + "0,0,0,0,1,0,0\n"), "row 2: expected 8 values, got 7");
  EXPECT_EQ(csv_error(tmp, head + "0," + rest + "\n"), "expected at least 2 data rows, got 1");
  EXPECT_EQ(csv_error(tmp, "# only a comment\n"),
            "no header row (expected columns t, x, y, z, qw, qx, qy, qz)");
  EXPECT_EQ(csv_error(tmp, head + "0," + rest + "\n1," + rest + "\n", -1.0),
            "smoothing_s3: expected a finite number >= 0, got -1");
  const auto helix = make_helix(HelixParams{});
  EXPECT_EQ(csv_error(tmp, helix_csv(*helix, 0.5, true, true), 0.1),
            "smoothing_s3 = 0.1 has no effect: the file gives all derivative columns, which are "
            "interpolated exactly");
  const std::string missing = tmp.file("nope.csv");
  EXPECT_EQ(error_of([&] { load_csv_trajectory(missing); }), missing + ": cannot open file");
}

// ---------------------------------------------------------------------------------------------
// JSON

std::unique_ptr<Trajectory> from_json(const std::string& text, const std::string& base_dir = "") {
  const nlohmann::json j = nlohmann::json::parse(text);
  return trajectory_from_json(JsonView(j, "study.json", "trajectory"), base_dir);
}

std::string json_error(const std::string& text, const std::string& base_dir = "") {
  return error_of([&] { from_json(text, base_dir); });
}

TEST(TrajectoryJson, BuildsEachType) {
  // Every helix field given: the same trajectory as make_helix with the same numbers.
  const HelixParams p = odd_helix();
  const Quat q0(p.R0);
  const auto helix =
      from_json(R"({"type": "helix", "p0_m": [0.1, -0.2, 0.05], "q0_wxyz": [)" + num17(q0.w()) +
                "," + num17(q0.x()) + "," + num17(q0.y()) + "," + num17(q0.z()) +
                R"(], "radius_m": 0.15, "height_m": -0.1, "turns": 1.25, "duration_s": 3,
          "axis": [0, 2, 1], "amplitude_rad": 0.3})");
  const auto ref = make_helix(p);
  const Deviation d = deviation(*ref, *helix, sample_times(0.0, 3.0, 100, 31));
  EXPECT_LT(d.pose + d.twist + d.accel, 1e-14);
  // Defaults: the helix of docs/MODEL.md §Trajectory.
  const auto def = from_json(R"({"type": "helix"})");
  for (double t : {0.3, 1.7, 3.9})
    EXPECT_TRUE(identical(at(*make_helix(HelixParams{}), t), at(*def, t)));
  EXPECT_DOUBLE_EQ(recommended_end_time_s(*def), 4.5);

  const auto hold =
      from_json(R"({"type": "hold", "p_m": [0.1, 0.2, 0.3], "q_wxyz": [0, 0, 0, 1]})");
  const Reference rh = at(*hold, 1.0);
  EXPECT_EQ(rh.pose.p_world, Vec3(0.1, 0.2, 0.3));
  EXPECT_LT((rh.pose.R_world_platform - Vec3(-1, -1, 1).asDiagonal().toDenseMatrix()).norm(),
            1e-15);  // half a turn about z
  EXPECT_EQ(hold->duration_s(), 0.0);

  const auto p2p = from_json(
      R"({"type": "point_to_point", "p0_m": [0, 0, 0], "p1_m": [0.2, 0, 0], "duration_s": 2})");
  EXPECT_NEAR(at(*p2p, 1.0).pose.p_world.x(), 0.1, 1e-16);
  EXPECT_EQ(p2p->duration_s(), 2.0);

  TempDir tmp;
  tmp.write("traj.csv", "t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n2,1,0,0,1,0,0,0\n");
  const auto csv =
      from_json(R"({"type": "csv", "path": "traj.csv", "smoothing_s3": 0})", tmp.dir());
  EXPECT_NEAR(at(*csv, 1.0).pose.p_world.x(), 0.5, 1e-16);
  EXPECT_EQ(csv->duration_s(), 2.0);
}

TEST(TrajectoryJson, ErrorMessages) {
  EXPECT_EQ(json_error(R"({"type": "helix", "radius": 0.2})"),
            "study.json: trajectory.radius: unknown field (expected one of: type, p0_m, q0_wxyz, "
            "radius_m, height_m, turns, duration_s, axis, amplitude_rad)");
  EXPECT_EQ(json_error(R"({"type": "helix", "radius_m": "big"})"),
            "study.json: trajectory.radius_m: expected a number, got a string");
  EXPECT_EQ(json_error(R"({"type": "helix", "p0_m": [0, 0]})"),
            "study.json: trajectory.p0_m: expected 3 numbers, got 2");
  EXPECT_EQ(json_error(R"({"type": "helix", "axis": [0, 0, 0]})"),
            "study.json: trajectory.axis: expected a nonzero vector, got [0, 0, 0]");
  EXPECT_EQ(json_error(R"({"type": "helix", "duration_s": -4})"),
            "study.json: trajectory.duration_s: expected a positive duration, got -4");
  EXPECT_EQ(json_error(R"({"type": "helix", "radius_m": -0.1})"),
            "study.json: trajectory.radius_m: expected a radius >= 0, got -0.1");
  EXPECT_EQ(json_error(R"({"type": "helix", "q0_wxyz": [1, 0, 0, 0.75]})"),
            "study.json: trajectory.q0_wxyz: expected a unit quaternion [w, x, y, z] (norm within "
            "1e-6 of 1), got norm 1.25");
  EXPECT_EQ(json_error(R"({"type": "spiral"})"),
            "study.json: trajectory.type: expected one of \"helix\", \"hold\", \"point_to_point\", "
            "\"csv\", got \"spiral\"");
  EXPECT_EQ(json_error(R"({"p_m": [0, 0, 0]})"),
            "study.json: trajectory.type: missing required field");
  EXPECT_EQ(json_error(R"({"type": "hold"})"),
            "study.json: trajectory.p_m: missing required field");
  EXPECT_EQ(json_error(R"({"type": "point_to_point", "p0_m": [0, 0, 0], "p1_m": [1, 0, 0]})"),
            "study.json: trajectory.duration_s: missing required field");
  EXPECT_EQ(json_error(R"({"type": "csv", "path": "traj.csv", "smoothing_s3": -1})"),
            "study.json: trajectory.smoothing_s3: expected a smoothing parameter >= 0, got -1");
  TempDir tmp;
  tmp.write("traj.csv", "t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n");
  EXPECT_EQ(json_error(R"({"type": "csv", "path": "traj.csv"})", tmp.dir()),
            "study.json: trajectory.path: " + tmp.file("traj.csv") +
                ": expected at least 2 data rows, got 1");
}

// ---------------------------------------------------------------------------------------------

TEST(Trajectory, EvaluateDoesNotAllocate) {
  TempDir tmp;
  const auto helix = make_helix(odd_helix());
  std::vector<std::unique_ptr<Trajectory>> trajs;
  trajs.push_back(make_helix(odd_helix()));
  trajs.push_back(make_hold(Pose{}));
  std::mt19937_64 rng(1);
  trajs.push_back(make_point_to_point(Pose{}, test::random_pose(rng), 1.0));
  trajs.push_back(load_csv_trajectory(tmp.write("a.csv", helix_csv(*helix, 0.1, false, false))));
  trajs.push_back(load_csv_trajectory(tmp.write("b.csv", helix_csv(*helix, 0.1, true, true))));
  const std::vector<double> ts = sample_times(-1.0, 4.0, 1000, 37);
  Reference r;
  double sink = 0.0;
  g_allocations = 0;
  g_count_allocations = true;
  for (const auto& traj : trajs)
    for (double t : ts) {
      traj->evaluate(t, r);
      sink += r.pose.p_world.x();
    }
  g_count_allocations = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace cdpr
