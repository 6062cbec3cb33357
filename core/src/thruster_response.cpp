#include "auv/core/thruster_response.hpp"

#include <algorithm>
#include <cmath>

namespace auv {

ThrusterResponse::ThrusterResponse(const ThrusterResponseParams& p)
    : enabled_(p.enabled),
      curve_(p.calibration.has_value()),
      lag_s_(p.lag_s),
      dead_band_n_(p.dead_band_n),
      slew_n_per_s_(p.slew_n_per_s) {
  if (curve_) cal_ = p.calibration->thrusters;
  for (int i = 0; i < kThrusters; ++i) w_(i) = cal_[static_cast<std::size_t>(i)].neutral_us;
}

void ThrusterResponse::set_step(double h) noexcept {
  h_ = h;
  if (lag_s_ > 0.0) {
    decay_ = std::exp(-h / lag_s_);
    mean_ = (lag_s_ / h) * -std::expm1(-h / lag_s_);  // (τ/h)(1 − a), accurate for h ≪ τ
  }
}

Vec8 ThrusterResponse::step(const Vec8& command_n, double h) noexcept {
  if (!enabled_) return command_n;
  if (h != h_) set_step(h);
  Vec8 applied;
  for (int i = 0; i < kThrusters; ++i) {
    const double u = command_n(i);
    const double u1 = after_dead_band(u, dead_band_n_);
    double u2 = u1;
    if (curve_) {
      const ThrusterCalibration& c = cal_[static_cast<std::size_t>(i)];
      const double target = std::round(thrust_to_pwm(c, u1));  // hardware receives whole µs
      w_(i) = slew_step(c, w_(i), target, h);
      u2 = pwm_to_thrust(c, w_(i));
    }
    if (slew_n_per_s_ > 0.0) {
      const double step = slew_n_per_s_ * h;
      z_(i) += std::clamp(u2 - z_(i), -step, step);
    } else {
      z_(i) = u2;
    }
    if (lag_s_ > 0.0) {
      const double gap = y_(i) - z_(i);
      applied(i) = z_(i) + gap * mean_;
      y_(i) = z_(i) + gap * decay_;
    } else {
      applied(i) = y_(i) = z_(i);
    }
  }
  return applied;
}

}  // namespace auv
