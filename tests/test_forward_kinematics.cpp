// Forward kinematics: the round trip IK -> FK recovers the pose, inconsistent lengths are reported
// as such with the least-squares residual predicted by first-order analysis, and bad input is
// rejected without solving. Both solvers (Ceres and the Eigen LM) are held to the same identities.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>

#include "cdpr/kinematics/forward_kinematics.hpp"
#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/so3.hpp"
#include "test_util.hpp"

// Counting malloc for the no-allocation test. Every heap allocation in this process (operator
// new, Eigen's aligned_malloc) ends in malloc; defining it in the executable interposes it for
// all libraries, and forwarding to glibc's __libc_malloc keeps free() valid. Not under ASan,
// which owns malloc itself.
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
#define CDPR_COUNT_MALLOC 1
namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_mallocs{0};
}  // namespace
extern "C" void* __libc_malloc(std::size_t size);
extern "C" void* malloc(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_mallocs.fetch_add(1);
  return __libc_malloc(size);
}
#endif

namespace cdpr {
namespace {

using Solver = FkResult (*)(const RobotModel&, const VecM&, const Pose&, const FkOptions&);

struct NamedSolver {
  const char* name;
  Solver solve;
};

const NamedSolver kSolvers[] = {{"ceres", &forward_kinematics}, {"lm", &forward_kinematics_lm}};

double rotation_error_rad(const Mat3& R_a, const Mat3& R_b) {
  return log_so3(R_a * R_b.transpose()).norm();
}

// The pose is recovered from lengths computed at a random pose, starting from the home pose.
// Home rather than a perturbed truth: it is the cold start (no previous estimate) and the harder
// case, up to 1.1 m and 0.3 rad away from the answer, so it also shows that no spurious local
// minimum lies between home and the workspace of test::random_pose. The warm start of a control
// loop is covered by the next test.
TEST(ForwardKinematics, RoundTripFromHomeRecoversPose) {
  const RobotModel robot(default_robot_params());
  for (const auto& solver : kSolvers) {
    std::mt19937_64 rng(20261213);
    double worst_p_m = 0.0, worst_R_rad = 0.0, worst_rms_m = 0.0;
    int not_converged = 0, max_iterations = 0;
    for (int trial = 0; trial < 1000; ++trial) {
      const Pose truth = test::random_pose(rng);
      const VecM L = cable_lengths(robot, truth);
      const FkResult fk = solver.solve(robot, L, Pose{}, FkOptions{});
      if (fk.status != FkStatus::Converged) ++not_converged;
      worst_p_m = std::max(worst_p_m, (fk.pose.p_world - truth.p_world).norm());
      worst_R_rad = std::max(worst_R_rad,
                             rotation_error_rad(fk.pose.R_world_platform, truth.R_world_platform));
      worst_rms_m = std::max(worst_rms_m, fk.rms_residual_m);
      max_iterations = std::max(max_iterations, fk.iterations);
    }
    SCOPED_TRACE(solver.name);
    EXPECT_EQ(not_converged, 0);
    EXPECT_LT(worst_p_m, 1e-9);
    EXPECT_LT(worst_R_rad, 1e-9);
    EXPECT_LT(worst_rms_m, FkOptions{}.residual_tolerance_m);
    EXPECT_LE(max_iterations, FkOptions{}.max_iterations);
    RecordProperty(std::string(solver.name) + "_max_iterations", max_iterations);
  }
}

// Warm start as in a control loop at 1 kHz: the previous estimate is within a few mm and mrad.
TEST(ForwardKinematics, RoundTripFromPerturbedTruthRecoversPose) {
  const RobotModel robot(default_robot_params());
  for (const auto& solver : kSolvers) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    double worst_p_m = 0.0, worst_R_rad = 0.0;
    for (int trial = 0; trial < 1000; ++trial) {
      const Pose truth = test::random_pose(rng);
      Pose guess = truth;
      guess.p_world += 5e-3 * Vec3(u(rng), u(rng), u(rng));
      guess.R_world_platform =
          exp_so3(5e-3 * Vec3(u(rng), u(rng), u(rng))) * truth.R_world_platform;
      const FkResult fk = solver.solve(robot, cable_lengths(robot, truth), guess, FkOptions{});
      ASSERT_EQ(fk.status, FkStatus::Converged) << solver.name << " trial " << trial;
      worst_p_m = std::max(worst_p_m, (fk.pose.p_world - truth.p_world).norm());
      worst_R_rad = std::max(worst_R_rad,
                             rotation_error_rad(fk.pose.R_world_platform, truth.R_world_platform));
    }
    SCOPED_TRACE(solver.name);
    EXPECT_LT(worst_p_m, 1e-9);
    EXPECT_LT(worst_R_rad, 1e-9);
  }
}

// Lengths made inconsistent by adding delta to cable k. To first order the best fit absorbs the
// part of delta e_k in the range of J, and the residual left is the rest: r = P delta e_k with
// P = I - J (J^T J)^-1 J^T the projector onto the complement of range(J), so
// |r| = delta sqrt(P_kk) (P is symmetric and idempotent) and rms = delta sqrt(P_kk / m).
double predicted_rms_m(const KinematicsData& kd, int k, double delta_m) {
  const int m = static_cast<int>(kd.J.rows());
  const Mat6 A = kd.J.transpose() * kd.J;
  const MatMM P = MatMM::Identity(m, m) - kd.J * A.ldlt().solve(kd.J.transpose());
  return delta_m * std::sqrt(P(k, k) / m);
}

TEST(ForwardKinematics, FiveCentimetreErrorOnOneCableIsInconsistent) {
  const RobotModel robot(default_robot_params());
  const int m = robot.num_cables();
  constexpr double kDelta_m = 0.05;
  std::mt19937_64 rng(99);
  for (int trial = 0; trial < 20; ++trial) {
    const Pose truth = test::random_pose(rng);
    const VecM L_true = cable_lengths(robot, truth);
    for (int k = 0; k < m; ++k) {
      VecM L = L_true;
      L[k] += kDelta_m;
      double rms_by_solver[2];
      for (int s = 0; s < 2; ++s) {
        const FkResult fk = kSolvers[s].solve(robot, L, truth, FkOptions{});
        SCOPED_TRACE(std::string(kSolvers[s].name) + " trial " + std::to_string(trial) + " cable " +
                     std::to_string(k));
        ASSERT_EQ(fk.status, FkStatus::Inconsistent)
            << to_string(fk.status) << " after " << fk.iterations << " iterations, rms "
            << fk.rms_residual_m << " m";
        EXPECT_GT(fk.rms_residual_m, FkOptions{}.residual_tolerance_m);
        // The least-squares minimum is at most the cost at any pose, in particular at the true
        // one, where the residual is delta e_k: rms <= delta / sqrt(m).
        EXPECT_LE(fk.rms_residual_m, kDelta_m / std::sqrt(m));
        // The reported residual is the one at the reported pose.
        const VecM r = cable_lengths(robot, fk.pose) - L;
        EXPECT_NEAR(fk.rms_residual_m, std::sqrt(r.squaredNorm() / m), 1e-15);
        // The reported pose is a stationary point of the cost, J^T r = 0, to the precision the
        // stopping test implies: a relative cost decrease below 1e-14 per Gauss-Newton step
        // means g^T (J^T J)^-1 g < 1e-14 |r|^2, i.e. |g| below about 1e-7 sigma_max(J) |r|.
        KinematicsData kf(robot);
        inverse_kinematics(robot, fk.pose, kf);
        EXPECT_LT((kf.J.transpose() * r).norm(), 1e-6 * r.norm());
        rms_by_solver[s] = fk.rms_residual_m;
      }
      // Both solvers find the same least-squares fit.
      EXPECT_NEAR(rms_by_solver[0], rms_by_solver[1], 1e-12);
    }
  }
}

// For a small inconsistency the first-order law above holds; the neglected second-order terms
// are relative O(delta / lever arm): with the platform's 0.1 m lever arms (rotation of the fit by
// ~delta / 0.1 m) they measured 1 % at delta = 1 mm, so at 0.1 mm they are about 0.1 % and a 1 %
// tolerance is a sharp test of the law.
TEST(ForwardKinematics, SmallInconsistencyMatchesFirstOrderResidual) {
  const RobotModel robot(default_robot_params());
  const int m = robot.num_cables();
  constexpr double kDelta_m = 1e-4;
  std::mt19937_64 rng(5);
  KinematicsData kd(robot);
  for (int trial = 0; trial < 20; ++trial) {
    inverse_kinematics(robot, test::random_pose(rng), kd);
    for (int k = 0; k < m; ++k) {
      VecM L = kd.L;
      L[k] += kDelta_m;
      const double predicted = predicted_rms_m(kd, k, kDelta_m);
      for (const auto& solver : kSolvers) {
        const FkResult fk = solver.solve(robot, L, Pose{}, FkOptions{});
        ASSERT_EQ(fk.status, FkStatus::Inconsistent) << solver.name;
        EXPECT_NEAR(fk.rms_residual_m, predicted, 0.01 * predicted) << solver.name;
      }
    }
  }
}

TEST(ForwardKinematics, InvalidInputIsRejected) {
  const RobotModel robot(default_robot_params());
  const VecM L = cable_lengths(robot, Pose{});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const auto& solver : kSolvers) {
    SCOPED_TRACE(solver.name);
    auto expect_invalid = [&](const VecM& lengths, const Pose& guess, const FkOptions& o) {
      const FkResult fk = solver.solve(robot, lengths, guess, o);
      EXPECT_EQ(fk.status, FkStatus::InvalidInput);
      EXPECT_TRUE(std::isnan(fk.rms_residual_m));
      EXPECT_EQ(fk.iterations, 0);
    };
    VecM bad = L;
    bad[3] = nan;
    expect_invalid(bad, Pose{}, {});
    bad[3] = inf;
    expect_invalid(bad, Pose{}, {});
    bad[3] = -1.0;  // a length is a distance
    expect_invalid(bad, Pose{}, {});
    bad[3] = 0.0;
    expect_invalid(bad, Pose{}, {});
    expect_invalid(L.head(robot.num_cables() - 1), Pose{}, {});  // wrong size
    Pose guess;
    guess.p_world.x() = nan;
    expect_invalid(L, guess, {});
    guess = Pose{};
    guess.R_world_platform(0, 0) = 2.0;  // not a rotation
    expect_invalid(L, guess, {});
    guess.R_world_platform = -Mat3::Identity();  // orthonormal but a reflection
    expect_invalid(L, guess, {});
    FkOptions o;
    o.max_iterations = 0;
    expect_invalid(L, Pose{}, o);
    // The valid baseline passes, so the cases above fail for the stated reason only.
    EXPECT_EQ(solver.solve(robot, L, Pose{}, {}).status, FkStatus::Converged);
  }
}

TEST(ForwardKinematics, IterationLimitGivesNoConvergence) {
  const RobotModel robot(default_robot_params());
  Pose far;
  far.p_world = Vec3(0.4, 1.0, 0.2);
  far.R_world_platform = exp_so3(Vec3(0.3, 0.0, 0.0));
  FkOptions o;
  o.max_iterations = 1;  // one Gauss-Newton step from 1.1 m away cannot reach 1e-7 m
  for (const auto& solver : kSolvers) {
    const FkResult fk = solver.solve(robot, cable_lengths(robot, far), Pose{}, o);
    EXPECT_EQ(fk.status, FkStatus::NoConvergence) << solver.name;
    EXPECT_GT(fk.rms_residual_m, o.residual_tolerance_m) << solver.name;
    EXPECT_LE(fk.iterations, 1) << solver.name;
  }
}

TEST(ForwardKinematics, OptionsValidate) {
  std::string why;
  EXPECT_TRUE(FkOptions{}.Validate(&why));
  FkOptions o;
  o.residual_tolerance_m = 0.0;
  EXPECT_FALSE(o.Validate(&why));
  EXPECT_NE(why.find("residual_tolerance_m"), std::string::npos) << why;
  o = FkOptions{};
  o.function_tolerance = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(o.Validate(&why));
  EXPECT_NE(why.find("function_tolerance"), std::string::npos) << why;
  o = FkOptions{};
  o.parameter_tolerance = -1.0;
  EXPECT_FALSE(o.Validate(nullptr));
}

TEST(ForwardKinematics, StatusNames) {
  EXPECT_STREQ(to_string(FkStatus::Converged), "converged");
  EXPECT_STREQ(to_string(FkStatus::Inconsistent), "inconsistent");
  EXPECT_STREQ(to_string(FkStatus::NoConvergence), "no_convergence");
  EXPECT_STREQ(to_string(FkStatus::InvalidInput), "invalid_input");
}

#ifdef CDPR_COUNT_MALLOC
TEST(ForwardKinematics, LevenbergMarquardtDoesNotAllocate) {
  const RobotModel robot(default_robot_params());
  std::mt19937_64 rng(3);
  const Pose truth = test::random_pose(rng);
  const VecM L = cable_lengths(robot, truth);
  // The counter works: the Ceres solver allocates (problem, workspace).
  g_mallocs = 0;
  g_counting = true;
  const FkResult ceres_fk = forward_kinematics(robot, L, Pose{});
  g_counting = false;
  ASSERT_EQ(ceres_fk.status, FkStatus::Converged);
  EXPECT_GT(g_mallocs.load(), 0);

  g_mallocs = 0;
  g_counting = true;
  const FkResult fk = forward_kinematics_lm(robot, L, Pose{});
  g_counting = false;
  EXPECT_EQ(fk.status, FkStatus::Converged);
  EXPECT_EQ(g_mallocs.load(), 0);
}
#endif

}  // namespace
}  // namespace cdpr
