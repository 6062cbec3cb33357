#include "control_loop.hpp"

#include <algorithm>
#include <cmath>

#include "auv/core/reference.hpp"
#include "auv/core/scenario.hpp"

namespace auv::controller {

ControlLoop::ControlLoop(const io::RunConfig& config, TimingMode mode)
    : mode_(mode),
      reference_(config.scenario.reference),
      dt_(1.0 / config.scenario.controller_rate_hz),
      period_ns_(static_cast<std::int64_t>(std::llround(1e9 / config.scenario.controller_rate_hz))),
      state_max_age_s_(config.stack.state_max_age_s),
      clock_skew_tolerance_ns_(static_cast<std::int64_t>(std::llround(config.stack.clock_skew_tolerance_s * 1e9))),
      missing_state_periods_(config.stack.missing_state_periods),
      source_id_(static_cast<std::uint32_t>(config.stack.state_source_id)),
      law_(nominal_model(config.scenario), thruster_matrix(config.scenario), controller_params(config.scenario)),
      figures_(period_ns_) {
  law_.allocator().set_strategy(config.scenario.allocation);
}

std::int64_t ControlLoop::start(std::int64_t now_monotonic_ns) {
  watchdog_anchor_ns_ = now_monotonic_ns;
  next_tick_ns_ = now_monotonic_ns + period_ns_;
  return next_tick_ns_;
}

std::int64_t ControlLoop::finish(std::int64_t step_start_ns, std::int64_t now_monotonic_ns) {
  if (now_monotonic_ns - step_start_ns > period_ns_) ++counters_.overruns;
  return next_tick_ns_;
}

ControlLoop::WriterSeq& ControlLoop::writer_slot(std::uint64_t writer) {
  WriterSeq* oldest = &writers_[0];
  for (auto& w : writers_) {
    if (w.last_use != 0 && w.writer == writer) return w;
    if (w.last_use < oldest->last_use) oldest = &w;
  }
  // A writer not seen before (a restarted plant or bridge is a new writer): its seq starts anew.
  *oldest = WriterSeq{writer, 0, 0};
  return *oldest;
}

LoopResult ControlLoop::step(const Instant& now, const std::optional<StateInput>& state) {
  LoopResult r;
  if (state) {
    WriterSeq& slot = writer_slot(state->writer);
    r.writer_last_seq = slot.last_seq;
    if (mode_ == TimingMode::kRealtime && state->source_id == source_id_) r.state_age_s = judge_age(now, *state, r);
    const bool other_writer_alive =
        active_writer_ && *active_writer_ != state->writer &&
        now.monotonic_ns - active_last_ns_ < static_cast<std::int64_t>(missing_state_periods_) * period_ns_;
    if (state->source_id != source_id_) {
      // A second navigation source (a replay left running, a misconfigured DVL/INS) never steers.
      r.verdict = StateVerdict::kWrongSource;
      ++counters_.source_rejected;
    } else if (other_writer_alive) {
      // Two writers of the same source at once (two plants, a plant and a bridge's navigation):
      // the one in use keeps control; a restarted writer takes over once the old one is silent.
      r.verdict = StateVerdict::kSecondWriter;
      ++counters_.source_rejected;
    } else if (slot.last_seq != 0 && state->seq <= slot.last_seq) {
      r.verdict = StateVerdict::kOutOfOrder;
      ++counters_.stale_rejected;
    } else if (mode_ == TimingMode::kRealtime && r.state_age_s > state_max_age_s_) {
      // Lockstep runs on simulated time: there a wall-clock age means nothing.
      r.verdict = StateVerdict::kStale;
      ++counters_.stale_rejected;
    } else {
      r.verdict = StateVerdict::kFresh;
      run_law(now, *state, slot, r);
      return r;
    }
  }
  // Lockstep answers states only.
  if (mode_ == TimingMode::kLockstep) return r;
  // Realtime: the watchdog acts on its ticks only (a refused state between them changes nothing).
  if (now.monotonic_ns < next_tick_ns_) return r;
  // The next tick: the first grid point after now, on the grid from the last fresh state.
  next_tick_ns_ = now.monotonic_ns + period_ns_ - (now.monotonic_ns - watchdog_anchor_ns_) % period_ns_;
  // Before the first state there is nothing to command and nothing is lost ("no value yet" is
  // not "lost").
  if (!last_state_t_) return r;
  if (now.monotonic_ns - watchdog_anchor_ns_ < static_cast<std::int64_t>(missing_state_periods_) * period_ns_)
    return r;
  // No fresh state for too long: whatever the law would say is a guess. Stop pushing.
  if (!counters_.failsafe) last_period_start_ns_.reset();  // the silence is no loop period
  r.action = LoopAction::kFailsafe;
  r.failsafe_started = !counters_.failsafe;
  counters_.failsafe = true;
  r.state_seq = last_used_seq_;
  r.sim_time = *last_state_t_;
  r.output.status = ControlStatus::kNoFreshState;  // zero thrust; the status carries the reason
  r.output.beta_hat = law_.beta_hat();
  return r;
}

double ControlLoop::judge_age(const Instant& now, const StateInput& s, LoopResult& r) {
  if (clock_writer_ != s.writer) {
    // Another writer may be another computer with another clock: start the estimate afresh.
    clock_.reset();
    clock_writer_ = s.writer;
  }
  const std::int64_t delay_ns = now.wall_ns - s.stamp_ns;
  clock_.add(delay_ns);
  const std::optional<std::int64_t> offset = clock_.offset_ns();
  const bool skew = offset && std::llabs(*offset) > clock_skew_tolerance_ns_;
  r.clock_skew_started = skew && !counters_.clock_skew;
  r.clock_skew_cleared = !skew && counters_.clock_skew;
  counters_.clock_skew = skew;
  counters_.state_clock_offset_s = offset ? std::optional<double>(static_cast<double>(*offset) * 1e-9) : std::nullopt;
  return static_cast<double>(skew ? delay_ns + *offset : delay_ns) * 1e-9;
}

void ControlLoop::run_law(const Instant& now, const StateInput& s, WriterSeq& slot, LoopResult& r) {
  if (last_period_start_ns_) {
    periods_.add(now.monotonic_ns - *last_period_start_ns_);
    figures_.add_period(now.monotonic_ns - *last_period_start_ns_);
  }
  last_period_start_ns_ = now.monotonic_ns;
  figures_.add_state_used(s.writer, s.seq);
  if (mode_ == TimingMode::kRealtime) {
    // The watchdog restarts from this state; the token bucket spends one period.
    watchdog_anchor_ns_ = now.monotonic_ns;
    next_tick_ns_ = now.monotonic_ns + period_ns_;
    tat_ns_ = std::max(tat_ns_, now.monotonic_ns) + period_ns_;
  }
  const ReferenceSample ref = sample_reference(reference_, s.state.t);
  // Lockstep: the nominal period, exactly as offline (bit-identical runs). Realtime: the simulated
  // time between the states actually used, so a scheduling stall does not mis-integrate the
  // integrals and the adaptation (bounded, so one outlier cannot kick them).
  double dt = dt_;
  if (mode_ == TimingMode::kRealtime && last_state_t_) dt = std::clamp(s.state.t - *last_state_t_, 0.2 * dt_, 5.0 * dt_);
  last_state_t_ = s.state.t;
  r.output = law_.step(dt, s.state, ref);
  ++counters_.steps;
  slot.last_seq = s.seq;
  slot.last_use = counters_.steps;
  last_used_seq_ = s.seq;
  active_writer_ = s.writer;
  active_last_ns_ = now.monotonic_ns;
  r.failsafe_cleared = counters_.failsafe;
  counters_.failsafe = false;
  r.action = LoopAction::kCommand;
  r.state_seq = s.seq;
  r.sim_time = s.state.t;
}

}  // namespace auv::controller
