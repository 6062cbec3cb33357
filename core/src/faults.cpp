#include "auv/core/faults.hpp"

#include <algorithm>
#include <cmath>

#include "auv/core/thrusters.hpp"

namespace auv {
namespace {

/// Fraction (0..1) of the transition completed at time t.
double ramp_fraction(const FaultEvent& e, double t) {
  if (e.ramp_s <= 0.0) return 1.0;
  return std::clamp((t - e.start_s) / e.ramp_s, 0.0, 1.0);
}

void apply_one(const FaultEvent& e, double t, int i, ThrusterFaultState& s) {
  switch (e.kind) {
    case FaultKind::kEffectiveness: {
      const double f = ramp_fraction(e, t);
      s.effectiveness(i) = std::clamp(1.0 + f * (e.value - 1.0), 0.0, 1.0);
      break;
    }
    case FaultKind::kBias:
      s.bias_n(i) = ramp_fraction(e, t) * e.value;
      break;
    case FaultKind::kStuck:
      s.stuck[static_cast<std::size_t>(i)] = true;
      s.stuck_n(i) = e.value;
      break;
    case FaultKind::kDead:
      s.effectiveness(i) = 0.0;
      break;
    case FaultKind::kIntermittent: {
      const double phase = std::fmod(t - e.start_s, e.period_s);
      s.effectiveness(i) = phase < 0.5 * e.period_s ? std::clamp(e.value, 0.0, 1.0) : 1.0;
      break;
    }
  }
}

}  // namespace

bool fault_event_is_valid(const FaultEvent& e, const char** reason) {
  auto fail = [&](const char* why) {
    if (reason) *reason = why;
    return false;
  };
  if (e.thruster < kAllThrusters || e.thruster > kThrusters) return fail("thruster id must be 0 (all) or 1..8");
  if (!std::isfinite(e.value) || !std::isfinite(e.start_s) || !std::isfinite(e.ramp_s) ||
      !std::isfinite(e.duration_s) || !std::isfinite(e.period_s))
    return fail("every number must be finite");
  if (e.start_s < 0.0) return fail("start must be >= 0 s");
  if (e.ramp_s < 0.0) return fail("ramp must be >= 0 s");
  if (e.duration_s < 0.0) return fail("duration must be >= 0 s (0 = permanent)");
  if ((e.kind == FaultKind::kEffectiveness || e.kind == FaultKind::kIntermittent) &&
      (e.value < 0.0 || e.value > 1.0))
    return fail("effectiveness must be within [0, 1]");
  if (e.kind == FaultKind::kIntermittent && e.period_s <= 0.0) return fail("intermittent period must be > 0 s");
  if ((e.kind == FaultKind::kBias || e.kind == FaultKind::kStuck) && std::abs(e.value) > 1e4)
    return fail("thrust value is out of range (|value| > 1e4 N)");
  return true;
}

bool FaultSchedule::add(const FaultEvent& event) {
  if (count_ >= kMaxFaultEvents || !fault_event_is_valid(event)) return false;
  // Insertion keeps start order (stable for equal starts), so evaluation is one pass.
  int pos = count_;
  while (pos > 0 && events_[static_cast<std::size_t>(pos - 1)].start_s > event.start_s) {
    events_[static_cast<std::size_t>(pos)] = events_[static_cast<std::size_t>(pos - 1)];
    --pos;
  }
  events_[static_cast<std::size_t>(pos)] = event;
  ++count_;
  return true;
}

ThrusterFaultState FaultSchedule::evaluate(double t) const {
  ThrusterFaultState s;
  for (int k = 0; k < count_; ++k) {
    const FaultEvent& e = events_[static_cast<std::size_t>(k)];
    if (t < e.start_s) break;  // sorted by start
    if (e.duration_s > 0.0 && t >= e.start_s + e.duration_s) continue;
    if (e.thruster == kAllThrusters) {
      for (int i = 0; i < kThrusters; ++i) apply_one(e, t, i, s);
    } else {
      apply_one(e, t, e.thruster - 1, s);
    }
  }
  return s;
}

double FaultSchedule::first_onset_s() const { return count_ > 0 ? events_[0].start_s : -1.0; }

Vec8 applied_thrust(const ThrusterFaultState& f, const Vec8& command, double umax) {
  const Vec8 sat = saturate(command, umax);
  Vec8 out;
  for (int i = 0; i < kThrusters; ++i)
    out(i) = f.stuck[static_cast<std::size_t>(i)] ? f.stuck_n(i) : f.effectiveness(i) * (sat(i) + f.bias_n(i));
  return out;
}

}  // namespace auv
