#pragma once
/// The figures every run reports (spec §5), computed in one pass with bounded memory, and the
/// divergence check that decides whether a run has any figures at all.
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

/// Why a fault run has no recovery time although it has a fault.
enum class RecoveryNote {
  kNone,              ///< recovery_time_s is meaningful (a number, or null: never recovered)
  kFaultAfterEnd,     ///< the fault's onset is after the last sample: it never happened in the run
};

/// Spec §5 figures; an empty optional is "null" (never happened).
struct RunMetrics {
  std::optional<double> settle_time_s;    ///< first time all |η̃ᵢ| ≤ ε, then held ≥ 10 s
  std::optional<double> hold_until_s;     ///< last time the pose band held unbroken from settling
  std::optional<double> recovery_time_s;  ///< s from fault onset until both bands hold to the end
  /// [project] s from fault onset until the pose band alone holds to the end: under sensor noise the controller's
  /// jitter breaks the 0.01 rad/s velocity band while the pose stays well inside its own.
  std::optional<double> pose_recovery_time_s;
  RecoveryNote recovery_note = RecoveryNote::kNone;  ///< why recovery_time_s is null when not "never recovered"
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

/// The spec §5 figures of a run fed one sample at a time, in time order: memory does not grow
/// with the run. Every figure needs only a running state: settling is the first in-band streak
/// that lasts settle_hold_s; recovery is "both bands hold to the end", i.e. the sample after the
/// last violation at or after the onset; the maxima and RMS sums restart whenever their window's
/// start moves (a broken streak, a new violation). No allocation.
class MetricsAccumulator {
 public:
  /// fault_onset_s empty for a healthy scenario (then "after recovery" means after settling).
  explicit MetricsAccumulator(std::optional<double> fault_onset_s, const MetricsParams& p = MetricsParams{});
  /// Adds the next sample (t not before the previous one's).
  void add(const MetricsSample& s);
  /// The figures of the samples added so far.
  RunMetrics result() const;

 private:
  struct Window {  // the running figures from a window's first sample to the latest
    std::array<double, 6> max_eta{}, max_nu{};
    double sum_pos = 0.0, sum_att = 0.0;
    std::size_t count = 0;
    void reset() { *this = Window{}; }
    void add(const MetricsSample& s);
  };
  std::optional<double> onset_;
  MetricsParams p_;
  std::size_t n_ = 0;
  double t_last_ = 0.0;
  double beta_last_ = 0.0;
  // Settling: the current in-band streak (before settling), then the hold after it.
  std::optional<double> streak_t_;
  std::optional<double> settle_t_;
  std::optional<double> hold_until_t_;
  bool holding_ = false;
  Window settle_window_;  // from the streak's (then the settle time's) first sample to the end
  // Recovery: the first sample after the last violation at or after the onset.
  bool seen_onset_ = false;
  bool broken_ = false;
  std::optional<double> from_t_;
  Window recovery_window_;
  bool pose_broken_ = false;          // the pose band broke at or after the onset
  std::optional<double> pose_from_t_;  // the pose band has held since
  Window fallback_window_;  // RMS from rms_fallback_start_s when the run never settles
  // Saturation and chatter.
  std::size_t saturated_ = 0;
  std::array<int, kThrusters> changes_{};
  std::array<double, kThrusters> last_sign_{};
  double t_first_chatter_ = -1.0;
};

/// Computes the figures of a whole series (a MetricsAccumulator fed every sample).
RunMetrics compute_metrics(const std::vector<MetricsSample>& samples, std::optional<double> fault_onset_s,
                           const MetricsParams& p = MetricsParams{});

/// The bound beyond which a run has diverged: no figure of it means anything. On velocity, not
/// on η: the helix's depth and unwrapped yaw grow with the run, while a 150 N vehicle's speeds
/// stay below 1 m/s and 1 rad/s (0.51 at most in every scenario, the paper's untuned law
/// included); bounded ν also bounds how far η can go in a run.
struct DivergenceBounds {
  double max_abs_nu = 10.0;  ///< |νᵢ| (m/s, rad/s)
};

/// Why a sample ends a run: the first non-finite component of η or ν, or of ν beyond its bound.
struct Divergence {
  double time_s = 0.0;      ///< simulated time of the sample (s)
  bool non_finite = false;  ///< true: NaN or ±Inf; false: beyond its bound
  bool in_nu = false;       ///< the component is in ν (else in η)
  int index = 0;            ///< 0..5
  double value = 0.0;       ///< the offending value
  double bound = 0.0;       ///< the bound it broke (0 when non-finite)
};

/// Empty when η and ν are finite and ν within its bound, else the first offending component.
std::optional<Divergence> check_divergence(double t, const Vec6& eta, const Vec6& nu,
                                           const DivergenceBounds& b = DivergenceBounds{});

}  // namespace auv
