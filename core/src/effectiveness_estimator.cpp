#include "auv/core/effectiveness_estimator.hpp"

#include <algorithm>
#include <cmath>

namespace auv {

EffectivenessEstimator::EffectivenessEstimator(const EstimatorParams& params) : params_(params) {}

void EffectivenessEstimator::update(const Vec8& commanded, const Vec8& delivered, double dt) {
  if (!(dt > 0.0) || !commanded.allFinite() || !delivered.allFinite()) return;  // bad telemetry: hold
  const double gain = 1.0 - std::exp(-dt / params_.time_constant_s);
  for (int i = 0; i < kThrusters; ++i) {
    const double c = std::clamp(commanded(i), -params_.umax_n, params_.umax_n);
    if (std::abs(c) < params_.min_command_n) continue;
    const double ratio = std::clamp(delivered(i) / c, 0.0, 1.0);
    e_hat_(i) += gain * (ratio - e_hat_(i));
  }
}

}  // namespace auv
