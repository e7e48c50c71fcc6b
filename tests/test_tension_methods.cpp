// The distributions beyond minimum 2-norm (max_margin, min_inf_norm, mid_range, rate_limited)
// against independent answers on seeded random poses of the default robot:
//   - the null space and W^+ F here come from Eigen's SVD, not the library's factorisations;
//   - the LP optima (largest smallest slack, smallest largest tension) from enumerating every
//     vertex of the LP (every choice of n tight rows), the projections (mid_range, rate_limited)
//     from the variational inequality of a projection onto a convex polytope, checked at every
//     vertex of the feasible set: (t* - t_ref) . (v - t*) >= 0.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "cdpr/control/controller.hpp"
#include "cdpr/io/controller_json.hpp"
#include "cdpr/io/json_view.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/tension/tension_distribution.hpp"
#include "test_util.hpp"

namespace cdpr {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

struct Case {
  Mat6M W;
  Vec6 F;
};

constexpr double kTmin = 10.0, kTmax = 500.0;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Gravity plus a disturbance of up to 150 N / 15 N m (a good share beyond the feasible set);
// m = 7 drops cable 8, m = 9 adds a cable pulling the platform centre toward a random direction.
std::vector<Case> make_cases(int n, int m, std::uint64_t seed) {
  const RobotModel robot(default_robot_params());
  KinematicsData kd(robot);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<Case> cases(static_cast<std::size_t>(n));
  for (auto& c : cases) {
    inverse_kinematics(robot, test::random_pose(rng), kd);
    const Mat6M W8 = structure_matrix(kd);
    c.W.resize(6, m);
    for (int j = 0; j < std::min(m, 8); ++j) c.W.col(j) = W8.col(j);
    for (int j = 8; j < m; ++j) {
      Vec6 w = Vec6::Zero();
      w.head<3>() = test::random_vec6(rng, 1.0).head<3>().normalized();
      c.W.col(j) = w;
    }
    const double amp = u01(rng);
    Vec6 d = test::random_vec6(rng, 1.0);
    d.head<3>() *= 150.0 * amp;
    d.tail<3>() *= 15.0 * amp;
    c.F = Vec6(0, 0, 5.0 * kGravity_m_s2, 0, 0, 0) + d;
  }
  return cases;
}

// Independent affine parametrisation t = t0 + N lambda of W t = F (SVD).
struct Affine {
  VectorXd t0;
  MatrixXd N;
};
Affine affine(const Mat6M& W, const Vec6& F) {
  const MatrixXd Wd = W;
  Eigen::JacobiSVD<MatrixXd> svd(Wd, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const int m = static_cast<int>(W.cols());
  Affine a;
  a.t0 = svd.solve(VectorXd(F));
  a.N = svd.matrixV().rightCols(m - 6);
  return a;
}

// Every vertex x of {A x <= b} (rows of A: n <= 7 entries), with tolerance: every choice of n
// rows solved by Gaussian elimination with partial pivoting, kept if it satisfies all rows.
std::vector<VectorXd> vertices(const MatrixXd& A, const VectorXd& b, double tol) {
  const int K = static_cast<int>(A.rows()), n = static_cast<int>(A.cols());
  std::vector<VectorXd> out;
  int idx[7];
  for (int k = 0; k < n; ++k) idx[k] = k;
  double rows[64][8];
  for (int r = 0; r < K; ++r) {
    for (int j = 0; j < n; ++j) rows[r][j] = A(r, j);
    rows[r][n] = b[r];
  }
  double scale = 1.0;
  for (int r = 0; r < K; ++r) scale = std::max(scale, std::abs(b[r]));
  while (true) {
    double a[7][8], x[7];
    for (int k = 0; k < n; ++k)
      for (int j = 0; j <= n; ++j) a[k][j] = rows[idx[k]][j];
    bool ok = true;
    for (int c = 0; c < n && ok; ++c) {
      int p = c;
      for (int r = c + 1; r < n; ++r)
        if (std::abs(a[r][c]) > std::abs(a[p][c])) p = r;
      ok = std::abs(a[p][c]) > 1e-10;
      for (int j = 0; j <= n; ++j) std::swap(a[p][j], a[c][j]);
      for (int r = c + 1; r < n && ok; ++r) {
        const double f = a[r][c] / a[c][c];
        for (int j = c; j <= n; ++j) a[r][j] -= f * a[c][j];
      }
    }
    if (ok) {
      for (int c = n - 1; c >= 0; --c) {
        double v = a[c][n];
        for (int j = c + 1; j < n; ++j) v -= a[c][j] * x[j];
        x[c] = v / a[c][c];
      }
      bool inside = true;
      for (int r = 0; r < K && inside; ++r) {
        double v = -rows[r][n];
        for (int j = 0; j < n; ++j) v += rows[r][j] * x[j];
        inside = v <= tol * scale;
      }
      if (inside) out.push_back(Eigen::Map<const VectorXd>(x, n));
    }
    int p = n - 1;
    while (p >= 0 && idx[p] == K - n + p) --p;
    if (p < 0) break;
    ++idx[p];
    for (int q = p + 1; q < n; ++q) idx[q] = idx[q - 1] + 1;
  }
  return out;
}

// The strips lo <= t0 + N lambda <= hi as rows of A lambda <= b.
void strips(const Affine& a, const TensionBounds& bd, MatrixXd& A, VectorXd& b) {
  const int m = static_cast<int>(a.N.rows()), r = static_cast<int>(a.N.cols());
  A.resize(2 * m, r);
  b.resize(2 * m);
  for (int i = 0; i < m; ++i) {
    A.row(2 * i) = -a.N.row(i);
    b[2 * i] = a.t0[i] - bd.lo[i];
    A.row(2 * i + 1) = a.N.row(i);
    b[2 * i + 1] = bd.hi[i] - a.t0[i];
  }
}

// Brute force: max over lambda of the smallest slack (vertices of the LP in (lambda, s)).
double brute_max_slack(const Affine& a, const TensionBounds& bd) {
  MatrixXd As;
  VectorXd bs;
  strips(a, bd, As, bs);
  const int r = static_cast<int>(a.N.cols());
  MatrixXd A(As.rows(), r + 1);
  A.leftCols(r) = As;
  A.col(r).setOnes();  // s <= slack
  double best = -kInf;
  for (const VectorXd& x : vertices(A, bs, 1e-9)) best = std::max(best, x[r]);
  return best;
}

// Brute force: min over the feasible lambda of max_i t_i (vertices of the LP in (lambda, z)).
double brute_min_max(const Affine& a, const TensionBounds& bd) {
  MatrixXd As;
  VectorXd bs;
  strips(a, bd, As, bs);
  const int m = static_cast<int>(a.N.rows()), r = static_cast<int>(a.N.cols());
  MatrixXd A = MatrixXd::Zero(3 * m, r + 1);
  VectorXd b(3 * m);
  A.topLeftCorner(2 * m, r) = As;
  b.head(2 * m) = bs;
  for (int i = 0; i < m; ++i) {  // t0_i + n_i . lambda - z <= 0
    A.block(2 * m + i, 0, 1, r) = a.N.row(i);
    A(2 * m + i, r) = -1.0;
    b[2 * m + i] = -a.t0[i];
  }
  double best = kInf;
  for (const VectorXd& x : vertices(A, b, 1e-9)) best = std::min(best, x[r]);
  return best;
}

// max over the vertices v of the feasible set of -(t - t_ref) . (t_v - t) / |t - t_ref|: <= ~0
// exactly when t is the projection of t_ref onto the set.
double projection_defect(const Affine& a, const TensionBounds& bd, const VectorXd& t,
                         const VectorXd& t_ref) {
  MatrixXd A;
  VectorXd b;
  strips(a, bd, A, b);
  const VectorXd g = t - t_ref;
  const double gn = std::max(1.0, g.norm());
  double worst = -kInf;
  for (const VectorXd& l : vertices(A, b, 1e-9)) {
    const VectorXd tv = a.t0 + a.N * l;
    worst = std::max(worst, -g.dot(tv - t) / gn);
  }
  return worst;
}

double slack(const VecM& t, const TensionBounds& b) {
  return std::min((t - b.lo).minCoeff(), (b.hi - t).minCoeff());
}

const TensionMethodEntry& entry(const char* name) { return tension_method_registry().at(name); }

TEST(TensionMethods, MaxMarginIsTheLargestSmallestSlack) {
  const TensionMethodEntry& e = entry("max_margin");
  for (const auto& [m, n] : {std::pair{8, 10000}, {7, 10000}, {9, 2000}}) {
    const auto cases = make_cases(n, m, 1000 + static_cast<std::uint64_t>(m));
    const TensionBounds bd = test::bounds(cases[0].W, kTmin, kTmax);
    int feasible = 0, infeasible = 0, checked = 0;
    for (std::size_t k = 0; k < cases.size(); ++k) {
      const Case& c = cases[k];
      VecM t;
      const TdResult res = e.solve(c.W, c.F, bd, t);
      ASSERT_EQ(t.size(), m);
      EXPECT_LT((c.W * t - c.F).norm(), 1e-9) << m << " " << k;
      const Affine a = affine(c.W, c.F);
      // The exact value by vertex enumeration on a share of the cases (all for m = 7, 8).
      if (m <= 8 || k % 4 == 0) {
        const double sb = brute_max_slack(a, bd);
        EXPECT_NEAR(slack(t, bd), sb, 1e-7) << m << " " << k;
        ASSERT_EQ(res.status == TdStatus::Optimal, sb >= -1e-9) << m << " " << k;
        ++checked;
      }
      if (res.status == TdStatus::Optimal) {
        ++feasible;
        EXPECT_LT(res.bound_violation_N, 1e-8);
      } else {
        ++infeasible;
        EXPECT_EQ(res.status, TdStatus::Infeasible);
      }
    }
    EXPECT_GT(feasible, n / 10) << m;
    EXPECT_GT(infeasible, n / 50) << m;
    EXPECT_GT(checked, n / 5) << m;
  }
}

TEST(TensionMethods, MaxMarginAgreesWithTheVertexEnumerationOfTheSlack) {
  // detail::max_uniform_slack (the workspace analysis' slack) is the same optimum.
  const auto cases = make_cases(2000, 8, 77);
  const TensionBounds bd = test::bounds(cases[0].W, kTmin, kTmax);
  for (const Case& c : cases) {
    VecM t;
    entry("max_margin").solve(c.W, c.F, bd, t);
    EXPECT_NEAR(slack(t, bd), tension_slack(c.W, c.F, bd), 1e-7);
  }
}

TEST(TensionMethods, MaxMarginTieTakesTheMinimumNormMaximiser) {
  // A cable whose range is narrowed to 2 N about its tension at the max-margin point (where
  // every slack exceeds 1 N): its slack alone caps the optimum at s* = 1 N, attained along a
  // segment of its centre line in the lambda-plane (a tie). The rule picks the segment's point
  // of minimum |t|_2: the reference solver on the bounds shrunk by s*, that cable fixed.
  const auto cases = make_cases(300, 8, 5);
  int ties = 0;
  for (const Case& c : cases) {
    TensionBounds bd = test::bounds(c.W, kTmin, kTmax);
    const Affine a = affine(c.W, c.F);
    VecM t_mm;
    if (entry("max_margin").solve(c.W, c.F, bd, t_mm).status != TdStatus::Optimal) continue;
    if (slack(t_mm, bd) < 5.0 || a.N.row(0).norm() < 0.1) continue;
    bd.lo[0] = t_mm[0] - 1.0;
    bd.hi[0] = t_mm[0] + 1.0;
    VecM t;
    const TdResult res = entry("max_margin").solve(c.W, c.F, bd, t);
    ASSERT_EQ(res.status, TdStatus::Optimal);
    EXPECT_NEAR(slack(t, bd), 1.0, 1e-7);
    TensionBounds shrunk(bd.lo.array() + 1.0, bd.hi.array() - 1.0);
    shrunk.lo[0] = shrunk.hi[0] = t_mm[0];
    VecM tr;
    ASSERT_EQ(tension_method("reference").solve(c.W, c.F, shrunk, tr).status, TdStatus::Optimal);
    EXPECT_LT((t - tr).cwiseAbs().maxCoeff(), 1e-5);
    ++ties;
  }
  EXPECT_GT(ties, 50);
}

TEST(TensionMethods, MinInfNormIsTheSmallestLargestTension) {
  const TensionMethodEntry& e = entry("min_inf_norm");
  for (const auto& [m, n] : {std::pair{8, 10000}, {7, 10000}, {9, 1000}}) {
    const auto cases = make_cases(n, m, 2000 + static_cast<std::uint64_t>(m));
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> ulo(0.0, 40.0), uhi(150.0, 500.0);
    int feasible = 0, infeasible = 0;
    for (std::size_t k = 0; k < cases.size(); ++k) {
      const Case& c = cases[k];
      TensionBounds bd = test::bounds(c.W, kTmin, kTmax);
      if (k % 2 == 1)  // per-cable bounds on every other case
        for (int i = 0; i < m; ++i) {
          bd.lo[i] = ulo(rng);
          bd.hi[i] = uhi(rng);
        }
      VecM t;
      const TdResult res = e.solve(c.W, c.F, bd, t);
      ASSERT_EQ(t.size(), m);
      EXPECT_LT((c.W * t - c.F).norm(), 1e-9) << m << " " << k;
      const Affine a = affine(c.W, c.F);
      const double zb = brute_min_max(a, bd);
      ASSERT_EQ(res.status == TdStatus::Optimal, zb < kInf) << m << " " << k;
      if (res.status != TdStatus::Optimal) {
        ++infeasible;
        EXPECT_EQ(res.status, TdStatus::Infeasible);
        continue;
      }
      ++feasible;
      EXPECT_LT(res.bound_violation_N, 1e-8);
      EXPECT_NEAR(t.maxCoeff(), zb, 1e-7 * std::max(1.0, zb)) << m << " " << k;
    }
    EXPECT_GT(feasible, n / 10) << m;
    EXPECT_GT(infeasible, n / 50) << m;
  }
}

TEST(TensionMethods, MidRangeIsTheProjectionOfTheMidRange) {
  const TensionMethodEntry& e = entry("mid_range");
  for (const auto& [m, n] : {std::pair{8, 10000}, {7, 10000}, {9, 2000}}) {
    const auto cases = make_cases(n, m, 3000 + static_cast<std::uint64_t>(m));
    const TensionBounds bd = test::bounds(cases[0].W, kTmin, kTmax);
    const VectorXd t_ref = VectorXd::Constant(m, 0.5 * (kTmin + kTmax));
    int feasible = 0, closed = 0;
    for (std::size_t k = 0; k < cases.size(); ++k) {
      const Case& c = cases[k];
      VecM t, tc;
      const TdResult res = e.solve(c.W, c.F, bd, t);
      EXPECT_LT((c.W * t - c.F).norm(), 1e-9) << m << " " << k;
      const TdResult rc = tension_method("closed_form").solve(c.W, c.F, bd, tc);
      // The reference's verdict on feasibility is the same question (the set is not empty).
      if (res.status != TdStatus::Optimal) {
        EXPECT_EQ(res.status, TdStatus::Infeasible);
        EXPECT_LT(tension_slack(c.W, c.F, bd), 1e-9) << m << " " << k;
        continue;
      }
      ++feasible;
      EXPECT_LT(res.bound_violation_N, 1e-8);
      if (rc.status == TdStatus::Feasible) {  // Pott's closed form is the unconstrained optimum
        ++closed;
        EXPECT_LT((t - tc).cwiseAbs().maxCoeff(), 1e-8) << m << " " << k;
      }
      if (m <= 8 || k % 4 == 0) {
        const Affine a = affine(c.W, c.F);
        EXPECT_LT(projection_defect(a, bd, VectorXd(t), t_ref), 1e-6) << m << " " << k;
      }
    }
    EXPECT_GT(feasible, n / 10) << m;
    EXPECT_GT(closed, n / 50) << m;
    EXPECT_LT(closed, feasible) << m;  // and some cases where the bounds bind
  }
}

TEST(TensionMethods, RateLimitHoldsSampleToSample) {
  // A platform moving along a line with a wrench that drifts and, now and then, jumps: the
  // change per call is bounded by delta whenever the status is Optimal, the answer is the
  // min-norm point of the limited set (projection of 0), and where the limit was dropped
  // (Feasible) the limited set is indeed empty.
  const RobotModel robot(default_robot_params());
  KinematicsData kd(robot);
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const TensionMethodEntry& e = entry("rate_limited");
  TdWorkspace ws;
  ws.rate_limit_N = 4.0;
  const TensionBounds bd = robot.tension_bounds();
  VecM t_prev;
  bool have_prev = false;
  int limited = 0, dropped = 0, binding = 0;
  Vec6 dist = Vec6::Zero();
  for (int k = 0; k < 4000; ++k) {
    Pose pose;
    pose.p_world = Vec3(0.2 * std::sin(0.003 * k), 0.15 * std::cos(0.002 * k), 0.05);
    inverse_kinematics(robot, pose, kd);
    const Mat6M W = structure_matrix(kd);
    Vec6 step = test::random_vec6(rng, 1.0);  // N and 0.1 N m per call
    const double u = u01(rng);
    if (u < 0.01)
      step = test::random_vec6(rng, 60.0);  // a jump
    else if (u < 0.16)
      step = test::random_vec6(rng, 20.0 * u01(rng));  // smaller ones, of every size
    step.tail<3>() *= 0.1;
    dist = (dist + step).cwiseMax(-60.0).cwiseMin(60.0);
    dist.tail<3>() = dist.tail<3>().cwiseMax(-6.0).cwiseMin(6.0);
    const Vec6 F = robot.gravity_wrench(pose.R_world_platform) + dist;
    VecM t;
    const TdResult res = e.solve_ws(W, F, bd, t, ws);
    ASSERT_TRUE(td_success(res.status) || res.status == TdStatus::Infeasible) << k;
    EXPECT_LT((W * t - F).norm(), 1e-9) << k;
    if (td_success(res.status)) {
      EXPECT_LT(res.bound_violation_N, 1e-8) << k;
    }
    if (have_prev && td_success(res.status)) {
      const TensionBounds lim(bd.lo.array().max(t_prev.array() - ws.rate_limit_N).matrix(),
                              bd.hi.array().min(t_prev.array() + ws.rate_limit_N).matrix());
      const Affine a = affine(W, F);
      const bool empty = (lim.lo.array() > lim.hi.array()).any() || brute_max_slack(a, lim) < 0.0;
      if (res.status == TdStatus::Optimal) {
        ++limited;
        EXPECT_FALSE(empty) << k;
        EXPECT_LE((t - t_prev).cwiseAbs().maxCoeff(), ws.rate_limit_N + 1e-8) << k;
        VecM tu;
        tension_method("exact").solve(W, F, bd, tu);
        if ((tu - t).cwiseAbs().maxCoeff() > 1e-6) ++binding;
        if (k % 10 == 0) {
          EXPECT_LT(projection_defect(a, lim, VectorXd(t), VectorXd::Zero(t.size())), 1e-6) << k;
        }
      } else {
        ++dropped;
        EXPECT_EQ(res.status, TdStatus::Feasible);
        EXPECT_TRUE(empty) << k;
      }
    }
    have_prev = td_success(res.status);
    if (have_prev) t_prev = t;
  }
  std::printf("rate limit: %d kept (%d binding), %d dropped\n", limited, binding, dropped);
  EXPECT_GT(limited, 2000);
  EXPECT_GT(binding, 20);  // the limit changed the answer
  EXPECT_GT(dropped, 5);   // the jumps could not be followed within the limit
}

TEST(TensionMethods, BadInputGivesTheStatusOfTheExactMethod) {
  const Case c = make_cases(1, 8, 3)[0];
  Mat6M rank5 = c.W;
  rank5.row(5) = 2.0 * rank5.row(4);
  const Mat6M five = c.W.leftCols(5);
  Mat6M nanW = c.W;
  nanW(3, 2) = std::numeric_limits<double>::quiet_NaN();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const char* name : {"max_margin", "min_inf_norm", "mid_range", "rate_limited"}) {
    const TensionMethodEntry& e = entry(name);
    EXPECT_TRUE(e.realtime) << name;
    for (int with_ws = 0; with_ws < 2; ++with_ws) {
      TdWorkspace ws;
      auto run = [&](const Mat6M& W, const Vec6& F, const TensionBounds& b, VecM& t) {
        return with_ws ? e.solve_ws(W, F, b, t, ws) : e.solve(W, F, b, t);
      };
      VecM t;
      EXPECT_EQ(run(rank5, c.F, test::bounds(rank5, kTmin, kTmax), t).status, TdStatus::Degenerate)
          << name;
      EXPECT_TRUE(t.allFinite());
      EXPECT_EQ(run(five, c.F, test::bounds(five, kTmin, kTmax), t).status, TdStatus::Degenerate)
          << name;
      EXPECT_EQ(t.size(), 5);
      EXPECT_EQ(run(nanW, c.F, test::bounds(nanW, kTmin, kTmax), t).status, TdStatus::InvalidInput)
          << name;
      EXPECT_TRUE(t.allFinite());
      EXPECT_EQ(run(c.W, c.F, test::bounds(c.W, nan, kTmax), t).status, TdStatus::InvalidInput)
          << name;
      EXPECT_EQ(run(c.W, c.F, test::bounds(c.W, kTmax, kTmin), t).status, TdStatus::InvalidInput)
          << name;
      EXPECT_TRUE(t.allFinite());
      Vec6 big;
      big << 3000, -2000, 1000, 300, -200, 100;
      EXPECT_EQ(run(c.W, c.F + big, test::bounds(c.W, kTmin, kTmax), t).status,
                TdStatus::Infeasible)
          << name;
      EXPECT_LT((c.W * t - c.F - big).norm(), 1e-8) << name;  // the compromise keeps W t = F
    }
  }
}

TEST(TensionMethods, RateLimitOfZeroOrLessIsAConfigurationError) {
  ControllerConfig cfg;
  cfg.tension_distribution = "rate_limited";
  std::string why;
  EXPECT_TRUE(cfg.validate(&why)) << why;
  for (const double bad : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN()}) {
    cfg.tension_rate_limit_N = bad;
    EXPECT_FALSE(cfg.validate(&why));
    EXPECT_NE(why.find("tension_rate_limit_N"), std::string::npos) << why;
  }
  // From a scenario's controller object: the error names the field and the value.
  const nlohmann::json j = {{"tension_distribution", "rate_limited"}, {"tension_rate_limit_N", 0}};
  try {
    controller_config_from_json(JsonView(j, "s.json", "controller"));
    ADD_FAILURE() << "accepted a rate limit of 0";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("tension_rate_limit_N"), std::string::npos) << e.what();
  }
  const nlohmann::json ok = {{"tension_distribution", "rate_limited"},
                             {"tension_rate_limit_N", 7.5}};
  EXPECT_EQ(controller_config_from_json(JsonView(ok, "s.json", "controller")).tension_rate_limit_N,
            7.5);
}

}  // namespace
}  // namespace cdpr
