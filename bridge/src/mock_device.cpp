#include "auv/bridge/mock_device.hpp"

#include <cmath>
#include <cstdio>

namespace auv::bridge {

MockDevice::MockDevice(const MockDeviceConfig& config, const std::array<double, kThrusters>& neutral_us)
    : config_(config), neutral_(neutral_us) {}

bool MockDevice::silent(std::int64_t now_ns) const {
  if (forced_silent_) return true;
  if (!config_.silent_after_s || !first_active_ns_) return false;
  const auto from = *first_active_ns_ + static_cast<std::int64_t>(std::llround(*config_.silent_after_s * 1e9));
  if (now_ns < from) return false;
  return config_.silent_for_s <= 0.0 || now_ns < from + static_cast<std::int64_t>(std::llround(config_.silent_for_s * 1e9));
}

bool MockDevice::send(const std::array<double, kThrusters>& pwm_us, std::int64_t now_ns) {
  if (!first_active_ns_ && pwm_us != neutral_) first_active_ns_ = now_ns;
  ++counters_.frames_sent;
  if (silent(now_ns)) return true;  // written; nobody answers
  // The "device" answers at once with what it was sent, like a mock hardware interface.
  for (std::size_t i = 0; i < kThrusters; ++i) {
    feedback_.thrusters[i].output_us = pwm_us[i];
    feedback_.thrusters[i].alive = true;
  }
  feedback_.last_heard_ns = now_ns;
  ++counters_.frames_received;
  return true;
}

void MockDevice::poll(std::int64_t, std::int64_t) {}

bool MockDevice::alive(std::int64_t now_ns) const { return !silent(now_ns); }

std::string MockDevice::describe() const {
  if (!config_.silent_after_s) return "mock (echoes what it is sent)";
  char buf[128];
  std::snprintf(buf, sizeof buf, "mock (echoes what it is sent; silent %.3g s after the first non-neutral send%s)",
                *config_.silent_after_s, config_.silent_for_s > 0 ? "" : ", for ever");
  std::string s = buf;
  if (config_.silent_for_s > 0) {
    std::snprintf(buf, sizeof buf, " for %.3g s", config_.silent_for_s);
    s.insert(s.size() - 1, buf);
  }
  return s;
}

}  // namespace auv::bridge
