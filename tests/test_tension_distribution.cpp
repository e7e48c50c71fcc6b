// Tension distribution identities on seeded random poses of the default robot:
//   W t = F and the bounds wherever a method reports success; the exact polygon method, the
//   active-set QP and the Ceres reference agree (tensions and verdict); the closed forms never
//   claim a bound-violating solution; bad input gives a status and finite tensions; the
//   tension guard keeps the wrench and restores the bounds.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/tension/tension_distribution.hpp"
#include "test_util.hpp"

namespace cdpr {
namespace {

struct Case {
  Mat6M W;
  Vec6 F;
};

// Gravity wrench [0, 0, m g, 0, 0, 0] (m = 5 kg) plus a disturbance whose size is drawn per case
// up to 150 N / 15 N m, so that a good share of the cases lie beyond the feasible set.
std::vector<Case> make_cases(int n, std::uint64_t seed) {
  const RobotModel robot(default_robot_params());
  KinematicsData kd(robot);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<Case> cases(static_cast<std::size_t>(n));
  for (auto& c : cases) {
    inverse_kinematics(robot, test::random_pose(rng), kd);
    c.W = structure_matrix(kd);
    const double amp = u01(rng);
    Vec6 d = test::random_vec6(rng, 1.0);
    d.head<3>() *= 150.0 * amp;
    d.tail<3>() *= 15.0 * amp;
    c.F = Vec6(0, 0, 5.0 * kGravity_m_s2, 0, 0, 0) + d;
  }
  return cases;
}

constexpr double kTmin = 10.0, kTmax = 500.0;
constexpr double kWrenchTol = 1e-9, kBoundTol = 1e-8, kAgreeTol = 1e-6;

double violation(const VecM& t) {
  double v = 0.0;
  for (int i = 0; i < t.size(); ++i) v = std::max({v, kTmin - t[i], t[i] - kTmax});
  return v;
}

bool finite(const VecM& t) { return t.allFinite(); }

const std::vector<Case>& cases10k() {
  static const std::vector<Case> c = make_cases(10000, 20261213);
  return c;
}

TEST(TensionDistribution, SuccessMeansWrenchAndBoundsHold) {
  // Every registered real-time method, so a new one is held to the same contract unedited.
  for (const TensionMethodEntry* e : tension_method_registry().entries()) {
    if (!e->realtime) continue;
    const char* mth = e->name.c_str();
    int ok = 0;
    for (const Case& c : cases10k()) {
      VecM t;
      const TdResult r = e->solve(c.W, c.F, test::bounds(c.W, kTmin, kTmax), t);
      ASSERT_EQ(t.size(), 8);
      ASSERT_TRUE(finite(t)) << mth;
      const double res = (c.W * t - c.F).norm();
      // Two evaluations of W t - F in different orders differ by at most 2 gamma_9 (|W| |t| +
      // |F|) per component (Higham, "Accuracy and Stability of Numerical Algorithms", §3.1),
      // gamma_9 ~ 9 u; 32 u leaves a margin.
      const double round = 32.0 * 0x1p-53 * (c.W.cwiseAbs() * t.cwiseAbs() + c.F.cwiseAbs()).norm();
      EXPECT_NEAR(r.residual_N, res, 1e-13 + round);
      EXPECT_NEAR(r.bound_violation_N, violation(t), 1e-12);
      if (td_success(r.status)) {
        ++ok;
        EXPECT_LT(res, kWrenchTol) << mth;
        EXPECT_LT(violation(t), kBoundTol) << mth;
      } else {
        EXPECT_EQ(r.status, TdStatus::Infeasible) << mth;
        if (e->name != "improved_closed_form") {  // its rank-loss exit is no compromise
          // Every non-reference compromise keeps the wrench and reports its bound violation.
          EXPECT_LT(res, kWrenchTol) << mth;
          EXPECT_GT(r.bound_violation_N, 0.0) << mth;
        }
      }
    }
    std::printf("%-22s success on %5d / %zu cases\n", mth, ok, cases10k().size());
  }
}

TEST(TensionDistribution, ExactAndActiveSetAgreeAndDominateBaselines) {
  int feasible = 0, infeasible = 0;
  for (const Case& c : cases10k()) {
    VecM te, ta, tp, tc, ti;
    const TdResult re =
        tension_method("exact").solve(c.W, c.F, test::bounds(c.W, kTmin, kTmax), te);
    const TdResult ra =
        tension_method("active_set").solve(c.W, c.F, test::bounds(c.W, kTmin, kTmax), ta);
    const TdResult rp =
        tension_method("pseudo_inverse").solve(c.W, c.F, test::bounds(c.W, kTmin, kTmax), tp);
    const TdResult rc =
        tension_method("closed_form").solve(c.W, c.F, test::bounds(c.W, kTmin, kTmax), tc);
    const TdResult ri =
        tension_method("improved_closed_form").solve(c.W, c.F, test::bounds(c.W, kTmin, kTmax), ti);
    ASSERT_EQ(re.status == TdStatus::Optimal, ra.status == TdStatus::Optimal);
    if (re.status == TdStatus::Optimal) {
      ++feasible;
      EXPECT_LT((te - ta).cwiseAbs().maxCoeff(), kAgreeTol);
      // Any feasible solution has a norm no smaller than the optimum.
      if (td_success(rc.status)) {
        EXPECT_LE(te.norm(), tc.norm() + 1e-9);
      }
      if (td_success(ri.status)) {
        EXPECT_LE(te.norm(), ti.norm() + 1e-9);
      }
      if (td_success(rp.status)) {
        EXPECT_LT((te - tp).cwiseAbs().maxCoeff(), kAgreeTol);
      }
    } else {
      ++infeasible;
      EXPECT_EQ(re.status, TdStatus::Infeasible);
      // A baseline that found tensions would prove the polygon non-empty.
      EXPECT_FALSE(td_success(rp.status));
      EXPECT_FALSE(td_success(rc.status));
      EXPECT_FALSE(td_success(ri.status));
    }
    // Pott's improved closed form starts from the closed form: it cannot find fewer.
    if (td_success(rc.status)) {
      EXPECT_TRUE(td_success(ri.status));
    }
  }
  std::printf("exact: %d feasible, %d infeasible\n", feasible, infeasible);
  // Both verdicts must be well represented, or the agreement above proves little.
  EXPECT_GT(feasible, 1000);
  EXPECT_GT(infeasible, 1000);
}

// The Ceres reference costs ~0.2 ms per solve: all 10,000 cases take about 2 s.
TEST(TensionDistribution, ExactMatchesCeresReference) {
  int both = 0;
  double worst = 0.0;
  for (std::size_t k = 0; k < cases10k().size(); ++k) {
    const Case& c = cases10k()[k];
    VecM te, tr;
    const TdResult re =
        tension_method("exact").solve(c.W, c.F, test::bounds(c.W, kTmin, kTmax), te);
    const TdResult rr =
        tension_method("reference").solve(c.W, c.F, test::bounds(c.W, kTmin, kTmax), tr);
    ASSERT_TRUE(finite(tr));
    EXPECT_LT(violation(tr), kBoundTol);
    ASSERT_EQ(re.status == TdStatus::Optimal, rr.status == TdStatus::Optimal)
        << "case " << k << " exact " << to_string(re.status) << " reference "
        << to_string(rr.status) << " ref residual " << rr.residual_N << " exact violation "
        << re.bound_violation_N;
    if (rr.status == TdStatus::Optimal) {
      ++both;
      EXPECT_LT(rr.residual_N, kWrenchTol);
      worst = std::max(worst, (te - tr).cwiseAbs().maxCoeff());
    }
  }
  std::printf("reference: %d feasible of %zu, worst |t_exact - t_ref| = %.3g N\n", both,
              cases10k().size(), worst);
  EXPECT_LT(worst, kAgreeTol);
  EXPECT_GT(both, 1000);
}

// W with one cable removed (m = 7) or with an extra cable (m = 9, 10): the active set and the
// exact entry point (which falls back to it) against the reference.
TEST(TensionDistribution, ActiveSetMatchesReferenceForOtherCableCounts) {
  std::mt19937_64 rng(7);
  const auto& all = cases10k();
  for (int m : {7, 9, 10}) {
    int feasible = 0;
    for (int k = 0; k < 300; ++k) {
      const Case& c = all[static_cast<std::size_t>(k)];
      Mat6M W(6, m);
      for (int j = 0; j < std::min(m, 8); ++j) W.col(j) = c.W.col(j);
      for (int j = 8; j < m; ++j) {  // a cable pulling the platform centre toward a random point
        Vec6 w = Vec6::Zero();
        w.head<3>() = test::random_vec6(rng, 1.0).head<3>().normalized();
        W.col(j) = w;
      }
      VecM ta, tr;
      const TdResult ra =
          tension_method("active_set").solve(W, c.F, test::bounds(W, kTmin, kTmax), ta);
      const TdResult rr =
          tension_method("reference").solve(W, c.F, test::bounds(W, kTmin, kTmax), tr);
      ASSERT_EQ(ta.size(), m);
      ASSERT_EQ(ra.status == TdStatus::Optimal, rr.status == TdStatus::Optimal) << "m " << m;
      if (ra.status == TdStatus::Optimal) {
        ++feasible;
        EXPECT_LT(ra.residual_N, kWrenchTol);
        EXPECT_LT(violation(ta), kBoundTol);
        EXPECT_LT((ta - tr).cwiseAbs().maxCoeff(), kAgreeTol) << "m " << m;
      } else {
        EXPECT_LT(ra.residual_N, kWrenchTol);  // compromise keeps the wrench
      }
    }
    EXPECT_GT(feasible, 30) << "m " << m;
  }
}

TEST(TensionDistribution, DegenerateAndNonFiniteInputsGiveStatus) {
  const Case& c = cases10k()[0];
  const char* const methods[] = {"pseudo_inverse", "closed_form", "improved_closed_form",
                                 "exact",          "active_set",  "reference"};
  Mat6M rank5 = c.W;
  rank5.row(5) = 2.0 * rank5.row(4);  // dependent rows: rank 5
  Mat6M planar = c.W;
  planar.row(2).setZero();  // no cable can pull along z
  const Mat6M five = c.W.leftCols(5);
  Mat6M nanW = c.W;
  nanW(3, 2) = std::numeric_limits<double>::quiet_NaN();
  Vec6 infF = c.F;
  infF[1] = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const char* name : methods) {
    const TdSolveFn mth = tension_method(name).solve;
    VecM t;
    EXPECT_EQ(mth(rank5, c.F, test::bounds(rank5, kTmin, kTmax), t).status, TdStatus::Degenerate);
    EXPECT_TRUE(finite(t));
    EXPECT_EQ(mth(planar, c.F, test::bounds(planar, kTmin, kTmax), t).status, TdStatus::Degenerate);
    EXPECT_TRUE(finite(t));
    EXPECT_EQ(mth(five, c.F, test::bounds(five, kTmin, kTmax), t).status, TdStatus::Degenerate);
    EXPECT_EQ(t.size(), 5);
    EXPECT_TRUE(finite(t));
    EXPECT_EQ(mth(nanW, c.F, test::bounds(nanW, kTmin, kTmax), t).status, TdStatus::InvalidInput);
    EXPECT_TRUE(finite(t));
    EXPECT_EQ(mth(c.W, infF, test::bounds(c.W, kTmin, kTmax), t).status, TdStatus::InvalidInput);
    EXPECT_TRUE(finite(t));
    EXPECT_EQ(mth(c.W, c.F, test::bounds(c.W, nan, kTmax), t).status, TdStatus::InvalidInput);
    EXPECT_TRUE(finite(t));
    EXPECT_EQ(mth(c.W, c.F, test::bounds(c.W, kTmax, kTmin), t).status, TdStatus::InvalidInput);
    EXPECT_TRUE(finite(t));
  }
  VecM t = VecM::Constant(8, 20.0);
  t[3] = nan;
  EXPECT_EQ(guard_tensions(c.W, test::bounds(c.W, kTmin, kTmax), t).status, TdStatus::InvalidInput);
  EXPECT_TRUE(finite(t));
  t = VecM::Constant(8, 20.0);
  EXPECT_EQ(guard_tensions(rank5, test::bounds(rank5, kTmin, kTmax), t).status,
            TdStatus::Degenerate);
  EXPECT_TRUE(finite(t));
  EXPECT_EQ(tension_slack(rank5, c.F, test::bounds(rank5, kTmin, kTmax)),
            -std::numeric_limits<double>::infinity());
}

// The controllers' use: optimal tensions for the model wrench plus a joint-space PD term that
// may push some cables below t_min.
TEST(TensionGuard, KeepsWrenchAndRestoresBounds) {
  std::mt19937_64 rng(99);
  int restored = 0, infeasible = 0, untouched = 0;
  for (std::size_t k = 0; k < 10000; ++k) {
    const Case& c = cases10k()[k];
    VecM t0;
    if (tension_method("exact").solve(c.W, c.F, test::bounds(c.W, kTmin, kTmax), t0).status !=
        TdStatus::Optimal)
      continue;
    VecM t = t0;
    for (int i = 0; i < t.size(); ++i) t[i] += 40.0 * test::random_vec6(rng, 1.0)[0];
    const VecM t_in = t;
    const Vec6 w_in = c.W * t_in;
    const TdResult r = guard_tensions(c.W, test::bounds(c.W, kTmin, kTmax), t);
    ASSERT_TRUE(finite(t));
    EXPECT_LT((c.W * t - w_in).norm(), kWrenchTol);
    EXPECT_NEAR(r.residual_N, (c.W * (t - t_in)).norm(), 1e-12);
    // Same verdict as distributing the wrench of t_in from scratch.
    VecM tf;
    const TdResult rf =
        tension_method("active_set").solve(c.W, w_in, test::bounds(c.W, kTmin, kTmax), tf);
    ASSERT_EQ(r.status == TdStatus::Optimal, rf.status == TdStatus::Optimal);
    if (r.status == TdStatus::Optimal) {
      EXPECT_LT(violation(t), kBoundTol);
      if (violation(t_in) == 0.0) {
        ++untouched;
        EXPECT_EQ(t, t_in);  // already within bounds: no shift
      } else {
        ++restored;
      }
      // Minimal shift: the guard's |dt| is no larger than the shift to the min-norm solution.
      EXPECT_LE((t - t_in).norm(), (tf - t_in).norm() + 1e-9);
    } else {
      ++infeasible;
      EXPECT_GT(r.bound_violation_N, 0.0);
    }
  }
  std::printf("guard: %d restored, %d already feasible, %d infeasible\n", restored, untouched,
              infeasible);
  EXPECT_GT(restored, 1000);
}

// The uniform slack s: the bounds shrunk by s (less a hair) are still feasible, shrunk by a bit
// more they are not; and an infeasible wrench's exact compromise violates the bounds by -s.
TEST(TensionSlack, IsTheLargestFeasibleShrinkOfTheBounds) {
  int pos = 0, neg = 0;
  for (std::size_t k = 0; k < 2000; ++k) {
    const Case& c = cases10k()[k];
    const double s = tension_slack(c.W, c.F, test::bounds(c.W, kTmin, kTmax));
    ASSERT_TRUE(std::isfinite(s));
    VecM t;
    const TdResult r = tension_method("exact").solve(c.W, c.F, test::bounds(c.W, kTmin, kTmax), t);
    if (s > 1e-6) {
      ++pos;
      EXPECT_EQ(r.status, TdStatus::Optimal);
      EXPECT_EQ(tension_method("exact")
                    .solve(c.W, c.F, test::bounds(c.W, kTmin + s - 1e-7, kTmax - s + 1e-7), t)
                    .status,
                TdStatus::Optimal);
      EXPECT_EQ(tension_method("active_set")
                    .solve(c.W, c.F, test::bounds(c.W, kTmin + s + 1e-5, kTmax - s - 1e-5), t)
                    .status,
                TdStatus::Infeasible);
    } else if (s < -1e-6) {
      ++neg;
      EXPECT_EQ(r.status, TdStatus::Infeasible);
      EXPECT_NEAR(r.bound_violation_N, -s, 1e-9);
    }
  }
  EXPECT_GT(pos, 200);
  EXPECT_GT(neg, 200);
}

TEST(TensionDistribution, RegistryHasTheBuiltInMethods) {
  // Every built-in under its name, only "reference" flagged non-real-time, and a method's
  // workspace entry from a fresh workspace gives its plain entry's tensions, bit for bit.
  const char* const kBuiltIns[] = {"pseudo_inverse", "closed_form", "improved_closed_form",
                                   "exact",          "active_set",  "reference",
                                   "min_inf_norm",   "mid_range",   "max_margin",
                                   "rate_limited"};
  const RobotModel robot(default_robot_params());
  KinematicsData kin(robot);
  Pose pose;
  pose.p_world = Vec3(0.1, -0.2, 0.05);
  inverse_kinematics(robot, pose, kin);
  const Mat6M W = structure_matrix(kin);
  const Vec6 F = robot.gravity_wrench(pose.R_world_platform) + Vec6::Constant(3.0);
  for (const char* name : kBuiltIns) {
    const TensionMethodEntry* e = tension_method_registry().find(name);
    ASSERT_NE(e, nullptr) << name;
    EXPECT_EQ(e->realtime, std::string(name) != "reference") << name;
    ASSERT_NE(e->solve, nullptr) << name;
    VecM t, t_ws;
    const TdResult r = e->solve(W, F, robot.tension_bounds(), t);
    if (e->solve_ws == nullptr) continue;
    TdWorkspace ws;
    const TdResult r_ws = e->solve_ws(W, F, robot.tension_bounds(), t_ws, ws);
    EXPECT_EQ(r.status, r_ws.status) << name;
    EXPECT_EQ(t, t_ws) << name;
  }
  EXPECT_EQ(tension_method_registry().find("Exact"), nullptr);
  EXPECT_THROW(tension_method_registry().at("Exact"), ConfigError);
}

}  // namespace
}  // namespace cdpr

namespace cdpr {
namespace {

// Regression: at (nearly) symmetric poses several cables have equal null-space rows, so the
// polygon has coincident edges through one vertex. The exact method must still agree with the
// active-set method there (it once moved far along a near-parallel edge: tensions of -112 N).
TEST(TensionDistribution, ExactMethodIsRobustAtSymmetricPoses) {
  const RobotModel robot(default_robot_params());
  KinematicsData kd(robot);
  std::mt19937_64 rng(99);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 20000; ++k) {
    Pose x;
    x.p_world = Vec3(0.0, 0.0, (k % 2) ? 0.1 : 0.0);
    const double scale = std::pow(10.0, -6.0 - (k % 7));  // 1e-6 .. 1e-12 off symmetry
    x.p_world += scale * Vec3(n(rng), n(rng), n(rng));
    inverse_kinematics(robot, x, kd);
    const Mat6M W = -kd.J.transpose();
    Vec6 F = robot.gravity_wrench(Mat3::Identity());
    for (int j = 0; j < 6; ++j) F[j] += scale * n(rng);
    VecM te, ta;
    const TdResult re = tension_method("exact").solve(W, F, test::bounds(W, 10.0, 500.0), te);
    const TdResult ra = tension_method("active_set").solve(W, F, test::bounds(W, 10.0, 500.0), ta);
    ASSERT_EQ(re.status, TdStatus::Optimal) << k;
    ASSERT_EQ(ra.status, TdStatus::Optimal) << k;
    ASSERT_LT((te - ta).cwiseAbs().maxCoeff(), 1e-6) << k;
    ASSERT_GE(te.minCoeff(), 10.0 - 1e-6) << k;
  }
}

}  // namespace
}  // namespace cdpr

namespace cdpr {
namespace {

// The m = 8 null space by pivoted Gauss-Jordan elimination (detail::null_space_m8), with the pivot
// order searched or reused from an earlier call, against the
// identities it must satisfy: W N = 0 to rounding, N^T N = I (so full column rank), the same
// null space as the Householder QR (equal projectors N N^T), W t0 = F and t0 orthogonal to N (the
// minimum-norm solution). Besides random poses, W is altered so that a 6 x 6 block of it is
// singular or nearly so (a cable column replaced by a combination of five others, or two cables
// made parallel): the pivoting must pick a different block, with no loss of accuracy.
TEST(TensionNullSpace, LuNullSpaceIsExactIncludingNearSingularBlocks) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int tested = 0;
  for (std::size_t k = 0; k < 3000; ++k) {
    const Case& c = cases10k()[k];
    Mat6M W = c.W;
    const int variant = static_cast<int>(k % 3);
    const double eps = variant == 0 ? 0.0 : std::pow(10.0, -4.0 - static_cast<double>(k % 11));
    if (variant == 1) {  // column j a combination of five others (+ eps): block singular
      const int j = static_cast<int>(k % 8);
      Vec6 col = Vec6::Zero();
      for (int q = 1; q <= 5; ++q) col += u(rng) * c.W.col((j + q) % 8);
      W.col(j) = col + eps * test::random_vec6(rng, 1.0);
    } else if (variant == 2) {  // two parallel cables (+ eps)
      const int i = static_cast<int>(k % 8), j = (i + 1 + static_cast<int>(k % 7)) % 8;
      W.col(j) = (0.5 + std::abs(u(rng))) * W.col(i) + eps * test::random_vec6(rng, 1.0);
    }
    // Every other case reuses one factor, so the LU first tries the previous case's pivot order
    // (a stale one: the cases are unrelated) and falls back to the search when it fails the
    // threshold test; the others start from the identity order.
    static detail::WFactor stale;
    detail::WFactor fresh, qr;
    detail::WFactor& lu = k % 2 == 0 ? stale : fresh;
    VecM t_lu, t_qr;
    const bool ok_qr = detail::factor_w(W, qr, true, &c.F, &t_qr);
    const bool ok_lu = detail::null_space_m8(W, lu, &c.F, &t_lu);
    ASSERT_EQ(ok_lu, ok_qr) << k;
    if (!ok_lu) continue;
    ++tested;
    ASSERT_EQ(lu.N.rows(), 8);
    ASSERT_EQ(lu.N.cols(), 2);
    const MatMM N = lu.N;
    const double wscale = W.cwiseAbs().maxCoeff();
    EXPECT_LT((W * N).cwiseAbs().maxCoeff(), 1e-13 * wscale) << k;
    EXPECT_LT((N.transpose() * N - Eigen::Matrix2d::Identity()).cwiseAbs().maxCoeff(), 1e-14) << k;
    const MatMM Nq = qr.N;
    EXPECT_LT((N * N.transpose() - Nq * Nq.transpose()).cwiseAbs().maxCoeff(), 1e-9) << k;
    EXPECT_LT((W * t_lu - c.F).norm(), 1e-9) << k;
    EXPECT_LT((N.transpose() * t_lu).cwiseAbs().maxCoeff(), 1e-9) << k;
    EXPECT_LT((t_lu - t_qr).cwiseAbs().maxCoeff(), 1e-7) << k;
  }
  EXPECT_GT(tested, 2500);
  // Rank-deficient W (dependent rows, a zero row) and m != 8 are refused.
  Mat6M rank5 = cases10k()[0].W;
  rank5.row(5) = 2.0 * rank5.row(4);
  Mat6M planar = cases10k()[0].W;
  planar.row(2).setZero();
  detail::WFactor f;
  EXPECT_FALSE(detail::null_space_m8(rank5, f));
  EXPECT_FALSE(detail::null_space_m8(planar, f));
  EXPECT_FALSE(detail::null_space_m8(cases10k()[0].W.leftCols(7), f));
}

// A workspace (factor reuse, polygon warm start) changes nothing beyond rounding: along a slowly
// moving pose, as in a control loop, the exact method and the guard give the tensions and the
// verdicts of the stateless calls. The warm start is exercised: the active set persists.
TEST(TensionWorkspace, WarmStartAndReuseGiveTheStatelessAnswers) {
  const RobotModel robot(default_robot_params());
  KinematicsData kd(robot);
  TdWorkspace ws;
  std::mt19937_64 rng(17);
  int vertices = 0;
  for (int k = 0; k < 20000; ++k) {
    const double s = 1e-3 * k;
    Pose x;
    x.p_world = Vec3(0.3 * std::sin(s), 0.8 * std::cos(0.7 * s), 0.15 * std::sin(1.3 * s));
    x.R_world_platform = exp_so3(Vec3(0.2 * std::sin(0.5 * s), 0.1 * std::cos(s), 0.2));
    inverse_kinematics(robot, x, kd);
    const Mat6M W = structure_matrix(kd);
    Vec6 F = robot.gravity_wrench(x.R_world_platform);
    F.head<3>() += 120.0 * Vec3(std::sin(3 * s), std::cos(2 * s), std::sin(5 * s));
    F.tail<3>() += 12.0 * Vec3(std::cos(3 * s), std::sin(4 * s), std::cos(s));
    VecM tw, tc;
    const TdResult rw =
        tension_method("exact").solve_ws(W, F, test::bounds(W, 10.0, 500.0), tw, ws);
    const TdResult rc = tension_method("exact").solve(W, F, test::bounds(W, 10.0, 500.0), tc);
    ASSERT_EQ(rw.status, rc.status) << k;
    ASSERT_LT((tw - tc).cwiseAbs().maxCoeff(), 1e-9) << k;
    if (ws.active[1] >= 0) ++vertices;
    // The guard on a perturbation, reusing the distribution's null space.
    VecM gw = tw, gc = tw;
    for (int i = 0; i < gw.size(); ++i) gw[i] = gc[i] += 30.0 * test::random_vec6(rng, 1.0)[0];
    const TdResult qw = guard_tensions(W, test::bounds(W, 10.0, 500.0), gw, ws);
    const TdResult qc = guard_tensions(W, test::bounds(W, 10.0, 500.0), gc);
    ASSERT_EQ(qw.status, qc.status) << k;
    ASSERT_LT((gw - gc).cwiseAbs().maxCoeff(), 1e-9) << k;
  }
  EXPECT_GT(vertices, 1000);  // optima at a vertex, whose warm start is the KKT test
}

}  // namespace
}  // namespace cdpr

namespace cdpr {
namespace {

// Unequal per-cable bounds: lo_i in [0, 40] N, hi_i in [150, 500] N, drawn per case.
TensionBounds random_bounds(std::mt19937_64& rng, int m) {
  std::uniform_real_distribution<double> ulo(0.0, 40.0), uhi(150.0, 500.0);
  TensionBounds b = TensionBounds::uniform(m, 0.0, 0.0);
  for (int i = 0; i < m; ++i) {
    b.lo[i] = ulo(rng);
    b.hi[i] = uhi(rng);
  }
  return b;
}

double violation(const VecM& t, const TensionBounds& b) {
  double v = 0.0;
  for (int i = 0; i < t.size(); ++i) v = std::max({v, b.lo[i] - t[i], t[i] - b.hi[i]});
  return v;
}

// Each cable's own bounds hold wherever a method reports success, W t = F, and the exact and
// active-set methods agree with the Ceres reference (its dual clips each cable to its own
// bounds, an independent formulation) on the optimum and on the verdict.
TEST(TensionDistributionPerCable, ExactAndActiveSetMatchReference) {
  std::mt19937_64 rng(31);
  int feasible = 0, infeasible = 0;
  for (int k = 0; k < 600; ++k) {
    const Case& c = cases10k()[static_cast<std::size_t>(k)];
    const TensionBounds b = random_bounds(rng, 8);
    VecM te, ta, tr;
    const TdResult re = tension_method("exact").solve(c.W, c.F, b, te);
    const TdResult ra = tension_method("active_set").solve(c.W, c.F, b, ta);
    const TdResult rr = tension_method("reference").solve(c.W, c.F, b, tr);
    ASSERT_EQ(re.status == TdStatus::Optimal, rr.status == TdStatus::Optimal) << k;
    ASSERT_EQ(ra.status == TdStatus::Optimal, rr.status == TdStatus::Optimal) << k;
    if (re.status != TdStatus::Optimal) {
      ++infeasible;
      continue;
    }
    ++feasible;
    EXPECT_LT((c.W * te - c.F).norm(), kWrenchTol) << k;
    EXPECT_LT((c.W * ta - c.F).norm(), kWrenchTol) << k;
    EXPECT_LT(violation(te, b), kBoundTol) << k;
    EXPECT_LT(violation(ta, b), kBoundTol) << k;
    EXPECT_LT((te - tr).cwiseAbs().maxCoeff(), kAgreeTol) << k;
    EXPECT_LT((ta - tr).cwiseAbs().maxCoeff(), kAgreeTol) << k;
  }
  EXPECT_GT(feasible, 100);
  EXPECT_GT(infeasible, 10);
}

// The same for m = 7, 9 and 10 (the active set, and the exact entry point's fallback to it).
TEST(TensionDistributionPerCable, OtherCableCountsMatchReference) {
  std::mt19937_64 rng(32);
  for (int m : {7, 9, 10}) {
    int feasible = 0;
    for (int k = 0; k < 200; ++k) {
      const Case& c = cases10k()[static_cast<std::size_t>(k)];
      Mat6M W(6, m);
      for (int j = 0; j < std::min(m, 8); ++j) W.col(j) = c.W.col(j);
      for (int j = 8; j < m; ++j) {
        Vec6 w = Vec6::Zero();
        w.head<3>() = test::random_vec6(rng, 1.0).head<3>().normalized();
        W.col(j) = w;
      }
      const TensionBounds b = random_bounds(rng, m);
      VecM ta, tr;
      const TdResult ra = tension_method("exact").solve(W, c.F, b, ta);
      const TdResult rr = tension_method("reference").solve(W, c.F, b, tr);
      ASSERT_EQ(ra.status == TdStatus::Optimal, rr.status == TdStatus::Optimal) << m << " " << k;
      if (ra.status != TdStatus::Optimal) continue;
      ++feasible;
      EXPECT_LT((W * ta - c.F).norm(), kWrenchTol);
      EXPECT_LT(violation(ta, b), kBoundTol);
      EXPECT_LT((ta - tr).cwiseAbs().maxCoeff(), kAgreeTol) << m << " " << k;
    }
    EXPECT_GT(feasible, 10) << "m " << m;
  }
}

// The guard restores each cable's own bounds without changing the wrench; the slack is the
// exact margin to each cable's own bounds (feasible just inside it, infeasible just beyond).
TEST(TensionDistributionPerCable, GuardAndSlackUseEachCablesBounds) {
  std::mt19937_64 rng(33);
  int guarded = 0, slack_checked = 0;
  for (int k = 0; k < 300; ++k) {
    const Case& c = cases10k()[static_cast<std::size_t>(k)];
    const TensionBounds b = random_bounds(rng, 8);
    VecM t;
    if (tension_method("exact").solve(c.W, c.F, b, t).status != TdStatus::Optimal) continue;
    VecM tg = t;
    for (int i = 0; i < 8; ++i) tg[i] += 30.0 * test::random_vec6(rng, 1.0)[0];
    const Vec6 w_in = c.W * tg;
    const TdResult g = guard_tensions(c.W, b, tg);
    if (g.status == TdStatus::Optimal) {
      ++guarded;
      EXPECT_LT(violation(tg, b), kBoundTol) << k;
      EXPECT_LT((c.W * tg - w_in).norm(), kWrenchTol) << k;
    }
    const double s = tension_slack(c.W, c.F, b);
    ASSERT_GT(s, -1e-9) << k;  // the wrench is feasible, so the slack is not negative
    const double half_gap = 0.5 * (b.hi - b.lo).minCoeff();
    if (s + 1e-5 >= half_gap) continue;  // shrinking by more would invert a cable's bounds
    ++slack_checked;
    EXPECT_EQ(tension_method("exact").solve(c.W, c.F, b.shrunk(s - 1e-7), t).status,
              TdStatus::Optimal)
        << k;
    EXPECT_NE(tension_method("active_set").solve(c.W, c.F, b.shrunk(s + 1e-5), t).status,
              TdStatus::Optimal)
        << k;
  }
  EXPECT_GT(guarded, 50);
  EXPECT_GT(slack_checked, 50);
}

// A robot file with one cable's minimum raised: at the home pose under gravity, the uniform
// optimum has cable 3 below 60 N; with t_min = 60 N on cable 3 alone the answer moves to hold
// cable 3 at or above 60 N, the others within 10 to 500 N, matching the reference.
TEST(TensionDistributionPerCable, RobotWithRaisedMinimumOnOneCable) {
  RobotParams p = default_robot_params();
  const RobotModel uniform(p);
  p.cable_limits.resize(8);
  p.cable_limits[3].t_min_N = 60.0;
  const RobotModel raised(p);
  KinematicsData kd(raised);
  inverse_kinematics(raised, Pose{}, kd);
  const Mat6M W = structure_matrix(kd);
  const Vec6 G = raised.gravity_wrench(Mat3::Identity());
  VecM tu, t, tr;
  ASSERT_EQ(tension_method("exact").solve(W, G, uniform.tension_bounds(), tu).status,
            TdStatus::Optimal);
  ASSERT_LT(tu[3], 60.0);  // otherwise the raised bound would not bind
  ASSERT_EQ(tension_method("exact").solve(W, G, raised.tension_bounds(), t).status,
            TdStatus::Optimal);
  ASSERT_EQ(tension_method("reference").solve(W, G, raised.tension_bounds(), tr).status,
            TdStatus::Optimal);
  EXPECT_GE(t[3], 60.0 - kBoundTol);
  for (int i = 0; i < 8; ++i) {
    if (i == 3) continue;
    EXPECT_GE(t[i], 10.0 - kBoundTol) << i;
    EXPECT_LE(t[i], 500.0 + kBoundTol) << i;
  }
  EXPECT_LT((W * t - G).norm(), kWrenchTol);
  EXPECT_LT((t - tr).cwiseAbs().maxCoeff(), kAgreeTol);
}

// Bounds of the wrong size are invalid input, with finite tensions.
TEST(TensionDistributionPerCable, BoundsOfTheWrongSizeAreInvalid) {
  const Case& c = cases10k()[0];
  VecM t;
  const TensionBounds seven = TensionBounds::uniform(7, 10.0, 500.0);
  EXPECT_EQ(tension_method("exact").solve(c.W, c.F, seven, t).status, TdStatus::InvalidInput);
  EXPECT_EQ(t.size(), 8);
  EXPECT_TRUE(t.allFinite());
  EXPECT_EQ(tension_slack(c.W, c.F, seven), -std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace cdpr
