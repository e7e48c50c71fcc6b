// The disturbance profiles against their definitions (core/src/dynamics/disturbances/):
//   constant = amplitude; sine = A sin(2 pi f t); step switches on exactly at start_s;
//   random = A sqrt(2 / K) sum_j sin(2 pi f_j t + phi_j), K = 16, f_j in (0, bandwidth]:
//     its long-time RMS is A per DOF (each sinusoid has mean square 1/2, the cross terms of
//     distinct frequencies average to 0), it is reproducible from the seed, its frequencies
//     scale with the bandwidth, and |w'| <= A sqrt(2 / K) K 2 pi bandwidth = 2 pi bw A sqrt(2K).
//   Bad options throw an OptionError naming the option.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "cdpr/dynamics/disturbance.hpp"
#include "cdpr/model/errors.hpp"

namespace cdpr {
namespace {

constexpr int kK = 16;  // sinusoids per DOF of the random profile

Vec6 amplitudes() {
  Vec6 a;
  a << 3.0, -2.0, 10.0, 0.5, 0.25, -1.5;
  return a;
}

std::unique_ptr<Disturbance> make(const std::string& type,
                                  std::initializer_list<std::pair<std::string, OptionValue>> o) {
  DisturbanceSpec spec;
  spec.type = type;
  for (const auto& kv : o) spec.options.set(kv.first, kv.second);
  return make_disturbance(spec);
}

TEST(Disturbance, NoneIsZero) {
  const auto d = make("none", {});
  for (const double t : {0.0, 1.0, 123.4}) EXPECT_EQ(d->at(t), Vec6::Zero());
}

TEST(Disturbance, ConstantReturnsItsAmplitude) {
  const auto d = make("constant", {{"amplitude", OptionValue::of_vec6(amplitudes())}});
  for (const double t : {0.0, 0.3, 17.0, 1e6}) EXPECT_EQ(d->at(t), amplitudes());
}

TEST(Disturbance, SineIsASinOmegaT) {
  const double f = 2.5;
  const auto d = make("sine", {{"amplitude", OptionValue::of_vec6(amplitudes())},
                               {"frequency_hz", OptionValue::of_number(f)}});
  // Quarter periods: +A, 0, -A, 0; and an arbitrary time against sin itself.
  const double P = 1.0 / f;
  EXPECT_LT((d->at(0.25 * P) - amplitudes()).norm(), 1e-12);
  EXPECT_LT(d->at(0.5 * P).norm(), 1e-12);
  EXPECT_LT((d->at(0.75 * P) + amplitudes()).norm(), 1e-12);
  EXPECT_EQ(d->at(0.0), Vec6::Zero());
  const double t = 0.0731;
  EXPECT_LT((d->at(t) - amplitudes() * std::sin(2.0 * M_PI * f * t)).norm(), 1e-12);
  // A 30 degree phase: sin = 1/2.
  EXPECT_LT((d->at(P / 12.0) - 0.5 * amplitudes()).norm(), 1e-12);
}

TEST(Disturbance, StepSwitchesExactlyAtStart) {
  const double t0 = 0.7;
  const auto d = make("step", {{"amplitude", OptionValue::of_vec6(amplitudes())},
                               {"start_s", OptionValue::of_number(t0)}});
  EXPECT_EQ(d->at(0.0), Vec6::Zero());
  EXPECT_EQ(d->at(std::nextafter(t0, 0.0)), Vec6::Zero());
  EXPECT_EQ(d->at(t0), amplitudes());
  EXPECT_EQ(d->at(5.0), amplitudes());
}

std::unique_ptr<Disturbance> random_profile(long seed, double bw = 5.0) {
  return make("random", {{"amplitude", OptionValue::of_vec6(amplitudes())},
                         {"bandwidth_hz", OptionValue::of_number(bw)},
                         {"seed", OptionValue::of_integer(seed)}});
}

TEST(Disturbance, RandomHasTheRequestedRmsPerDof) {
  // Over a window T, each neglected cross term is bounded by 1 / (pi |f_i - f_j| T); with
  // T = 4000 s and 16 frequencies spread over 5 Hz that is far below the 2 % tolerance for any
  // but a freak pair of frequencies (checked on several seeds).
  for (const long seed : {1L, 2L, 42L}) {
    const auto d = random_profile(seed);
    const double dt = 0.037, T = 4000.0;  // sampled well above the 10 Hz Nyquist rate
    const int n = static_cast<int>(T / dt);
    Vec6 sq = Vec6::Zero(), sum = Vec6::Zero();
    for (int i = 0; i < n; ++i) {
      const Vec6 w = d->at(i * dt);
      sq += w.cwiseProduct(w);
      sum += w;
    }
    const Vec6 rms = (sq / n).cwiseSqrt();
    for (int k = 0; k < 6; ++k) {
      const double A = std::abs(amplitudes()[k]);
      EXPECT_NEAR(rms[k] / A, 1.0, 0.02) << "seed " << seed << " dof " << k;
      EXPECT_LT(std::abs(sum[k] / n) / A, 0.02) << "zero mean, seed " << seed << " dof " << k;
    }
  }
}

TEST(Disturbance, RandomIsReproducibleFromItsSeed) {
  const auto a = random_profile(5), b = random_profile(5), c = random_profile(6);
  int differ = 0;
  for (const double t : {0.0, 0.11, 1.7, 33.3}) {
    EXPECT_EQ(a->at(t), b->at(t));
    if ((a->at(t) - c->at(t)).norm() > 1e-6) ++differ;
  }
  EXPECT_EQ(differ, 4);
  // The default seed is a seed like any other: omitting it equals seed 1.
  const auto dflt = make("random", {{"amplitude", OptionValue::of_vec6(amplitudes())}});
  const auto one = random_profile(1);
  EXPECT_EQ(dflt->at(0.37), one->at(0.37));
}

TEST(Disturbance, RandomFrequenciesScaleWithTheBandwidth) {
  // f_j = bandwidth (1 - u_j) with the same draws: w_{2b}(t) = w_b(2 t).
  const auto b5 = random_profile(9, 5.0), b10 = random_profile(9, 10.0);
  for (const double t : {0.0, 0.013, 0.4, 2.9})
    EXPECT_LT((b10->at(t) - b5->at(2.0 * t)).norm(), 1e-12);
}

TEST(Disturbance, RandomIsBandLimited) {
  // |w_k'(t)| <= A_k sqrt(2/K) sum_j 2 pi f_j <= 2 pi bw A_k sqrt(2 K); the central difference
  // adds at most h^2 / 6 max|w'''| <= h^2 / 6 (2 pi bw)^3 A_k sqrt(2 K). The long-time RMS of w'
  // is A 2 pi sqrt(mean f_j^2) <= 2 pi bw A.
  const double bw = 5.0, h = 1e-4, w = 2.0 * M_PI * bw;
  const auto d = random_profile(3, bw);
  const double dt = 0.013, T = 600.0;
  const int n = static_cast<int>(T / dt);
  Vec6 peak = Vec6::Zero(), sq = Vec6::Zero();
  for (int i = 0; i < n; ++i) {
    const double t = i * dt + 0.5 * h;
    const Vec6 dw = (d->at(t + h) - d->at(t - h)) / (2.0 * h);
    peak = peak.cwiseMax(dw.cwiseAbs());
    sq += dw.cwiseProduct(dw);
  }
  for (int k = 0; k < 6; ++k) {
    const double A = std::abs(amplitudes()[k]);
    const double bound = w * A * std::sqrt(2.0 * kK) * (1.0 + h * h * w * w / 6.0) + 1e-9;
    EXPECT_LE(peak[k], bound) << k;
    EXPECT_LE(std::sqrt(sq[k] / n), 1.02 * w * A) << k;
    // And it does move: a profile with RMS A and no content would fail the RMS test above.
    EXPECT_GT(peak[k], 0.0) << k;
  }
}

TEST(Disturbance, BadOptionsNameTheOption) {
  for (const double bw : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN()}) {
    try {
      random_profile(1, bw);
      ADD_FAILURE() << "bandwidth " << bw << " accepted";
    } catch (const OptionError& e) {
      EXPECT_EQ(e.option(), "bandwidth_hz");
    }
  }
  for (const std::string type : {"none", "random", "sine"}) {
    try {
      make(type, {{"seed", OptionValue::of_integer(-1)}});
      ADD_FAILURE() << type << ": seed -1 accepted";
    } catch (const OptionError& e) {
      EXPECT_EQ(e.option(), "seed") << type;
    }
  }
}

}  // namespace
}  // namespace cdpr
