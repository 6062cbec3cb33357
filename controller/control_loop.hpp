#pragma once
/// The controller's loop without any I/O: pacing, the stale/out-of-order/missing-state watchdog,
/// the zero-thrust failsafe and the period statistics around the core's APISM-FTC. Time comes in
/// as an argument (the node reads the real clocks, tests pass a fake one); nothing here allocates
/// or throws in a step.
#include <array>
#include <cstdint>
#include <optional>

#include "auv/core/clock_offset.hpp"
#include "auv/core/controller.hpp"
#include "auv/io/config.hpp"
#include "auv/node/runtime.hpp"
#include "timing_figures.hpp"

namespace auv::controller {

/// How the loop is paced.
enum class TimingMode {
  /// Each state's arrival triggers a step (at most the configured rate: see ready_at()); a
  /// watchdog timed from the last fresh state (deadline()) steps without one.
  kRealtime,
  kLockstep,  ///< exactly one command per state sample, for deterministic runs
};

/// A moment, read from both clocks at once.
struct Instant {
  std::int64_t monotonic_ns = 0;  ///< CLOCK_MONOTONIC (pacing, periods)
  std::int64_t wall_ns = 0;       ///< CLOCK_REALTIME (the age of a state stamped by another process)
};

/// A valid state sample of this vehicle, as the loop needs it.
struct StateInput {
  std::uint64_t writer = 0;    ///< the writer that sent it (DDS publication handle); seqs are per writer
  std::uint64_t seq = 0;       ///< the writer's sample counter (starts at 1 when the writer starts)
  std::uint32_t source_id = 0; ///< the navigation source it names (VehicleState.source_id)
  std::int64_t stamp_ns = 0;   ///< wall clock at publication (ns)
  VehicleState state;          ///< η, ν, t (simulated s)
};

/// What the loop made of the state it was offered at a step.
enum class StateVerdict {
  kFresh,       ///< new, recent, in order: the law ran on it
  kNone,        ///< nothing was offered
  kStale,       ///< older than stack.state_max_age_s (realtime only)
  kOutOfOrder,  ///< not newer than the last one used from the same writer
  kWrongSource, ///< from a navigation source other than stack.state_source_id
  kSecondWriter,///< from another writer while the one in use is alive (two plants, a plant and a bridge)
};

/// What a step asks the node to publish.
enum class LoopAction {
  kNone,      ///< nothing: no state yet ("no value yet"), lockstep waiting, or within the missing-state grace
  kCommand,   ///< the law's command (output)
  kFailsafe,  ///< zero thrust, status kNoFreshState: no fresh state for stack.missing_state_periods periods
};

/// One step's result.
struct LoopResult {
  LoopAction action = LoopAction::kNone;      ///< what to publish
  StateVerdict verdict = StateVerdict::kNone; ///< what happened to the offered state
  bool failsafe_started = false;              ///< this step engaged the failsafe (it was off)
  bool failsafe_cleared = false;              ///< this step's fresh state ended the failsafe
  double state_age_s = 0.0;                   ///< age judged for the offered state (s), for the log
  bool clock_skew_started = false;            ///< this step found the state writer's clock off ours
  bool clock_skew_cleared = false;            ///< this step found it back within the tolerance
  std::uint64_t writer_last_seq = 0;          ///< last seq used from the offered state's writer (0: none)
  std::uint64_t state_seq = 0;                ///< the state the command answers (failsafe: the last used)
  double sim_time = 0.0;                      ///< simulated time of that state (s)
  ControlOutput output;                       ///< kCommand: the law's; kFailsafe: zero thrust; else unset
};

/// The loop's counters. Overruns and DDS deadline misses are kept apart, never one over the other.
struct LoopCounters {
  std::uint64_t steps = 0;                ///< law steps run
  std::uint64_t stale_rejected = 0;       ///< states refused as too old or out of order
  std::uint64_t source_rejected = 0;      ///< states refused as another source's or a second live writer's
  std::uint64_t invalid_rejected = 0;     ///< samples the node's validation refused (count_invalid)
  std::uint64_t overruns = 0;             ///< realtime steps whose work lasted longer than a period
  std::uint64_t dds_deadline_misses = 0;  ///< the state reader's requested-deadline misses of this vehicle's instance (DDS)
  bool failsafe = false;                  ///< commanding zero thrust now
  /// Realtime: how far the state writer's clock runs ahead of ours, less the least latency (s);
  /// empty until enough states came from the writer in use.
  std::optional<double> state_clock_offset_s;
  bool clock_skew = false;                ///< |state_clock_offset_s| > stack.clock_skew_tolerance_s
};

/// The control loop. Realtime: start(); then wait for a state until deadline(); on one, wait
/// until ready_at(), take the newest and step(); without one by deadline(), step() with none; after
/// each step's work, finish(). Lockstep: step() on each state sample.
class ControlLoop {
 public:
  /// Writers whose last sequence is remembered; a new one replaces the least recently used.
  static constexpr std::size_t kMaxWriters = 8;

  /// Law, reference, watchdog limits (config.stack) and control period from the configuration.
  ControlLoop(const io::RunConfig& config, TimingMode mode);

  /// Realtime: anchors the watchdog at now; returns deadline().
  std::int64_t start(std::int64_t now_monotonic_ns);
  /// Realtime: when to step without a state (monotonic ns): the watchdog's next tick, on the period
  /// grid from the last fresh state (from start() before the first). The failsafe engages at the
  /// tick stack.missing_state_periods periods after the last fresh state.
  std::int64_t deadline() const { return next_tick_ns_; }
  /// Realtime: the earliest a law step may run (monotonic ns): the configured rate as a token
  /// bucket (GCRA) half a period deep, so a burst of states never runs the law more than once per
  /// period on average nor two steps closer than half a period, while a state late by up to half
  /// a period is answered at once and the next on-time one still is.
  std::int64_t ready_at() const { return tat_ns_ - period_ns_ / 2; }
  /// Realtime: after a step's work that began at step_start: work longer than a period is an
  /// overrun (counted). Returns deadline().
  std::int64_t finish(std::int64_t step_start_ns, std::int64_t now_monotonic_ns);

  /// One step at now with the newest valid state taken since the last step (if any). Realtime
  /// without a fresh state: the watchdog, when deadline() is due (else nothing).
  LoopResult step(const Instant& now, const std::optional<StateInput>& state);
  /// A command was published answering a state `delay_ns` after its publication, from a law step
  /// of `compute_ns`: the timing figures.
  void record_answer(std::int64_t delay_ns, std::int64_t compute_ns) {
    figures_.add_answer(delay_ns);
    figures_.add_compute(compute_ns);
  }

  /// Counts a sample the node's validation refused (non-finite…).
  void count_invalid() { ++counters_.invalid_rejected; }
  /// The same counter, for the node's dds::RejectCounter (which counts through a reference).
  std::uint64_t& invalid_counter() { return counters_.invalid_rejected; }
  /// The state reader's DDS requested-deadline-missed total (kept apart from overruns).
  void set_dds_deadline_misses(std::uint64_t total) { counters_.dds_deadline_misses = total; }
  /// Ê for the allocation (active FTC); nullopt for the passive B⁺.
  void set_effectiveness_estimate(const std::optional<Vec8>& e_hat) { law_.set_effectiveness_estimate(e_hat); }

  /// Simulated time of the last state used (s); empty before the first.
  std::optional<double> last_state_time() const { return last_state_t_; }
  /// Counters so far.
  const LoopCounters& counters() const { return counters_; }
  /// Loop periods between law steps (a failsafe interval is not one).
  const node::PeriodStats& periods() const { return periods_; }
  /// The --timing-out figures so far.
  const TimingFigures& figures() const { return figures_; }
  /// The nominal control period (s).
  double period_s() const { return dt_; }

 private:
  struct WriterSeq {
    std::uint64_t writer = 0;
    std::uint64_t last_seq = 0;
    std::uint64_t last_use = 0;  // counters_.steps when last used; 0: nothing used from it yet
  };
  /// The writer's slot; a writer not seen before takes the least recently used one.
  WriterSeq& writer_slot(std::uint64_t writer);
  /// Realtime: the state's age (s). With the clocks in step, our wall clock minus its stamp; with
  /// the writer's clock off ours beyond the tolerance, its delay beyond the least one seen, so a
  /// skew between two computers neither refuses every state nor hides a late one.
  double judge_age(const Instant& now, const StateInput& s, LoopResult& r);
  /// Runs the law on an accepted state and fills r.
  void run_law(const Instant& now, const StateInput& s, WriterSeq& slot, LoopResult& r);

  TimingMode mode_;
  ReferenceParams reference_;
  double dt_;                  // nominal control period (s)
  std::int64_t period_ns_;     // the same, rounded (ns)
  double state_max_age_s_;
  std::int64_t clock_skew_tolerance_ns_;
  // One-way delays of the states from clock_writer_: the window is one to two blocks (1–2 s at
  // 100 Hz), an estimate needs 20 states (0.2 s).
  ClockOffsetEstimator clock_{100, 20};
  std::optional<std::uint64_t> clock_writer_;
  int missing_state_periods_;
  std::uint32_t source_id_;     // the one navigation source accepted
  // The writer in use and when (monotonic) it last gave a fresh state: another writer is refused
  // while this one is alive, and takes over once it has been silent for missing_state_periods.
  std::optional<std::uint64_t> active_writer_;
  std::int64_t active_last_ns_ = 0;
  ApismController law_;
  std::array<WriterSeq, kMaxWriters> writers_{};
  std::optional<double> last_state_t_;
  std::uint64_t last_used_seq_ = 0;
  std::int64_t watchdog_anchor_ns_ = 0;  // the last fresh state's step (start() before the first)
  std::int64_t next_tick_ns_ = 0;        // deadline()
  std::int64_t tat_ns_ = 0;              // the token bucket's theoretical arrival time (GCRA)
  std::optional<std::int64_t> last_period_start_ns_;
  node::PeriodStats periods_;
  TimingFigures figures_;
  LoopCounters counters_;
};

}  // namespace auv::controller
