#pragma once
/// The realtime plant's schedule without any I/O: steps on the wall clock's grid (step n at
/// t0 + n·h), when the process must wake (a state period, the command's expiry, the failsafe
/// clearing) and, for each step, whether the newest command applies or the failsafe holds zero
/// thrust. Time comes in as an argument (the node reads the clock, tests pass a fake one); nothing
/// here allocates or throws.
#include <cstdint>
#include <optional>

namespace auv::plant {

/// How long the plant waits, and on what.
struct ScheduleWait {
  std::int64_t until_ns = 0;  ///< the instant of the next step that needs the process (monotonic ns)
  /// That step is the next one (a state at every step, as a 1 kHz controller takes them, or the
  /// failsafe clearing): wait on the clock alone, as a 1 kHz loop does, and take the commands that
  /// came meanwhile at the step. Otherwise a command's arrival also ends the wait.
  bool clock_only = false;
};

/// One step, decided at its own instant (not at a late wake-up).
struct ScheduledStep {
  long n = 0;                     ///< the step (0 at t0)
  std::int64_t instant_ns = 0;    ///< its instant on the grid (monotonic ns)
  bool failsafe = false;          ///< zero thrust: no command yet, or the newest older than the timeout
  bool failsafe_changed = false;  ///< this step engaged or cleared the failsafe (published at once)
  bool tripped = false;           ///< this step engaged it after commands had arrived (a failsafe trip)
  bool publishes_state = false;   ///< a state period: the state is published before the step
  bool late = false;              ///< a state published more than one step after its instant (an overrun)
  std::optional<std::int64_t> command_age_ns;  ///< the newest command's age at the instant; empty before any
};

/// The schedule. Loop: wait per next_wait(); at wake-up time now, unless the wait was clock_only,
/// run every take_step(now, false) (the steps before now had the commands they had); then hand
/// over the commands that arrived (command_arrived(now)); then run every take_step(now, true).
class RealtimeSchedule {
 public:
  /// Steps 0..last_step at t0_ns + n·step_ns; a state every state_div steps; a command stale after
  /// timeout_ns. Arguments are positive (the configuration validates them).
  RealtimeSchedule(std::int64_t t0_ns, std::int64_t step_ns, long last_step, long state_div, std::int64_t timeout_ns);

  /// True once every step has run.
  bool done() const { return next_ > last_step_; }
  /// The next step to run.
  long next_step() const { return next_; }
  /// Step n's instant (monotonic ns).
  std::int64_t instant(long n) const { return t0_ns_ + n * step_ns_; }
  /// When to wake next, and whether a command's arrival may end the wait.
  ScheduleWait next_wait() const;
  /// A command was taken at now (monotonic ns): it applies from the next step run.
  void command_arrived(std::int64_t now_ns) { command_rx_ns_ = now_ns; }
  /// The next step if its instant has passed at now (inclusive: or is now); empty otherwise. Runs it.
  std::optional<ScheduledStep> take_step(std::int64_t now_ns, bool inclusive);

 private:
  std::int64_t t0_ns_;
  std::int64_t step_ns_;
  long last_step_;
  long state_div_;
  std::int64_t timeout_ns_;
  long next_ = 0;
  std::int64_t command_rx_ns_ = -1;  // when the newest command was taken; -1: none yet
  bool failsafe_ = true;             // the last step's verdict (zero thrust before the first command)
};

}  // namespace auv::plant
