#pragma once
/// The figures every run reports (spec §5). Offline analysis: allocates, never called in a step.
#include <array>
#include <optional>
#include <vector>

#include "auv/core/thrusters.hpp"
#include "auv/core/types.hpp"

namespace auv {

/// One controller-rate sample of a run, as the metrics need it.
struct MetricsSample {
  double t = 0.0;                 ///< simulated time (s)
  Vec6 eta_err = Vec6::Zero();    ///< η̃ (m, rad)
  Vec6 nu_err = Vec6::Zero();     ///< ν̃ = ν − ν_c (m/s, rad/s)
  Vec8 u_cmd = Vec8::Zero();      ///< commanded (clipped) thrust (N)
  double beta_hat = 0.0;          ///< β̂
};

/// The bands and thresholds of spec §5.
struct MetricsParams {
  double epsilon = 0.01;            ///< pose band ε and velocity band (m, rad, m/s, rad/s)
  double yaw_rate_band = 0.2;       ///< the yaw-rate error's band (rad/s)
  double settle_hold_s = 10.0;      ///< how long the pose band must hold to count as settled (s)
  double rms_fallback_start_s = 30.0;  ///< RMS window start when the run never settles (s)
  double chatter_after_s = 10.0;    ///< chatter counted after this time (s)
  double umax_n = kDefaultUmaxN;    ///< saturation level (N)
};

/// Spec §5 figures; an empty optional is "null" (never happened).
struct RunMetrics {
  std::optional<double> settle_time_s;    ///< first time all |η̃ᵢ| ≤ ε, then held ≥ 10 s
  std::optional<double> hold_until_s;     ///< last time the pose band held unbroken from settling
  std::optional<double> recovery_time_s;  ///< s from fault onset until both bands hold to the end
  std::optional<std::array<double, 6>> max_abs_eta_error_after_recovery;  ///< from recovery to the end
  std::optional<std::array<double, 6>> max_abs_nu_error_after_recovery;   ///< from recovery to the end
  std::optional<double> rms_position_error_m;    ///< RMS ‖η̃₁..₃‖ from settling (or 30 s) to the end; empty window: null
  std::optional<double> rms_attitude_error_rad;  ///< RMS ‖η̃₄..₆‖ over the same window
  double saturation_fraction = 0.0;       ///< share of thruster samples at ±umax
  double chatter_sign_changes_per_s = 0.0;  ///< busiest thruster's sign changes per second
  double beta_hat_end = 0.0;              ///< β̂ at the end
};

/// True when every |η̃ᵢ| ≤ ε.
bool pose_in_band(const MetricsSample& s, const MetricsParams& p);
/// True when every |ν̃ᵢ| ≤ ε except the yaw rate, whose band is yaw_rate_band.
bool velocity_in_band(const MetricsSample& s, const MetricsParams& p);

/// Computes the figures; fault_onset_s empty for a healthy scenario (then "after recovery" means
/// after settling). Samples must be in time order.
RunMetrics compute_metrics(const std::vector<MetricsSample>& samples, std::optional<double> fault_onset_s,
                           const MetricsParams& p = MetricsParams{});

}  // namespace auv
