// The whole-loop stability analysis (docs/MODEL.md §Whole-loop stability) against facts that do
// not come from it:
//   - the simulator's own nonlinear periods (loop_periods: Simulator::step's code, with its
//     metrics and divergence checks) from z0 + dz follow z0 + A^k dz to first order. This holds
//     only if the loop state is complete: a state the analysis left out (a filter's memory, the
//     delay line, an observer, the drums) would make the k-period prediction drift from the
//     simulation even though A itself is a correct one-period derivative;
//   - with a stateless law, the true pose and an ideal drive the whole loop is the plant with its
//     controller, so its spectral radius is the 12-coordinate analysis' (today's answer);
//   - a law that does not declare its states is analysed as stateless, with a note that says so;
//   - where the linearisation cannot be trusted the analysis says why instead of a number, and
//     gain_scale "auto" is refused with that reason.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "cdpr/control/controller.hpp"
#include "cdpr/io/scenario_json.hpp"
#include "cdpr/model/errors.hpp"
#include "cdpr/model/so3.hpp"
#include "cdpr/sim/simulation.hpp"
#include "cdpr/sim/stability.hpp"
#include "cli_util.hpp"

using namespace cdpr;

namespace {

const std::string kStudies = std::string(CDPR_SOURCE_DIR) + "/studies";

// A hold at a pose without symmetry (no degenerate vertex of the distribution there), the
// controller's model exact (massless cables), sampled at `rate`.
nlohmann::json hold(const std::string& type, double rate, int delay, double gain_scale = 0.05) {
  return {
      {"robot", "robots/kntu_cdrpm.json"},
      {"controller", {{"type", type}, {"gain_scale", gain_scale}}},
      {"trajectory",
       {{"type", "hold"},
        {"p_m", {0.04, -0.03, -0.05}},
        {"q_wxyz", {0.999825045924106, 0.009998250459241, -0.004999125229621, 0.014997375688862}}}},
      {"plant", {{"cable_model", "massless"}}},
      {"simulator",
       {{"dt_s", 5e-5},
        {"t_end_s", 1.0},
        {"log_rate_hz", 0},
        {"control", {{"mode", "sampled"}, {"rate_hz", rate}, {"delay_samples", delay}}}}}};
}

// Elastic 2e5 N cables on winches with a light drum (3e-4 kg m^2): drums and stretch in the loop.
nlohmann::json winch_plant() {
  return {{"cable_model", "elastic"},
          {"drive", "winch"},
          {"cable_EA_N", 2e5},
          {"cable_damping_N_s", 100.0},
          {"winch", {{"inertia_kg_m2", 3e-4}, {"gear_ratio", 3.0}, {"drum_radius_m", 0.1}}}};
}

Scenario make(const nlohmann::json& j) { return scenario_from_json(j, "test.json", kStudies); }

FrozenPose pose_of(const Scenario& sc) { return frozen_poses(sc, 1).front(); }

// max_k |z_k(z0 + dz) - z_k(z0) - A^k dz| / max_k |A^k dz| over `periods` periods. The
// difference of two nonlinear runs, because z0 (the reference held, every state at its
// nominal value) need not be an equilibrium: elastic cables stretch, and the joint loop then
// pulls towards the unstretched lengths.
double prediction_error(const Scenario& sc, double rate, int periods, double size) {
  const FrozenPose f = pose_of(sc);
  const LoopLinearisation lin = linearise_loop(sc, rate, f);
  EXPECT_TRUE(lin.untrusted.empty()) << lin.untrusted;
  EXPECT_FALSE(lin.switching);
  const int n = static_cast<int>(lin.z0.size());
  EXPECT_EQ(lin.A.rows(), n);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::VectorXd dz(n);
  for (int j = 0; j < n; ++j) dz[j] = size * g(rng) * std::max(1.0, std::abs(lin.z0[j]));
  const std::vector<Eigen::VectorXd> zs = loop_periods(sc, rate, f, lin.z0 + dz, periods);
  const std::vector<Eigen::VectorXd> zn = loop_periods(sc, rate, f, lin.z0, periods);
  EXPECT_EQ(static_cast<int>(zs.size()), periods);
  EXPECT_EQ(zn.size(), zs.size());
  Eigen::VectorXd lin_dz = dz;
  double err = 0.0, big = 0.0;
  for (std::size_t k = 0; k < zs.size(); ++k) {
    lin_dz = lin.A * lin_dz;
    err = std::max(err, (zs[k] - zn[k] - lin_dz).cwiseAbs().maxCoeff());
    big = std::max(big, lin_dz.cwiseAbs().maxCoeff());
  }
  return err / big;
}

}  // namespace

TEST(WholeLoop, PeriodsOfTheSimulatorFollowTheLinearMap) {
  // Every kind of state at once: drums and stretch (winch), the estimator's warm start and
  // filter, two pending samples, and the observer's 24 states.
  // At 4 kHz and a low gain the loop is only mildly unstable (|z| ~ 1.09): 20 periods stay
  // within the linear range.
  nlohmann::json j = hold("idc_eso", 4000.0, 2, 0.005);
  j["simulator"]["control"]["estimator"] = "forward_kinematics";
  j["simulator"]["control"]["velocity_bandwidth_hz"] = 100.0;
  j["plant"] = winch_plant();
  const Scenario sc = make(j);
  const LoopLinearisation lin = linearise_loop(sc, 4000.0, pose_of(sc));
  std::vector<std::string> names;
  for (const LoopBlock& b : lin.blocks) names.push_back(b.name);
  EXPECT_EQ(names,
            (std::vector<std::string>{"plant", "drums", "stretch tensions", "estimator",
                                      "pending sample 1", "pending sample 2", "controller"}));
  EXPECT_EQ(lin.z0.size(), 12 + 16 + 8 + 24 + 2 * (12 + 16) + 24);
  // Second order in the perturbation: 1e-8 relative gives errors ~1e-8 of the motion, until the
  // unperturbed run (z0 is no equilibrium: the stretch biases the pose estimate) drifts to a
  // cable going slack, some 28 periods on.
  EXPECT_LT(prediction_error(sc, 4000.0, 20, 1e-8), 1e-3);
}

TEST(WholeLoop, IntegralAndEstimatorStatesAreComplete) {
  nlohmann::json j = hold("idc_integral", 2000.0, 1);
  j["simulator"]["control"]["estimator"] = "forward_kinematics";
  j["simulator"]["control"]["velocity_bandwidth_hz"] = 50.0;
  EXPECT_LT(prediction_error(make(j), 2000.0, 40, 1e-6), 1e-3);
  // The integrated controller with the true pose: the plant and one pending sample.
  EXPECT_LT(prediction_error(make(hold("integrated", 4000.0, 1)), 4000.0, 40, 1e-6), 1e-3);
}

// The Jacobian's columns, and an analysis' poses, are shared among threads (each with its own
// run): the answers must be the same bits on one thread as on two, as each column starts from a
// reset controller and the poses are read back in order.
TEST(WholeLoop, TheLinearisationIsTheSameOnAnyThreadCount) {
#ifdef _OPENMP
  nlohmann::json j = hold("idc_eso", 2000.0, 1);
  j["simulator"]["control"]["estimator"] = "forward_kinematics";
  j["simulator"]["control"]["velocity_bandwidth_hz"] = 100.0;
  const Scenario sc = make(j);
  const int before = omp_get_max_threads();
  StabilityOptions three;
  three.poses = 3;
  omp_set_num_threads(1);
  const LoopLinearisation one = linearise_loop(sc, 2000.0, pose_of(sc));
  const SampledAnalysis serial = analyse_sampled(sc, 2000.0, three);
  omp_set_num_threads(2);
  const LoopLinearisation two = linearise_loop(sc, 2000.0, pose_of(sc));
  const SampledAnalysis shared = analyse_sampled(sc, 2000.0, three);  // the poses shared too
  omp_set_num_threads(before);
  EXPECT_EQ(serial.spectral_radius, shared.spectral_radius);
  EXPECT_EQ(serial.worst_pose, shared.worst_pose);
  EXPECT_EQ(serial.states, shared.states);
  ASSERT_EQ(one.A.rows(), two.A.rows());
  EXPECT_TRUE(one.A.allFinite());
  EXPECT_EQ((one.A - two.A).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(one.spectral_radius, two.spectral_radius);
#else
  GTEST_SKIP() << "built without OpenMP";
#endif
}

// The boundary search's contract, on laws and loops it was not tuned on: the scale it calls
// stable is (rho < 1), the one it calls unstable is not, and they are within rel_tol of each
// other. The search estimates the crossing from the unstable side's line in log s: it needs
// fewer evaluations than halving to a bracket and bisecting it, which takes at least 9 (s_max,
// one halving, 7 bisections from a factor 2 to 1 %).
TEST(WholeLoop, TheBoundaryScaleIsBracketedToItsTolerance) {
  std::vector<Scenario> cases;
  {
    nlohmann::json j = hold("idc_integral", 2000.0, 1);
    j["simulator"]["control"]["estimator"] = "forward_kinematics";
    j["simulator"]["control"]["velocity_bandwidth_hz"] = 100.0;
    cases.push_back(make(j));
  }
  cases.push_back(make(hold("joint", 1000.0, 2)));
  {
    nlohmann::json j = hold("integrated", 4000.0, 1);
    j["plant"] = winch_plant();
    cases.push_back(make(j));
  }
  for (const Scenario& sc : cases) {
    StabilityOptions opt;
    opt.poses = 1;
    const double rate = sc.sim.rate_hz;
    const GainBoundary g = boundary_gain_scale(sc, rate, 2.0, opt);
    ASSERT_TRUE(g.found);
    EXPECT_LE(g.unstable_scale / g.stable_scale, 1.0 + opt.rel_tol * (1.0 + 1e-9));
    EXPECT_GT(g.unstable_scale, g.stable_scale);
    StabilityOptions lo = opt, hi = opt;
    lo.gain_scale = g.stable_scale;
    hi.gain_scale = g.unstable_scale;
    EXPECT_LT(analyse_sampled(sc, rate, lo).spectral_radius, 1.0);
    EXPECT_GE(analyse_sampled(sc, rate, hi).spectral_radius, 1.0);
    EXPECT_LE(g.evaluations, 8) << "at " << rate << " Hz";
  }
}

TEST(WholeLoop, StatelessLawsGiveThePlantOnlyAnswer) {
  for (const char* type : {"joint", "workspace", "idc", "integrated"}) {
    for (int delay : {0, 1}) {
      const Scenario sc = make(hold(type, 2000.0, delay));
      StabilityOptions whole, plant_only;
      whole.poses = plant_only.poses = 1;
      plant_only.whole_loop = false;
      const SampledAnalysis a = analyse_sampled(sc, 2000.0, whole);
      const SampledAnalysis b = analyse_sampled(sc, 2000.0, plant_only);
      EXPECT_TRUE(a.notes.empty()) << type;
      EXPECT_EQ(a.states, 12 + delay * (12 + 16)) << type;
      EXPECT_NEAR(a.spectral_radius, b.spectral_radius, 1e-7) << type << " delay " << delay;
    }
  }
}

namespace {

// A user's law with a memory it does not declare: a first-order filter on the position error.
class UndeclaredFilter final : public Controller {
 public:
  UndeclaredFilter(const RobotModel& m, const ControllerConfig& c) : Controller(m, c) {}
  const ControlOutput& compute(const Measurement& y, const Reference& ref) override {
    begin_step(y, ref, true);
    filtered_ = 0.9 * filtered_ + 0.1 * pose_error(ref.pose, y.pose);
    Vec6 F = gravity_wrench(y, ref, true);
    add_workspace_pd(filtered_, ref.twist - y.twist, F);
    distribute(F);
    return finish();
  }

 private:
  Vec6 filtered_ = Vec6::Zero();
};

}  // namespace

TEST(WholeLoop, AnUndeclaredLawIsAnalysedAsStatelessWithANote) {
  ControllerEntry e;
  e.name = "test_undeclared_filter";
  e.description = "test: a filtered PD that does not declare its state";
  e.make = &make_controller_of<UndeclaredFilter>;
  if (!controller_registry().find(e.name)) controller_registry().add(e);
  const Scenario sc = make(hold("test_undeclared_filter", 2000.0, 0));
  StabilityOptions o;
  o.poses = 1;
  const SampledAnalysis a = analyse_sampled(sc, 2000.0, o);
  ASSERT_EQ(a.notes.size(), 1u);
  EXPECT_NE(a.notes[0].find("does not declare its states"), std::string::npos) << a.notes[0];
  EXPECT_NE(a.notes[0].find("analysed as stateless"), std::string::npos) << a.notes[0];
  EXPECT_EQ(a.states, 12);
  EXPECT_TRUE(std::isfinite(a.spectral_radius));
  // The frozen parameters of the adaptive law are an assumption, and said.
  const SampledAnalysis ad = analyse_sampled(make(hold("adaptive", 2000.0, 0)), 2000.0, o);
  ASSERT_EQ(ad.notes.size(), 1u);
  EXPECT_NE(ad.notes[0].find("frozen"), std::string::npos) << ad.notes[0];
}

TEST(WholeLoop, UntrustedLinearisationsSayWhyAndRefuseAuto) {
  StabilityOptions o;
  o.poses = 1;
  struct Limit {
    std::function<void(nlohmann::json&)> edit;
    std::string words;
  };
  const std::vector<Limit> limits = {
      {[](nlohmann::json& j) {
         j["plant"] = {{"cable_model", "catenary"}};
       },
       "catenary"},
      {[](nlohmann::json& j) { j["controller"]["tension_distribution"] = "rate_limited"; },
       "rate_limited"},
      // A hold does not move the cables at all: any quantum is large against that.
      {[](nlohmann::json& j) { j["simulator"]["control"]["encoder_resolution_m"] = 1e-6; },
       "encoder_resolution_m"},
  };
  for (const Limit& l : limits) {
    nlohmann::json j = hold("idc", 1000.0, 1);
    l.edit(j);
    const Scenario sc = make(j);
    const SampledAnalysis a = analyse_sampled(sc, 1000.0, o);
    EXPECT_NE(a.untrusted.find(l.words), std::string::npos) << a.untrusted;
    EXPECT_TRUE(std::isnan(a.spectral_radius)) << l.words;
    j["controller"]["gain_scale"] = "auto";
    try {
      simulate(make(j));
      ADD_FAILURE() << "auto accepted with " << l.words;
    } catch (const ConfigError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("cannot be trusted"), std::string::npos) << m;
      EXPECT_NE(m.find(l.words), std::string::npos) << m;
    }
  }
}

TEST(WholeLoop, StretchCompensatedForwardKinematicsIsUnbiased) {
  // Ideal drive on elastic cables: the encoders read the unstretched length L EA / (EA + t) under
  // the applied tension t, so l (1 + t/EA) is the cable length L itself and forward kinematics on
  // it is the true pose; on l alone it is off by the stretch (~t L / EA, a few 1e-4 m).
  nlohmann::json j = hold("integrated", 1000.0, 0, 0.01);
  j["simulator"]["control"]["estimator"] = "forward_kinematics";
  j["simulator"]["t_end_s"] = 0.3;
  j["plant"] = {{"cable_model", "elastic"}, {"cable_EA_N", 2e5}, {"cable_damping_N_s", 100.0}};
  j["controller"]["stretch_compensation_EA_N"] = 2e5;
  const SimResult on = simulate(make(j));
  j["controller"]["stretch_compensation_EA_N"] = 0.0;
  const SimResult off = simulate(make(j));
  ASSERT_GT(on.estimator.calls, 100);
  EXPECT_LT(on.estimator.max_position_m, 1e-8);
  EXPECT_GT(off.estimator.max_position_m, 1e-5);
}

// The validation of results/stability/whole_loop/ at one rate: at 1 kHz with one sample of delay
// and the pose from the encoders (100 Hz filter), the whole loop's boundary gain scale is
// bracketed by simulations at 0.95 and 1.05 times it, for IDC and the integrated controller, on
// the true pose as well.
TEST(WholeLoop, TheBoundaryIsBracketedBySimulationAtOneRate) {
  const std::filesystem::path dir = cdpr::test::process_temp_path("whole_loop_validation");
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const cdpr::test::CliResult r = cdpr::test::run_cdpr(
      "stability-validate '" + std::string(CDPR_SOURCE_DIR) +
          "/studies/scenarios/paper_helix.json' --out v --controller idc --controller integrated "
          "--rates 1000 --bandwidths 100 --drives ideal --quiet",
      dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json doc =
      nlohmann::json::parse(cdpr::test::read_file(dir / "v/validation.json"));
  EXPECT_EQ(doc["summary"]["combinations"], 4);
  EXPECT_EQ(doc["summary"]["boundaries"], 4);
  EXPECT_EQ(doc["summary"]["agree"], 4) << r.out;
  for (const auto& row : doc["rows"]) {
    // The estimator's states are in the loop when it is: 12 + 24 + (12 + 16).
    EXPECT_EQ(row["loop_states"], row["estimator"] == "true_pose" ? 40 : 64) << row.dump();
    EXPECT_LT(row["rho_at_0.95"].get<double>(), 1.0);
    EXPECT_GT(row["rho_at_1.05"].get<double>(), 1.0);
  }
  std::filesystem::remove_all(dir);
}
