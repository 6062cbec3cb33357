#include "health_evaluator.hpp"

#include <cmath>
#include <string_view>

#include <fmt/format.h>

namespace auv::monitor {

HealthEvaluator::HealthEvaluator(const io::StackParams& p, const ScenarioConfig& scenario)
    : params_(p),
      umax_(scenario.thrusters.umax_n),
      estimator_(estimator_params(scenario)),
      period_s_(1.0 / scenario.controller_rate_hz) {
  if (scenario.fdi.enabled) fdi_.emplace(scenario);
}

std::optional<FdiUpdate> HealthEvaluator::observe(const dds::StateSample& s) {
  if (!fdi_) return std::nullopt;
  return fdi_->observe(s);
}

std::optional<FdiUpdate> HealthEvaluator::observe(const dds::CommandSample& c) {
  if (!fdi_) return std::nullopt;
  return fdi_->observe(c);
}

void HealthEvaluator::observe(const dds::ControllerStatusSample& s) {
  position_error_m_ = s.eta_err.head<3>().norm();
  controller_failsafe_ = s.timing.zero_thrust_failsafe;
  clock_skew_ = s.timing.clock_skew;
  clock_offset_s_ = s.timing.state_clock_offset_s.value_or(0.0);
  unreachable_axes_ = s.unreachable_axes;
  short_axes_ = s.short_axes;
  given_up_axes_ = s.given_up_axes;
}

void HealthEvaluator::observe(const dds::ThrusterStatusSample& s) {
  int n = 0;
  for (int i = 0; i < kThrusters; ++i)
    if (std::abs(s.commanded(i)) >= umax_ - 1e-9) ++n;
  window_.emplace_back(s.sim_time, n);
  window_saturated_ += n;
  while (!window_.empty() && window_.front().first < s.sim_time - 1.0) {
    window_saturated_ -= window_.front().second;
    window_.pop_front();
  }
  plant_failsafe_ = s.failsafe;
  // Ê from what the device reports it delivered (an emulator's model, a bridge's RPM estimate);
  // telemetry without a thrust figure cannot move it.
  if (s.thrust && s.sim_time > last_telemetry_t_) {
    estimator_.update(s.commanded, *s.thrust, period_s_);
    last_telemetry_t_ = s.sim_time;
  }
}

double HealthEvaluator::saturation_share() const {
  return window_.empty() ? 0.0
                         : static_cast<double>(window_saturated_) / static_cast<double>(window_.size() * kThrusters);
}

dds::HealthSample HealthEvaluator::evaluate(const Liveliness& l) {
  dds::HealthSample h;
  h.vehicle_id = params_.vehicle_id;
  h.controller_alive = l.controller_alive;
  h.plant_alive = l.plant_alive;
  h.faults_alive = l.faults_alive;
  h.deadline_misses = l.deadline_misses;
  std::string msg;
  auto raise = [&](std::uint32_t bit, const std::string& what) {
    h.alarms |= bit;
    msg += (msg.empty() ? "" : "; ") + what;
  };
  if (!l.controller_alive) raise(dds::kAlarmControllerLost, "controller lost");
  if (!l.plant_alive) raise(dds::kAlarmPlantLost, "plant lost");
  if (l.deadline_misses > 0) raise(dds::kAlarmDeadlineMissed, fmt::format("{} deadline misses", l.deadline_misses));
  if (position_error_m_ > params_.alarm_position_error_m)
    raise(dds::kAlarmTracking, fmt::format("position error {:.3f} m", position_error_m_));
  if (saturation_share() > params_.alarm_saturation_fraction)
    raise(dds::kAlarmSaturation, fmt::format("{:.0f}% of thrust saturated", 100.0 * saturation_share()));
  if (l.rejected > 0) raise(dds::kAlarmNonFinite, fmt::format("{} samples rejected", l.rejected));
  if (controller_failsafe_ || plant_failsafe_) raise(dds::kAlarmFailsafe, "zero-thrust failsafe");
  if (clock_skew_)
    raise(dds::kAlarmClockSkew, fmt::format("clock skew {:+.3f} s plant vs controller: sync with chrony or PTP", clock_offset_s_));
  if (unreachable_axes_ != 0 || short_axes_ != 0) {
    const auto names = [](std::uint32_t bits) {
      static constexpr const char* kAxes[kDof] = {"x", "y", "z", "roll", "pitch", "yaw"};
      std::string axes;
      for (int i = 0; i < kDof; ++i)
        if (bits & (1u << i)) axes += (axes.empty() ? "" : "+") + std::string(kAxes[i]);
      return axes;
    };
    std::string what = "reference unreachable: ";
    if (unreachable_axes_ != 0) what += names(unreachable_axes_) + " given up";
    if (short_axes_ != 0)
      what += (unreachable_axes_ != 0 ? ", " : "") + ("too little authority on " + names(short_axes_));
    if (given_up_axes_ != 0) what += " (" + names(given_up_axes_) + " given up)";
    raise(dds::kAlarmUnreachable, what);
  }
  if (fdi_ && fdi_->estimate()) {
    const FdiEstimate& est = *fdi_->estimate();
    h.motion_effectiveness = est.effectiveness;
    h.motion_effectiveness_sigma = est.sigma;
    if (!est.consistent) {
      // Either guard: the armed detector's recent firing, or the unarmed one's over the settling's last quarter.
      raise(dds::kAlarmThrusterFault,
            fmt::format("motion estimate inconsistent (detector firing on {:.0f}% of steps, {:.0f}% while settling): "
                        "not acted on", 100.0 * est.fire_rate, 100.0 * est.settle_fire_share));
    } else if (est.alarm) {
      std::string weak;
      for (int i = 0; i < kThrusters; ++i)
        if (est.effectiveness(i) < 1.0 - kIsolationTolerance)
          weak += fmt::format("{}T{} {:.2f}±{:.2f}", weak.empty() ? "" : ", ", i + 1, est.effectiveness(i), est.sigma(i));
      raise(dds::kAlarmThrusterFault, weak.empty() ? std::string("thruster fault: learning a change of the motion")
                                                   : "thruster fault: " + weak);
    }
  }
  // The wire carries kHealthMessageMax bytes: cut here, on a character boundary and marked, so that what is
  // published, recorded and streamed to topics/ is one message.
  if (msg.size() > dds::kHealthMessageMax) {
    constexpr std::string_view kCut = "…";
    std::size_t n = dds::kHealthMessageMax - kCut.size();
    while (n > 0 && (static_cast<unsigned char>(msg[n]) & 0xC0u) == 0x80u) --n;  // not inside a UTF-8 sequence
    msg = msg.substr(0, n) + std::string(kCut);
  }
  h.message = msg.empty() ? "ok" : msg;
  if (last_telemetry_t_ >= 0.0) h.effectiveness_estimate = estimator_.estimate();
  return h;
}

}  // namespace auv::monitor
