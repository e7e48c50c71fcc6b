// Band-limited random wrench: per DOF a sum of K = 16 sinusoids with seeded frequencies, uniform
// in (0, bandwidth], and phases. Smooth (RK4 keeps its order), reproducible, allocation-free.
// Each sinusoid has RMS 1/sqrt(2), so sqrt(2 / K) scales the sum to RMS 1 per unit amplitude.
#include <cmath>
#include <random>

#include "cdpr/dynamics/disturbance.hpp"

namespace {
class RandomDisturbance final : public cdpr::Disturbance {
 public:
  static constexpr int kComponents = 16;
  RandomDisturbance(const cdpr::Vec6& rms, double bandwidth_hz, std::uint64_t seed) : rms_(rms) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> uf(0.0, 1.0);
    for (int k = 0; k < 6; ++k)
      for (int j = 0; j < kComponents; ++j) {
        freq_[k][j] = bandwidth_hz * (1.0 - uf(rng));  // (0, bandwidth]
        phase_[k][j] = 2.0 * M_PI * uf(rng);
      }
  }
  cdpr::Vec6 at(double t) const override {
    const double scale = std::sqrt(2.0 / kComponents);
    cdpr::Vec6 w;
    for (int k = 0; k < 6; ++k) {
      double s = 0.0;
      for (int j = 0; j < kComponents; ++j)
        s += std::sin(2.0 * M_PI * freq_[k][j] * t + phase_[k][j]);
      w[k] = rms_[k] * scale * s;
    }
    return w;
  }

 private:
  cdpr::Vec6 rms_;
  double freq_[6][kComponents] = {};
  double phase_[6][kComponents] = {};
};
}  // namespace

CDPR_REGISTER_BUILTIN(cdpr::DisturbanceRegistry, registry) {
  cdpr::DisturbanceEntry e;
  e.name = "random";
  e.description = "band-limited random: 16 seeded sinusoids per DOF, RMS = amplitude";
  e.rank = 5;
  e.options = {
      {"amplitude", cdpr::OptionValue::of_vec6(cdpr::Vec6::Zero()), "RMS per DOF (N, N m)"},
      {"bandwidth_hz", cdpr::OptionValue::of_number(5.0), "highest frequency (Hz), > 0"}};
  e.make = [](const cdpr::OptionValues& o) -> std::unique_ptr<cdpr::Disturbance> {
    const double bw = o.number("bandwidth_hz");
    if (!(bw > 0)) throw cdpr::OptionError("bandwidth_hz", "expected a positive bandwidth");
    return std::make_unique<RandomDisturbance>(o.vec6("amplitude"), bw,
                                               static_cast<std::uint64_t>(o.integer("seed")));
  };
  registry.add(e);
}
