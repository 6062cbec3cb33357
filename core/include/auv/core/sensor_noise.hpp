#pragma once
/// [project, issue 12] The plant's sensor noise: what a navigation filter hands a real controller is the state plus
/// an error. Zero-mean Gaussian, the same σ in each unit of η and ν (m, rad, m/s, rad/s), from a seeded generator so a
/// run is reproducible and lockstep equals offline.
#include <cstdint>
#include <random>

#include "auv/core/types.hpp"

namespace auv {

/// Sensor noise of the emulated navigation.
struct SensorNoiseParams {
  double stddev = 0.0;     ///< σ of every component of η and ν (m, rad, m/s, rad/s); 0: the true state
  std::uint64_t seed = 1;  ///< seed of the noise sequence
};

/// Adds the noise to each sampled state. Allocation-free.
class SensorNoise {
 public:
  /// A generator seeded from params.seed.
  explicit SensorNoise(const SensorNoiseParams& params) : params_(params), rng_(params.seed) {}
  /// The state as measured: x plus one fresh draw per component of η and ν (x itself when σ is 0).
  VehicleState measure(const VehicleState& x) {
    if (params_.stddev <= 0.0) return x;
    VehicleState m = x;
    for (int i = 0; i < kDof; ++i) m.eta(i) += params_.stddev * normal_(rng_);
    for (int i = 0; i < kDof; ++i) m.nu(i) += params_.stddev * normal_(rng_);
    return m;
  }

 private:
  SensorNoiseParams params_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace auv
