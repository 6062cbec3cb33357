#include "auv/bridge/lifecycle.hpp"

#include <cmath>
#include <cstdio>

namespace auv::bridge {
namespace {

std::string seconds_text(std::int64_t ns) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f s", static_cast<double>(ns) * 1e-9);
  return buf;
}

}  // namespace

std::optional<std::string> request_refusal(int request_vehicle, std::int64_t stamp_ns, int our_vehicle,
                                           std::int64_t wall_now_ns) {
  if (request_vehicle != our_vehicle)
    return "for vehicle " + std::to_string(request_vehicle) + ", not " + std::to_string(our_vehicle);
  const double age_s = static_cast<double>(wall_now_ns - stamp_ns) * 1e-9;
  if (!(std::abs(age_s) <= kRequestMaxAgeS)) {
    // A request from another computer is judged by two clocks: say so, since a skew looks the same.
    char buf[192];
    std::snprintf(buf, sizeof buf,
                  "%s by %.3f s (at most %.0f s; from another computer, check that the clocks agree: chrony or PTP)",
                  age_s > 0 ? "too old" : "stamped ahead", std::abs(age_s), kRequestMaxAgeS);
    return std::string(buf);
  }
  return std::nullopt;
}

Lifecycle::Lifecycle(const Calibration& calibration, double command_timeout_s)
    : calibration_(calibration), timeout_ns_(static_cast<std::int64_t>(std::llround(command_timeout_s * 1e9))) {
  for (std::size_t i = 0; i < kThrusters; ++i) neutral_[i] = calibration_.thrusters[i].neutral_us;
  out_.pwm_us = neutral_;
}

std::optional<Transition> Lifecycle::go(LifecycleState to, std::string reason) {
  if (to == state_) return std::nullopt;
  Transition t{state_, to, std::move(reason)};
  if (to == LifecycleState::kFailsafe && state_ == LifecycleState::kRunning) ++counters_.failsafe_trips;
  state_ = to;
  return t;
}

std::optional<Transition> Lifecycle::configure(std::int64_t) {
  if (state_ != LifecycleState::kUnconfigured) return std::nullopt;
  send_neutral(false);
  return go(LifecycleState::kDisarmed, "configured: device open, outputs neutral");
}

std::optional<Transition> Lifecycle::arm(std::int64_t now_ns, const std::string& who, std::string* why) {
  if (state_ == LifecycleState::kUnconfigured) {
    if (why) *why = "not configured (no device open)";
    return std::nullopt;
  }
  if (state_ != LifecycleState::kDisarmed) {
    if (why) *why = std::string("already ") + to_string(state_);
    return std::nullopt;
  }
  armed_ns_ = now_ns;
  ++counters_.arms;
  return go(LifecycleState::kArmed, "arm requested by " + who + ": neutral until fresh commands and a live device");
}

std::optional<Transition> Lifecycle::disarm(std::int64_t, const std::string& who) {
  if (state_ == LifecycleState::kUnconfigured || state_ == LifecycleState::kDisarmed) return std::nullopt;
  armed_ns_.reset();
  ++counters_.disarms;
  send_neutral(false);
  return go(LifecycleState::kDisarmed, "disarm requested by " + who + ": outputs neutral");
}

bool Lifecycle::command(const Vec8& thrust_n, std::int64_t now_ns) {
  if (!thrust_n.allFinite()) {
    ++counters_.commands_nonfinite;
    return false;
  }
  last_command_ = thrust_n;
  last_command_ns_ = now_ns;
  ++counters_.commands_accepted;
  return true;
}

bool Lifecycle::commands_fresh(std::int64_t now_ns) const {
  // Only a command received since the arm request counts: arming never acts on an older one.
  return last_command_ns_ && armed_ns_ && *last_command_ns_ >= *armed_ns_ && now_ns - *last_command_ns_ <= timeout_ns_;
}

void Lifecycle::send_neutral(bool failsafe) {
  out_.pwm_us = neutral_;
  out_.commanded.setZero();
  out_.failsafe = failsafe;
}

std::optional<Transition> Lifecycle::step(std::int64_t now_ns, bool device_alive) {
  const std::optional<std::int64_t> prev_step = last_step_ns_;
  last_step_ns_ = now_ns;
  const bool fresh = commands_fresh(now_ns);
  std::optional<Transition> t;
  switch (state_) {
    case LifecycleState::kArmed:
      if (fresh && device_alive) t = go(LifecycleState::kRunning, "commands fresh and the device alive: running");
      break;
    case LifecycleState::kRunning:
      if (!device_alive || !fresh) {
        std::string why;
        if (!fresh) why = "commands stale (newest " + seconds_text(now_ns - *last_command_ns_) + " old, timeout " +
                          seconds_text(timeout_ns_) + ")";
        if (!device_alive) why += std::string(why.empty() ? "" : " and ") + "device not alive";
        t = go(LifecycleState::kFailsafe, why + ": outputs neutral");
      }
      break;
    case LifecycleState::kFailsafe:
      if (fresh && device_alive) t = go(LifecycleState::kRunning, "commands fresh and the device alive again: running");
      break;
    case LifecycleState::kUnconfigured:
    case LifecycleState::kDisarmed:
      break;
  }
  if (state_ == LifecycleState::kRunning) {
    // The time since the last step was spent running only if the previous step ran too.
    const bool ran_before = !(t && t->from != LifecycleState::kRunning);
    const double dt_s = prev_step ? static_cast<double>(now_ns - *prev_step) * 1e-9 : 0.0;
    if (ran_before && prev_step) counters_.running_ns += now_ns - *prev_step;
    for (std::size_t i = 0; i < kThrusters; ++i) {
      const ThrusterCalibration& c = calibration_.thrusters[i];
      const double target = thrust_to_pwm(c, last_command_[static_cast<Eigen::Index>(i)]);
      out_.pwm_us[i] = slew_step(c, out_.pwm_us[i], target, dt_s);
    }
    out_.commanded = last_command_;
    out_.failsafe = false;
  } else {
    send_neutral(state_ == LifecycleState::kFailsafe);
  }
  return t;
}

}  // namespace auv::bridge
