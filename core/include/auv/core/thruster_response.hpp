#pragma once
/// [project] What real thrusters do to a command, for the plant emulator (issue 11, item 5): a dead
/// band, the calibration's thrust curve (asymmetric forward/reverse, whole-µs widths, the width's
/// slew limit, the curve's end limits), a thrust slew limit and a first-order thrust lag. Off by
/// default (the identity, bit for bit). Equations, per thruster i and plant step h (s), u the
/// commanded thrust (N) held over the step:
///
///   dead band   u₁ = 0 when |u| ≤ d (or u not finite), else u        — the ESC starts late, then
///                                                                       follows the curve
///   curve       w* = round(thrust_to_pwm(cal, u₁))                    — the width the bridge sends (µs)
///   width slew  wₖ = slew_step(cal, wₖ₋₁, w*, h)                      — the bridge's slew limit (µs/s)
///   delivered   u₂ = pwm_to_thrust(cal, wₖ)                           — the curve's thrust at that width
///   thrust slew zₖ = zₖ₋₁ + clamp(u₂ − zₖ₋₁, ±r·h)                    — the motor's own rate limit (N/s)
///   lag         yₖ = zₖ + (yₖ₋₁ − zₖ)·a,  a = exp(−h/τ)               — exact for zₖ held over the step
///   applied     ȳ  = zₖ + (yₖ₋₁ − zₖ)·(τ/h)(1 − a)                    — the lag's mean over the step
///                                                                       (the step's impulse is exact)
/// Without a calibration the curve, width and width slew are skipped (u₂ = u₁); d = 0, r = 0 and
/// τ = 0 switch their stage off. The plant's fault model and saturation act on ȳ afterwards.
/// Pure math: no I/O, fixed size, no allocation or exceptions in step().
#include <array>
#include <cmath>
#include <optional>

#include "auv/core/thruster_curve.hpp"
#include "auv/core/types.hpp"

namespace auv {

/// A command u (N) once a dead band of half-width d (N) has taken its share: nothing from a command inside it, and
/// nothing from a non-finite one, which no width can carry. The emulated thrusters and the motion estimator's
/// prediction (told thrusters.dead_band_n) both apply it.
inline double after_dead_band(double u, double d) noexcept {
  return (!std::isfinite(u) || std::abs(u) <= d) ? 0.0 : u;
}

/// The emulated thrusters' parameters (the config's `plant.thruster_response`).
struct ThrusterResponseParams {
  bool enabled = false;                    ///< false: the command is delivered as it is (the paper's thrusters)
  std::optional<Calibration> calibration;  ///< the thrust curve (the bridge's file); empty: an ideal curve
  double lag_s = 0.0;                      ///< τ, first-order thrust lag time constant (s); 0: none
  double dead_band_n = 0.0;                ///< d, commands with |u| ≤ d deliver nothing (N); 0: none
  double slew_n_per_s = 0.0;               ///< r, fastest change of the delivered thrust (N/s); 0: no limit
};

/// The eight emulated thrusters: their state and one step. Copyable, fixed size.
class ThrusterResponse {
 public:
  /// Starts at rest: widths neutral, thrust zero.
  explicit ThrusterResponse(const ThrusterResponseParams& p = {});
  /// True when the response changes anything (enabled).
  bool enabled() const { return enabled_; }
  /// The thrust applied over the next step of h seconds for a command held over it (N); advances
  /// the state to the step's end. The identity when not enabled.
  Vec8 step(const Vec8& command_n, double h) noexcept;
  /// The lag's output at the current time (N): yₖ.
  const Vec8& thrust() const { return y_; }
  /// The widths the thrusters receive now (µs; neutral without a calibration).
  const Vec8& width_us() const { return w_; }

 private:
  /// Recomputes a and (τ/h)(1 − a) for a new step length.
  void set_step(double h) noexcept;

  bool enabled_ = false;
  bool curve_ = false;  // a calibration was given
  std::array<ThrusterCalibration, kThrusters> cal_{};
  double lag_s_ = 0.0, dead_band_n_ = 0.0, slew_n_per_s_ = 0.0;
  double h_ = 0.0, decay_ = 0.0, mean_ = 0.0;  // h, a = exp(−h/τ), (τ/h)(1 − a)
  Vec8 w_ = Vec8::Zero();  // widths (µs)
  Vec8 z_ = Vec8::Zero();  // thrust after the slew limit (N)
  Vec8 y_ = Vec8::Zero();  // lag state (N)
};

}  // namespace auv
