// RealtimeSchedule on a fake clock: no DDS, no process, no sleep. A driver plays the node's loop
// (wait, run the passed steps, take the commands, run the steps due) against a list of command
// arrival instants, and each case compares what every step applied with a perfect 1 kHz loop.
#include <algorithm>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include <catch2/catch.hpp>

#include "realtime_schedule.hpp"

namespace auv::plant {
namespace {

constexpr std::int64_t kUs = 1'000;
constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kT0 = 7'000 * kMs;  // the monotonic clock at the start
constexpr std::int64_t kStep = kMs;        // the default 1 kHz plant
constexpr std::int64_t kTimeout = 100 * kMs;

/// What the driven loop did.
struct Run {
  std::vector<ScheduledStep> steps;  ///< every step run, in the order run
  std::vector<int> applied;          ///< per step: the index of the command applied; -1 for zero thrust
  std::vector<std::int64_t> wakes;   ///< every wake-up's instant
  long clock_only_waits = 0;         ///< waits that a command's arrival could not end
};

/// Plays the node's loop. `arrivals`: when each command reaches the reader (sorted); `stall(t)`:
/// how late the process wakes when it asked to wake at t (a VM's stall).
Run drive(RealtimeSchedule& s, const std::vector<std::int64_t>& arrivals,
          const std::function<std::int64_t(std::int64_t)>& stall = [](std::int64_t) { return 0; }) {
  Run r;
  std::size_t taken = 0;
  int current = -1;
  std::int64_t now = kT0;
  while (!s.done()) {
    const ScheduleWait w = s.next_wait();
    std::int64_t wake = w.until_ns;
    if (w.clock_only)
      ++r.clock_only_waits;
    else if (taken < arrivals.size())
      wake = std::min(wake, arrivals[taken]);  // the waitset returns at once for a command already waiting
    wake = std::max(now, wake);
    now = wake + stall(wake);
    r.wakes.push_back(now);
    const auto run = [&](const ScheduledStep& st) {
      r.steps.push_back(st);
      r.applied.push_back(st.failsafe ? -1 : current);
    };
    if (!w.clock_only)
      while (const auto st = s.take_step(now, false)) run(*st);
    bool any = false;
    for (; taken < arrivals.size() && arrivals[taken] <= now; ++taken, any = true) current = static_cast<int>(taken);
    if (any) s.command_arrived(now);
    while (const auto st = s.take_step(now, true)) run(*st);
    REQUIRE(r.wakes.size() < 1'000'000);  // a schedule that never advances fails here, not by hanging
  }
  return r;
}

/// What a 1 kHz loop with a perfect timer applies at step n: the newest command that arrived by the
/// step's instant, unless none has or it is older than the timeout.
int ideal_command(const std::vector<std::int64_t>& arrivals, std::int64_t instant) {
  const auto it = std::upper_bound(arrivals.begin(), arrivals.end(), instant);
  if (it == arrivals.begin()) return -1;
  const auto i = static_cast<int>(it - arrivals.begin()) - 1;
  return instant - arrivals[static_cast<std::size_t>(i)] > kTimeout ? -1 : i;
}

/// Every step 0..last ran once, in order.
void check_every_step_once(const Run& r, long last) {
  REQUIRE(r.steps.size() == static_cast<std::size_t>(last + 1));
  for (long n = 0; n <= last; ++n) REQUIRE(r.steps[static_cast<std::size_t>(n)].n == n);
}

}  // namespace

TEST_CASE("a 100 Hz controller costs two wake-ups per state period and every step applies what a 1 kHz loop would",
          "[realtime_schedule]") {
  const long last = 10'000;  // 10 s
  RealtimeSchedule s(kT0, kStep, last, 10, kTimeout);
  // The controller answers each state 0.4–1.3 ms after it (a spread that crosses step instants).
  std::vector<std::int64_t> arrivals;
  for (long k = 0; k * 10 <= last; ++k) arrivals.push_back(kT0 + k * 10 * kStep + 400 * kUs + (k % 10) * 100 * kUs);
  const Run r = drive(s, arrivals);
  check_every_step_once(r, last);
  for (std::size_t n = 0; n < r.steps.size(); ++n) {
    INFO("step " << n);
    REQUIRE(r.applied[n] == ideal_command(arrivals, r.steps[n].instant_ns));
    REQUIRE(r.steps[n].publishes_state == (n % 10 == 0));
    REQUIRE_FALSE(r.steps[n].late);
  }
  // A state and a command per period: 2 002 wake-ups, not the 10 001 of a loop that wakes at every step.
  CHECK(r.wakes.size() <= 2 * arrivals.size() + 2);
  CHECK(r.wakes.size() >= arrivals.size());
  CHECK(std::none_of(r.steps.begin(), r.steps.end(), [](const ScheduledStep& st) { return st.tripped; }));
  // The command's age at each step is the time since it was taken.
  CHECK(r.steps[15].command_age_ns == r.steps[15].instant_ns - arrivals[1]);
  CHECK_FALSE(r.steps[0].command_age_ns.has_value());
}

TEST_CASE("with a state at every step the plant waits on the clock alone and wakes once a step",
          "[realtime_schedule]") {
  // A 1 kHz controller answering each state 0.3 ms later: were a command's arrival to end the wait, the
  // plant would wake twice a step (it did: 0.941 of the states answered in one rt_loop run).
  const long last = 2'000;
  RealtimeSchedule s(kT0, kStep, last, 1, kTimeout);
  std::vector<std::int64_t> arrivals;
  for (long n = 0; n <= last; ++n) arrivals.push_back(kT0 + n * kStep + 300 * kUs);
  const Run r = drive(s, arrivals);
  check_every_step_once(r, last);
  CHECK(r.wakes.size() == static_cast<std::size_t>(last + 1));
  CHECK(r.clock_only_waits == last + 1);
  for (std::size_t n = 0; n < r.steps.size(); ++n) {
    INFO("step " << n);
    // The answer to state n applies from step n + 1, as in the 1 kHz loop.
    REQUIRE(r.applied[n] == ideal_command(arrivals, r.steps[n].instant_ns));
    REQUIRE(r.wakes[n] == r.steps[n].instant_ns);
  }
}

TEST_CASE("the failsafe engages at the first step past the timeout and clears at the step after a fresh command",
          "[realtime_schedule]") {
  const long last = 2'000;
  RealtimeSchedule s(kT0, kStep, last, 10, kTimeout);
  // Commands every period until 0.5 s, the last at 490.37 ms; then none until 1 200.3 ms.
  std::vector<std::int64_t> arrivals;
  for (long k = 0; k < 50; ++k) arrivals.push_back(kT0 + k * 10 * kMs + 370 * kUs);
  const std::int64_t last_before_gap = arrivals.back();
  for (long k = 120; k * 10 <= last; ++k) arrivals.push_back(kT0 + k * 10 * kMs + 300 * kUs);
  const Run r = drive(s, arrivals);
  check_every_step_once(r, last);
  std::vector<long> trips, clears;
  for (const ScheduledStep& st : r.steps) {
    if (st.tripped) trips.push_back(st.n);
    if (st.failsafe_changed && !st.failsafe) clears.push_back(st.n);
  }
  // 490.37 ms + 100 ms: step 591 is the first more than the timeout after it (at 591 ms, not at the
  // state period at 600 ms), and the plant is awake at that instant to publish the change.
  const long expiry = (last_before_gap + kTimeout - kT0) / kStep + 1;
  REQUIRE(expiry == 591);
  CHECK(trips == std::vector<long>{expiry});
  CHECK(std::count(r.wakes.begin(), r.wakes.end(), kT0 + expiry * kStep) == 1);
  // The first command at all clears at step 1; after the gap the command at 1 200.3 ms clears at step 1 201.
  CHECK(clears == std::vector<long>{1, 1201});
  for (std::size_t n = 0; n < r.steps.size(); ++n) {
    INFO("step " << n);
    REQUIRE(r.applied[n] == ideal_command(arrivals, r.steps[n].instant_ns));
    REQUIRE(r.steps[n].failsafe == (n == 0 || (n >= 591 && n <= 1200)));
  }
}

TEST_CASE("a late wake-up runs the passed steps in order and counts the states it published late",
          "[realtime_schedule]") {
  const long last = 300;
  RealtimeSchedule s(kT0, kStep, last, 10, kTimeout);
  std::vector<std::int64_t> arrivals;
  for (long k = 0; k * 10 <= last; ++k) arrivals.push_back(kT0 + k * 10 * kMs + 500 * kUs);
  // The VM stalls the process 35 ms when it asks to wake for the state at 100 ms.
  const Run r = drive(s, arrivals, [](std::int64_t t) { return t == kT0 + 100 * kMs ? 35 * kMs : 0; });
  check_every_step_once(r, last);
  std::vector<long> late;
  for (const ScheduledStep& st : r.steps)
    if (st.late) late.push_back(st.n);
  // Woken at 135 ms: the states of 100, 110, 120 and 130 ms go out 35, 25, 15 and 5 ms late.
  CHECK(late == std::vector<long>{100, 110, 120, 130});
  // The commands of 100.5–130.5 ms were taken only at 135 ms: steps 91–134 kept the one of 90.5 ms, and the
  // newest applies from step 135.
  for (long n = 91; n <= 134; ++n) REQUIRE(r.applied[static_cast<std::size_t>(n)] == 9);
  CHECK(r.applied[135] == 13);
  // The command's age is judged at each step's own instant, not at the late wake-up.
  CHECK(r.steps[120].command_age_ns == (120 - 90) * kMs - 500 * kUs);
}

TEST_CASE("the last step runs even when it is not a state period", "[realtime_schedule]") {
  RealtimeSchedule s(kT0, kStep, 25, 10, kTimeout);
  const Run r = drive(s, {});
  check_every_step_once(r, 25);
  CHECK(s.done());
  CHECK(r.wakes.back() == kT0 + 25 * kStep);
  // No command ever: zero thrust throughout, and no trip (there was nothing to go stale).
  CHECK(std::all_of(r.applied.begin(), r.applied.end(), [](int a) { return a == -1; }));
  CHECK(std::none_of(r.steps.begin(), r.steps.end(), [](const ScheduledStep& st) { return st.tripped; }));
  CHECK_FALSE(s.take_step(kT0 + 100 * kStep, true).has_value());
}

}  // namespace auv::plant
