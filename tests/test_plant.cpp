// Plant identities: conservation laws, free fall, SO(3) drift, the cable-inertia model against
// a rigid rod and against the power balance, and the integrator's order.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <random>

#include "cdpr/dynamics/dynamics.hpp"
#include "cdpr/dynamics/plant.hpp"
#include "cdpr/model/so3.hpp"
#include "test_util.hpp"

namespace cdpr {
namespace {

RobotParams asymmetric_params() {
  RobotParams p = default_robot_params();
  Mat3 I;
  I << 0.05, 0.004, -0.003, 0.004, 0.03, 0.002, -0.003, 0.002, 0.04;
  p.inertia_kg_m2 = I;
  p.com_platform_m = Vec3(0.01, -0.02, 0.015);
  return p;
}

// Linear and angular momentum about the world origin of the rigid platform.
void momenta(const RobotModel& robot, const PlantState& s, Vec3& P, Vec3& h) {
  const Mat3 R = s.q_world_platform.toRotationMatrix();
  const Vec3 c = R * robot.com_platform_m();
  const Vec3 vc = s.v_world + s.w_world.cross(c);
  P = robot.mass_kg() * vc;
  h = (s.p_world + c).cross(P) + R * robot.inertia_kg_m2() * R.transpose() * s.w_world;
}

TEST(Plant, TorqueFreeBodyConservesEnergyAndMomentum) {
  RobotParams p = asymmetric_params();
  p.gravity_m_s2.setZero();
  const RobotModel robot(p);
  const Plant plant(robot, CableOptions{});
  DynamicsData d(robot);
  PlantState s0;
  s0.v_world = Vec3(0.01, -0.02, 0.005);
  s0.w_world = Vec3(3.0, -1.0, 2.0);  // asymmetric body: the rotation tumbles
  StateVec x = pack(s0);
  const VecM t = VecM::Zero(robot.num_cables());
  const Vec6 wd = Vec6::Zero();
  auto f = [&](double, const StateVec& xs, StateVec& dx) { plant.derivative(xs, t, wd, d, dx); };
  auto energy = [&](const PlantState& s) {
    return 0.5 * s.twist().dot(platform_mass_matrix(robot, s.pose().R_world_platform) * s.twist());
  };
  Vec3 P0, h0;
  momenta(robot, s0, P0, h0);
  const double E0 = energy(s0);
  for (int k = 0; k < 20000; ++k) rk4_step(x, k * 1e-4, 1e-4, f);  // 2 s
  const PlantState s1 = unpack(x);
  Vec3 P1, h1;
  momenta(robot, s1, P1, h1);
  EXPECT_NEAR(energy(s1), E0, 1e-10 * E0);
  EXPECT_LT((P1 - P0).norm(), 1e-12);
  EXPECT_LT((h1 - h0).norm(), 1e-10 * h0.norm());
  // And the body did tumble (the test is not trivially passing with w constant).
  EXPECT_GT((s1.w_world - s0.w_world).norm(), 0.1);
}

TEST(Plant, FreeFallGivesG) {
  const RobotModel robot(default_robot_params());
  const Plant plant(robot, CableOptions{});
  DynamicsData d(robot);
  StateVec x = pack(PlantState{});
  const VecM t = VecM::Zero(robot.num_cables());
  auto f = [&](double, const StateVec& xs, StateVec& dx) {
    plant.derivative(xs, t, Vec6::Zero(), d, dx);
  };
  const double h = 1e-3;
  for (int k = 0; k < 300; ++k) rk4_step(x, k * h, h, f);
  const PlantState s = unpack(x);
  const double T = 0.3;
  // RK4 integrates a quadratic exactly: only rounding remains.
  EXPECT_NEAR(s.p_world.z(), -0.5 * kGravity_m_s2 * T * T, 1e-12);
  EXPECT_NEAR(s.v_world.z(), -kGravity_m_s2 * T, 1e-12);
  EXPECT_LT(s.p_world.head<2>().norm() + s.w_world.norm(), 1e-14);
}

TEST(Plant, RotationStaysOnSO3AfterAMillionSteps) {
  RobotParams p = asymmetric_params();
  p.gravity_m_s2.setZero();
  const RobotModel robot(p);
  const Plant plant(robot, CableOptions{});
  DynamicsData d(robot);
  PlantState s0;
  s0.w_world = Vec3(5.0, 2.0, -3.0);
  StateVec x = pack(s0);
  const VecM t = VecM::Zero(robot.num_cables());
  auto f = [&](double, const StateVec& xs, StateVec& dx) {
    plant.derivative(xs, t, Vec6::Zero(), d, dx);
  };
  for (int k = 0; k < 1000000; ++k) rk4_step(x, k * 1e-4, 1e-4, f);
  EXPECT_LT(orthonormality_error(unpack(x).pose().R_world_platform), 1e-12);
  EXPECT_NEAR(x.segment<4>(3).norm(), 1.0, 1e-14);
}

TEST(Plant, ForwardAndInverseDynamicsAgree) {
  const RobotModel robot(asymmetric_params());
  std::mt19937_64 rng(7);
  for (const char* model : {"massless", "inertial", "inertial_with_weight"}) {
    CableOptions c;
    ASSERT_TRUE(parse_cable_model(model, c));
    DynamicsData d(robot);
    for (int k = 0; k < 200; ++k) {
      compute_dynamics(robot, c, test::random_pose(rng), test::random_vec6(rng, 1.0), d);
      const Vec6 xddot = test::random_vec6(rng, 5.0);
      std::uniform_real_distribution<double> u(10.0, 300.0);
      VecM t(robot.num_cables());
      for (int i = 0; i < t.size(); ++i) t[i] = u(rng);
      // inverse: the wrench W t + w_d that produces xddot; forward must give xddot back.
      const Vec6 needed = inverse_dynamics(d, xddot);
      const Vec6 wd_fit = needed + d.kin.J.transpose() * t;  // so that W t + wd_fit = needed
      EXPECT_LT((forward_dynamics(d, t, wd_fit) - xddot).norm(), 1e-9) << model;
    }
  }
}

// The assembled M, H, G must equal the per-cable force law applied at each anchor.
TEST(Plant, AssembledCableTermsMatchPerCableForces) {
  RobotParams p = asymmetric_params();
  p.cable_density_kg_per_m = 0.3;  // heavy cables make the check sensitive
  const RobotModel robot(p);
  std::mt19937_64 rng(11);
  CableOptions c{true, true};
  DynamicsData d(robot), d0(robot);
  for (int k = 0; k < 200; ++k) {
    const Pose x = test::random_pose(rng);
    const Vec6 xdot = test::random_vec6(rng, 1.0), xddot = test::random_vec6(rng, 5.0);
    compute_dynamics(robot, c, x, xdot, d);
    compute_dynamics(robot, CableOptions{}, x, xdot, d0);
    const Vec3 v = xdot.head<3>(), w = xdot.tail<3>();
    const Vec3 a = xddot.head<3>(), al = xddot.tail<3>();
    Vec6 cable_wrench = Vec6::Zero();
    for (int i = 0; i < robot.num_cables(); ++i) {
      const Vec3 E = d.kin.E.col(i);
      const Vec3 vB = v + w.cross(E);
      const Vec3 aB = a + al.cross(E) + w.cross(w.cross(E));
      const Vec3 f = cable_force_on_platform(c, p.cable_density_kg_per_m, d.kin.L[i],
                                             d.kin.s.col(i), vB, aB, p.gravity_m_s2, 0.0);
      cable_wrench.head<3>() += f;
      cable_wrench.tail<3>() += E.cross(f);
    }
    // Platform alone: M_p xddot + H_p + G_p = cable wrench (t = 0) + (W t + w_d).
    const Vec6 lhs = inverse_dynamics(d, xddot);
    const Vec6 rhs = inverse_dynamics(d0, xddot) - cable_wrench;
    EXPECT_LT((lhs - rhs).norm(), 1e-11 * (1.0 + rhs.norm()));
  }
}

// The structured assembly of the cable inertia (dynamics.cpp) against the dense formula of
// docs/MODEL.md §Cable inertia, M = M_platform + sum_i Gamma_i^T M_c,i Gamma_i with
// M_c = rho L (s s^T + P/3) and Gamma = [I, -[E]x], and the LDL^T forward dynamics against a
// fully pivoted LU solve of that dense M.
TEST(Plant, MassMatrixAndForwardDynamicsMatchTheDenseFormula) {
  RobotParams p = asymmetric_params();
  p.cable_density_kg_per_m = 0.3;  // heavy cables: the cable part is a sizeable share of M
  const RobotModel robot(p);
  const double rho = p.cable_density_kg_per_m;
  std::mt19937_64 rng(19);
  std::uniform_real_distribution<double> u(-50.0, 300.0);
  DynamicsData d(robot);
  double max_cable_share = 0.0;
  for (int k = 0; k < 500; ++k) {
    const Pose x = test::random_pose(rng);
    compute_dynamics(robot, CableOptions{true, true}, x, test::random_vec6(rng, 1.0), d);
    const Mat6 Mp = platform_mass_matrix(robot, x.R_world_platform);
    // The controllers' M xddot without the matrix (the Newton-Euler form) is the same product.
    const Vec6 a = test::random_vec6(rng, 5.0);
    EXPECT_LT((platform_mass_times(robot, x.R_world_platform, a) - Mp * a).norm(),
              1e-13 * (Mp.norm() * a.norm()));
    Mat6 M = Mp;
    for (int i = 0; i < robot.num_cables(); ++i) {
      const Vec3 s = d.kin.s.col(i);
      const Mat3 ss = s * s.transpose();
      const Mat3 Mc = rho * d.kin.L[i] * (ss + (Mat3::Identity() - ss) / 3.0);
      Eigen::Matrix<double, 3, 6> Gamma;
      Gamma << Mat3::Identity(), -skew(d.kin.E.col(i));
      M += Gamma.transpose() * Mc * Gamma;
    }
    max_cable_share = std::max(max_cable_share, (M - Mp).norm() / M.norm());
    EXPECT_LT((d.M - M).norm(), 1e-12 * M.norm());
    VecM t(robot.num_cables());
    for (int i = 0; i < t.size(); ++i) t[i] = u(rng);
    const Vec6 wd = test::random_vec6(rng, 20.0);
    const Vec6 rhs = -d.kin.J.transpose() * t + wd - d.H - d.G;
    const Vec6 xddot = M.fullPivLu().solve(rhs);
    EXPECT_LT((forward_dynamics(d, t, wd) - xddot).norm(), 1e-12 * xddot.norm());
  }
  EXPECT_GT(max_cable_share, 0.05);  // the check sees the cable terms, not only the platform's
}

// The rod check of docs/MODEL.md §Cable inertia: at fixed length the cable is a uniform rod of
// mass rho L pinned at A. Euler's equation about A (I_A = rho L^3 / 3 across the rod) and
// Newton's law for its centre of mass give the force it exerts on the platform:
// -t s + rho L^2 |w|^2 / 2 s - rho L^2 / 3 (alpha x s).
TEST(Plant, FixedLengthCableIsARodPinnedAtA) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  const double rho = 0.2, L = 1.7, t = 40.0;
  for (int k = 0; k < 100; ++k) {
    const Vec3 s = Vec3(n(rng), n(rng), n(rng)).normalized();
    Vec3 w = Vec3(n(rng), n(rng), n(rng));
    Vec3 al = Vec3(n(rng), n(rng), n(rng));
    w -= w.dot(s) * s;  // spin about the rod's own axis is not transmitted
    al -= al.dot(s) * s;
    const Vec3 vB = w.cross(L * s);
    const Vec3 aB = al.cross(L * s) + w.cross(w.cross(L * s));
    const Vec3 expected =
        -t * s + 0.5 * rho * L * L * w.squaredNorm() * s - rho * L * L / 3.0 * al.cross(s);
    const Vec3 got = cable_force_on_platform({true, false}, rho, L, s, vB, aB, Vec3::Zero(), t);
    EXPECT_LT((got - expected).norm(), 1e-12 * (1.0 + expected.norm()));
  }
}

// Passive "spring" cables, t_i = t0 + k (L_i - L0_i) + c Ldot_i, so that the cables store
// V = t0 L + k/2 (L - L0)^2 and dissipate c Ldot^2.
struct SpringCables {
  double t0 = 60.0, k = 2000.0, c = 0.0;
  VecM L0;
  VecM tensions(const DynamicsData& d) const {
    return (t0 + k * (d.kin.L - L0).array() + c * d.Ldot.array()).matrix();
  }
  double energy(const VecM& L) const {
    return (t0 * L.array() + 0.5 * k * (L - L0).array().square()).sum();
  }
};

// Energy balance of the passive plant. Massless cables: T + V_gravity + V_cables is constant.
// Inertial cables: cable material enters the free span at A with speed Ldot, carrying kinetic
// energy rho Ldot^2 / 2 per metre, so d/dt (T + V) = sum rho Ldot^3 / 2 (tension does no work
// in the balance beyond V). The flux work is integrated alongside the state.
void run_energy_balance(const CableOptions& cables, double rho, double tol) {
  RobotParams p = asymmetric_params();
  p.cable_density_kg_per_m = rho;
  const RobotModel robot(p);
  const Plant plant(robot, cables);
  DynamicsData d(robot);
  SpringCables spring;
  spring.L0 = cable_lengths(robot, Pose{});
  PlantState s0;
  s0.p_world = Vec3(0.02, -0.03, 0.01);
  s0.w_world = Vec3(0.5, -0.3, 0.8);
  s0.v_world = Vec3(0.1, 0.05, -0.1);
  using X14 = Eigen::Matrix<double, 14, 1>;
  X14 x;
  x.head<13>() = pack(s0);
  x[13] = 0.0;  // flux work
  auto f = [&](const X14& xs, X14& dx) {
    StateVec dx13;
    const StateVec x13 = xs.head<13>();
    compute_dynamics(robot, cables, unpack(x13).pose(), unpack(x13).twist(), d);
    const VecM t = spring.tensions(d);
    plant.derivative(x13, t, Vec6::Zero(), d, dx13);
    dx.head<13>() = dx13;
    dx[13] = cables.inertia ? 0.5 * rho * d.Ldot.array().cube().sum() : 0.0;
  };
  auto total = [&](const X14& xs) {
    const PlantState s = unpack(xs.head<13>());
    KinematicsData kin(robot);
    inverse_kinematics(robot, s.pose(), kin);
    const Vec3 c = s.pose().R_world_platform * robot.com_platform_m();
    const double Vg = -robot.mass_kg() * robot.gravity_m_s2().dot(s.p_world + c);
    return kinetic_energy(robot, cables, s.pose(), s.twist(), kin) + Vg + spring.energy(kin.L) -
           xs[13];
  };
  const double E0 = total(x);
  const double h = 2e-4;
  X14 k1, k2, k3, k4;
  for (int n = 0; n < 2500; ++n) {  // 0.5 s of oscillation
    f(x, k1);
    f(x + 0.5 * h * k1, k2);
    f(x + 0.5 * h * k2, k3);
    f(x + h * k3, k4);
    x += (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4);
    x.segment<4>(3).normalize();
  }
  EXPECT_NEAR(total(x), E0, tol) << to_string(cables) << " rho " << rho;
  EXPECT_GT(unpack(x.head<13>()).v_world.norm(), 1e-3);  // it moved
  if (cables.inertia) {
    EXPECT_GT(std::abs(x[13]), 1e3 * tol);  // the flux term matters
  }
}

TEST(Plant, EnergyBalanceMasslessCables) { run_energy_balance({false, false}, 0.007, 1e-9); }
TEST(Plant, EnergyBalanceInertialCables) { run_energy_balance({true, false}, 0.5, 1e-9); }

// The balance must be able to fail: the massless energy of a plant with heavy inertial cables
// is not conserved.
TEST(Plant, EnergyBalanceDetectsAWrongModel) {
  RobotParams p = asymmetric_params();
  p.cable_density_kg_per_m = 0.5;
  const RobotModel robot(p);
  const CableOptions cables{true, false};
  const Plant plant(robot, cables);
  DynamicsData d(robot);
  SpringCables spring;
  spring.L0 = cable_lengths(robot, Pose{});
  PlantState s0;
  s0.v_world = Vec3(0.1, 0.05, -0.1);
  StateVec x = pack(s0);
  auto f = [&](double, const StateVec& xs, StateVec& dx) {
    const PlantState s = unpack(xs);
    compute_dynamics(robot, cables, s.pose(), s.twist(), d);
    plant.derivative(xs, spring.tensions(d), Vec6::Zero(), d, dx);
  };
  auto massless_energy = [&](const StateVec& xs) {
    const PlantState s = unpack(xs);
    KinematicsData kin(robot);
    inverse_kinematics(robot, s.pose(), kin);
    return kinetic_energy(robot, {}, s.pose(), s.twist(), kin) -
           robot.mass_kg() * robot.gravity_m_s2().dot(s.p_world) + spring.energy(kin.L);
  };
  const double E0 = massless_energy(x);
  double worst = 0.0;
  for (int n = 0; n < 2500; ++n) {
    rk4_step(x, n * 2e-4, 2e-4, f);
    worst = std::max(worst, std::abs(massless_energy(x) - E0));
  }
  EXPECT_GT(worst, 1e-4);
}

// Step halving on a closed loop (damped spring cables from an offset start): the error of RK4
// must fall by 2^4 = 16 each time h halves.
TEST(Plant, Rk4ConvergesAtFourthOrder) {
  const RobotModel robot(asymmetric_params());
  const CableOptions cables{true, true};
  const Plant plant(robot, cables);
  SpringCables spring;
  spring.c = 50.0;
  spring.L0 = cable_lengths(robot, Pose{});
  auto run = [&](double h) {
    DynamicsData d(robot);
    PlantState s0;
    s0.p_world = Vec3(0.01, 0.0, -0.01);
    s0.q_world_platform = Quat(exp_so3(Vec3(0.0, 0.0, 0.0174)));
    StateVec x = pack(s0);
    auto f = [&](double, const StateVec& xs, StateVec& dx) {
      const PlantState s = unpack(xs);
      compute_dynamics(robot, cables, s.pose(), s.twist(), d);
      plant.derivative(xs, spring.tensions(d), Vec6::Zero(), d, dx);
    };
    const int n = static_cast<int>(std::lround(0.2 / h));
    for (int k = 0; k < n; ++k) rk4_step(x, k * h, h, f);
    return x;
  };
  const StateVec x1 = run(2e-3), x2 = run(1e-3), x3 = run(5e-4), x4 = run(2.5e-4);
  const double e1 = (x1 - x2).norm(), e2 = (x2 - x3).norm(), e3 = (x3 - x4).norm();
  EXPECT_NEAR(e1 / e2, 16.0, 3.0);
  EXPECT_NEAR(e2 / e3, 16.0, 3.0);
}

}  // namespace
}  // namespace cdpr
