#pragma once
/// The ControlLoop's figures in the form ControllerStatus carries them: the one place that maps them.
#include <cstdint>

#include "auv/dds/conversion.hpp"
#include "control_loop.hpp"

namespace auv::controller {

/// Timing and counters of `loop` for ControllerStatus; compute_time_ns is the last law step's
/// (the node measures it). Period statistics are published in both modes.
inline dds::ControllerTiming controller_timing(const ControlLoop& loop, std::int64_t compute_time_ns) {
  const LoopCounters& c = loop.counters();
  dds::ControllerTiming t;
  t.compute_time_ns = compute_time_ns;
  t.period_mean_ns = loop.periods().mean_ns();
  t.period_max_ns = loop.periods().max_ns();
  t.period_jitter_ns = loop.periods().jitter_ns();
  t.deadline_misses = c.dds_deadline_misses;  // DDS's requested-deadline-missed total
  t.loop_overruns = c.overruns;               // periods the loop itself overran: never mixed in
  t.stale_rejected = c.stale_rejected;
  t.source_rejected = c.source_rejected;
  t.nonfinite_rejected = c.invalid_rejected;
  t.zero_thrust_failsafe = c.failsafe;
  t.state_clock_offset_s = c.state_clock_offset_s;
  t.clock_skew = c.clock_skew;
  return t;
}

}  // namespace auv::controller
