#pragma once
/// [project, beyond the paper] Estimates each thruster's effectiveness Ê from thruster telemetry
/// (the thrust each one reports delivering against the thrust it was told), for the active
/// allocation u = (BÊ)⁺τ of spec §2. Allocation-free; one update per control period.
#include "auv/core/thrusters.hpp"
#include "auv/core/types.hpp"

namespace auv {

/// Tuning of the estimator.
struct EstimatorParams {
  double time_constant_s = 0.2;   ///< first-order filter time constant (s): detection vs noise
  double min_command_n = 5.0;     ///< below this |command| (N) a ratio says nothing: hold the estimate
  double umax_n = kDefaultUmaxN;         ///< saturation (N): the ratio is taken against sat(command)
};

/// Low-pass filtered ratio delivered / commanded per thruster, clamped to [0, 1].
class EffectivenessEstimator {
 public:
  /// Starts from healthy thrusters (Ê = 1).
  explicit EffectivenessEstimator(const EstimatorParams& params = EstimatorParams{});
  /// Folds in one period's telemetry: commanded and delivered thrust (N) over dt (s).
  void update(const Vec8& commanded_n, const Vec8& delivered_n, double dt);
  /// Ê now.
  const Vec8& estimate() const { return e_hat_; }
  /// Back to healthy.
  void reset() { e_hat_.setOnes(); }

 private:
  EstimatorParams params_;
  Vec8 e_hat_ = Vec8::Ones();
};

}  // namespace auv
