#include "stability_tail.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace cdpr::detail {

StabilityTail::StabilityTail(double t_end_s, StabilityVerdict& v) : v_(v) {
  v_ = StabilityVerdict{};
  v_.tail_start_s = (1.0 - kStabilityTailFraction) * t_end_s;
}

void StabilityTail::sample(double t, const Vec6& e, const ControlOutput& out) {
  if (t < v_.tail_start_s - 1e-12) return;
  const double tmin = out.tensions_N.minCoeff();
  tmin_ = std::min(tmin_, tmin);
  // Below the controllers' 1 uN tolerance: a distribution at a lower bound of 0 (CASPR's
  // robots) rounds to -1e-14 N, which is no slack cable.
  if (tmin < -kTensionTolerance_N) ++negative_;
  e_p_ += e.head<3>().squaredNorm();
  e_r_ += e.tail<3>().squaredNorm();
  ++n_;
  if (e_have_ >= 2) {
    const Vec6 d2 = e - 2.0 * e_prev1_ + e_prev2_;
    d2_p_ += d2.head<3>().squaredNorm();
    d2_r_ += d2.tail<3>().squaredNorm();
    ++d2_n_;
  }
  e_prev2_ = e_prev1_;
  e_prev1_ = e;
  e_have_ = std::min(e_have_ + 1, 2);
}

void StabilityTail::classify(bool diverged, const char* reason) {
  StabilityVerdict& V = v_;
  if (n_ > 0) {
    V.tail_rms_position_m = std::sqrt(e_p_ / static_cast<double>(n_));
    V.tail_rms_rotation_rad = std::sqrt(e_r_ / static_cast<double>(n_));
  }
  if (d2_n_ > 0) {
    // An error below 1e-12 (m, rad) has no oscillation worth the name (exact tracking).
    auto ratio = [&](double d2_sum, double rms) {
      const double d2 = std::sqrt(d2_sum / static_cast<double>(d2_n_));
      return rms > 1e-12 ? d2 / rms : 0.0;
    };
    V.oscillation_position = ratio(d2_p_, V.tail_rms_position_m);
    V.oscillation_rotation = ratio(d2_r_, V.tail_rms_rotation_rad);
  }
  V.tail_min_tension_N = std::isfinite(tmin_) ? tmin_ : 0.0;  // 0: no tail sample yet
  V.tail_negative_samples = negative_;
  V.cls = StabilityClass::Stable;
  V.reason.clear();
  char buf[160];
  if (diverged) {
    V.cls = StabilityClass::Diverged;
    V.reason = reason;
  } else if (V.tail_negative_samples > 0) {
    V.cls = StabilityClass::LimitCycle;
    std::snprintf(buf, sizeof buf, "commanded tension down to %.4g N in %ld tail samples",
                  V.tail_min_tension_N, V.tail_negative_samples);
    V.reason = buf;
  } else if (d2_n_ >= 8 &&
             std::max(V.oscillation_position, V.oscillation_rotation) > kOscillationRatio) {
    V.cls = StabilityClass::LimitCycle;
    std::snprintf(buf, sizeof buf,
                  "high-frequency oscillation (second-difference ratio %.3g position, %.3g "
                  "rotation)",
                  V.oscillation_position, V.oscillation_rotation);
    V.reason = buf;
  }
}

}  // namespace cdpr::detail
