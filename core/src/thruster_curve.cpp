#include "auv/core/thruster_curve.hpp"

#include <algorithm>
#include <cmath>

namespace auv {
namespace {

/// One direction of a curve in magnitudes: x = |thrust| rising from 0, y = |width − neutral|
/// rising from the dead band's edge (or, for the rpm column, y = |rpm| rising from 0). Both
/// directions and both columns interpolate through this one view.
struct Side {
  const Curve& curve;
  double sign;         ///< +1 forward, −1 reverse
  bool rpm = false;    ///< y is the rpm column instead of the pulse width
  double x(std::size_t i) const { return sign * curve.points[i].thrust_n; }
  double y(std::size_t i, const ThrusterCalibration& c) const {
    return rpm ? sign * curve.points[i].rpm : sign * (curve.points[i].pwm_us - c.neutral_us);
  }
  double y_anchor(const ThrusterCalibration& c) const { return rpm ? 0.0 : c.dead_band_us; }
};

/// The piecewise-linear chain (0, anchor), points… mapped from x to y, or from y to x when
/// `inverse`; clamped to the last point. One walk serves both directions exactly.
double along_chain(const Side& s, const ThrusterCalibration& c, double in, bool inverse) {
  double x0 = 0.0, y0 = s.y_anchor(c);
  for (std::size_t i = 0; i < s.curve.size; ++i) {
    const double x1 = s.x(i), y1 = s.y(i, c);
    const double from0 = inverse ? y0 : x0, from1 = inverse ? y1 : x1, to0 = inverse ? x0 : y0, to1 = inverse ? x1 : y1;
    if (in <= from1) return to0 + (to1 - to0) * (in - from0) / (from1 - from0);
    x0 = x1;
    y0 = y1;
  }
  return inverse ? x0 : y0;
}

}  // namespace

double thrust_to_pwm(const ThrusterCalibration& c, double thrust_n) noexcept {
  if (!std::isfinite(thrust_n) || thrust_n == 0.0) return c.neutral_us;
  const double along = c.reversed ? -thrust_n : thrust_n;  // in the thruster's own direction
  const Side s = along > 0.0 ? Side{c.forward, 1.0} : Side{c.reverse, -1.0};
  const double pwm = c.neutral_us + s.sign * along_chain(s, c, s.sign * along, false);
  return std::clamp(pwm, c.min_us, c.max_us);
}

double pwm_to_thrust(const ThrusterCalibration& c, double pwm_us) noexcept {
  if (!std::isfinite(pwm_us)) return std::nan("");
  const double offset = pwm_us - c.neutral_us;
  if (std::abs(offset) <= c.dead_band_us) return 0.0;
  const Side s = offset > 0.0 ? Side{c.forward, 1.0} : Side{c.reverse, -1.0};
  const double along = s.sign * along_chain(s, c, std::abs(offset), true);
  return c.reversed ? -along : along;
}

std::optional<double> pwm_to_rpm(const ThrusterCalibration& c, double pwm_us) noexcept {
  if (!c.forward.has_rpm || !c.reverse.has_rpm || !std::isfinite(pwm_us)) return std::nullopt;
  const double offset = pwm_us - c.neutral_us;
  if (std::abs(offset) <= c.dead_band_us) return 0.0;
  const Curve& curve = offset > 0.0 ? c.forward : c.reverse;
  const double sign = offset > 0.0 ? 1.0 : -1.0;
  const double thrust = along_chain(Side{curve, sign}, c, std::abs(offset), true);  // |N|, own direction
  return sign * along_chain(Side{curve, sign, true}, c, thrust, false);
}

std::optional<double> rpm_to_thrust(const ThrusterCalibration& c, double rpm) noexcept {
  if (!c.forward.has_rpm || !c.reverse.has_rpm || !std::isfinite(rpm)) return std::nullopt;
  if (rpm == 0.0) return 0.0;
  const Side s = rpm > 0.0 ? Side{c.forward, 1.0, true} : Side{c.reverse, -1.0, true};
  const double along = s.sign * along_chain(s, c, std::abs(rpm), true);
  return c.reversed ? -along : along;
}

double slew_step(const ThrusterCalibration& c, double prev_us, double target_us, double dt_s) noexcept {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s) || !std::isfinite(target_us)) return prev_us;
  const double max_change = c.slew_us_per_s * dt_s;
  return prev_us + std::clamp(target_us - prev_us, -max_change, max_change);
}

double pwm_to_normalised(const ThrusterCalibration& c, double pwm_us) noexcept {
  if (!std::isfinite(pwm_us)) return 0.0;
  const double offset = pwm_us - c.neutral_us;
  const double side = offset > 0.0 ? c.max_us - c.neutral_us : c.neutral_us - c.min_us;
  return std::clamp(offset / side, -1.0, 1.0);
}

ThrustLimits thrust_limits(const ThrusterCalibration& c) noexcept {
  // In the thruster's own direction: undo the mounting flip pwm_to_thrust applies.
  const double flip = c.reversed ? -1.0 : 1.0;
  return {flip * pwm_to_thrust(c, c.max_us), flip * pwm_to_thrust(c, c.min_us)};
}

}  // namespace auv
