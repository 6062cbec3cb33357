#include "realtime_schedule.hpp"

#include <algorithm>

namespace auv::plant {

RealtimeSchedule::RealtimeSchedule(std::int64_t t0_ns, std::int64_t step_ns, long last_step, long state_div,
                                   std::int64_t timeout_ns)
    : t0_ns_(t0_ns), step_ns_(step_ns), last_step_(last_step), state_div_(state_div), timeout_ns_(timeout_ns) {}

ScheduleWait RealtimeSchedule::next_wait() const {
  // The next state period; the last step always runs.
  long due = std::min(last_step_, (next_ + state_div_ - 1) / state_div_ * state_div_);
  if (command_rx_ns_ >= 0 && !failsafe_) {
    // The first step whose instant is more than the timeout after the command: the failsafe engages there.
    const long expiry = static_cast<long>((command_rx_ns_ + timeout_ns_ - t0_ns_) / step_ns_) + 1;
    due = std::min(due, std::max(next_, expiry));
  }
  // A fresh command while the failsafe holds clears it at the next step, and the change is published at once.
  if (command_rx_ns_ >= 0 && failsafe_ && instant(next_) - command_rx_ns_ <= timeout_ns_) due = next_;
  return {instant(due), due == next_};
}

std::optional<ScheduledStep> RealtimeSchedule::take_step(std::int64_t now_ns, bool inclusive) {
  if (done()) return std::nullopt;
  const std::int64_t at = instant(next_);
  if (inclusive ? at > now_ns : at >= now_ns) return std::nullopt;
  ScheduledStep s;
  s.n = next_;
  s.instant_ns = at;
  // A command older than the timeout (or none yet) never reaches the thrusters.
  s.failsafe = command_rx_ns_ < 0 || at - command_rx_ns_ > timeout_ns_;
  if (command_rx_ns_ >= 0) s.command_age_ns = std::max<std::int64_t>(0, at - command_rx_ns_);
  s.failsafe_changed = s.failsafe != failsafe_;
  s.tripped = s.failsafe_changed && s.failsafe && command_rx_ns_ >= 0;
  s.publishes_state = next_ % state_div_ == 0;
  s.late = s.publishes_state && now_ns - at > step_ns_;
  failsafe_ = s.failsafe;
  ++next_;
  return s;
}

}  // namespace auv::plant
