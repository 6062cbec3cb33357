// ControlLoop, rule by rule, on a fake clock: no DDS, no process, no sleep.
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <optional>

#include <catch2/catch.hpp>

#include "auv/core/reference.hpp"
#include "auv/core/scenario.hpp"
#include "control_loop.hpp"
#include "loop_timing.hpp"

#include "../support/allocation_counter.hpp"

namespace auv::controller {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kPeriodNs = 10 * kMs;  // the default 100 Hz

/// Both clocks, advanced by hand.
struct FakeClock {
  Instant now{5'000 * kMs, 1'700'000'000'000 * kMs};
  void advance(std::int64_t ns) {
    now.monotonic_ns += ns;
    now.wall_ns += ns;
  }
};

/// A state from `writer` with `seq` at simulated t, stamped `age_ns` before the clock's wall time.
StateInput state(const FakeClock& clock, std::uint64_t writer, std::uint64_t seq, double t, std::int64_t age_ns = 0) {
  StateInput s;
  s.writer = writer;
  s.seq = seq;
  s.source_id = 1;  // stack.state_source_id's default
  s.stamp_ns = clock.now.wall_ns - age_ns;
  s.state.t = t;
  s.state.eta << 0.1, -0.9, 1.1, 0.0, -0.2, 0.05;  // near the helix's start, not on it
  return s;
}

io::RunConfig config() { return io::RunConfig{}; }  // the paper's defaults: 100 Hz, 0.1 s, 10 periods

}  // namespace

TEST_CASE("before the first state there is no command and no alarm", "[control_loop]") {
  ControlLoop loop(config(), TimingMode::kRealtime);
  FakeClock clock;
  loop.start(clock.now.monotonic_ns);
  for (int i = 0; i < 100; ++i) {  // ten times the missing-state limit
    const LoopResult r = loop.step(clock.now, std::nullopt);
    CHECK(r.action == LoopAction::kNone);
    CHECK(r.verdict == StateVerdict::kNone);
    clock.advance(kPeriodNs);
  }
  CHECK_FALSE(loop.counters().failsafe);
  CHECK(loop.counters().steps == 0);
  CHECK_FALSE(loop.last_state_time().has_value());
}

TEST_CASE("a fresh state is commanded from and answered by its seq", "[control_loop]") {
  ControlLoop loop(config(), TimingMode::kRealtime);
  FakeClock clock;
  const LoopResult r = loop.step(clock.now, state(clock, 7, 1, 0.0, 2 * kMs));
  CHECK(r.verdict == StateVerdict::kFresh);
  CHECK(r.action == LoopAction::kCommand);
  CHECK(r.state_seq == 1);
  CHECK(r.output.status == ControlStatus::kOk);
  CHECK(r.output.u.norm() > 0.0);
  CHECK(r.state_age_s == Approx(0.002));
  CHECK(loop.counters().steps == 1);
  CHECK(loop.last_state_time() == 0.0);
}

TEST_CASE("realtime: state older than stack.state_max_age_s is refused and counted", "[control_loop]") {
  io::RunConfig c = config();
  c.stack.state_max_age_s = 0.05;
  ControlLoop loop(c, TimingMode::kRealtime);
  FakeClock clock;
  LoopResult r = loop.step(clock.now, state(clock, 1, 1, 0.0, 51 * kMs));
  CHECK(r.verdict == StateVerdict::kStale);
  CHECK(r.action == LoopAction::kNone);  // and no state yet: no failsafe either
  CHECK(loop.counters().stale_rejected == 1);
  CHECK(loop.counters().steps == 0);
  clock.advance(kPeriodNs);
  r = loop.step(clock.now, state(clock, 1, 2, 0.01, 49 * kMs));
  CHECK(r.verdict == StateVerdict::kFresh);
  CHECK(r.action == LoopAction::kCommand);
  CHECK(loop.counters().stale_rejected == 1);
  CHECK(controller_timing(loop, 0).stale_rejected == 1);  // and reported
}

TEST_CASE("realtime: a state writer whose clock is 0.5 s behind ours keeps control and raises clock skew",
          "[control_loop][clock_skew]") {
  // Two computers: every state looks 0.5 s old by our clock (stamp from the writer's), plus a
  // 0.3 ms link and up to 9 ms in the reader's queue. Judged by our clock alone, all are stale.
  ControlLoop loop(config(), TimingMode::kRealtime);
  FakeClock clock;
  loop.start(clock.now.monotonic_ns);
  constexpr std::int64_t kSkewNs = 500 * kMs;
  int refused = 0;
  std::optional<int> first_fresh;
  for (int i = 0; i < 200; ++i) {
    const std::int64_t queue_ns = (i * 37 % 10) * kMs / 10 * 9;  // 0..8.1 ms, varying
    const LoopResult r = loop.step(clock.now, state(clock, 3, i + 1, 0.01 * i, kSkewNs + 300'000 + queue_ns));
    if (r.verdict == StateVerdict::kStale) ++refused;
    if (r.verdict == StateVerdict::kFresh && !first_fresh) first_fresh = i;
    if (r.clock_skew_started) CHECK(i == 19);  // declared at the 20th state, once
    clock.advance(kPeriodNs);
  }
  CHECK(refused == 19);  // only while the estimate forms (0.19 s)
  CHECK(first_fresh == 19);
  CHECK(loop.counters().clock_skew);
  REQUIRE(loop.counters().state_clock_offset_s.has_value());
  CHECK(*loop.counters().state_clock_offset_s == Approx(-0.5003).margin(1e-6));
  const dds::ControllerTiming t = controller_timing(loop, 0);  // and published
  CHECK(t.clock_skew);
  CHECK(t.state_clock_offset_s == loop.counters().state_clock_offset_s);

  // A state that is really late (0.2 s beyond the least delay) is still refused.
  LoopResult r = loop.step(clock.now, state(clock, 3, 201, 2.0, kSkewNs + 300'000 + 200 * kMs));
  CHECK(r.verdict == StateVerdict::kStale);
  CHECK(r.state_age_s == Approx(0.2).margin(1e-9));
  clock.advance(kPeriodNs);
  r = loop.step(clock.now, state(clock, 3, 202, 2.01, kSkewNs + 300'000 + 2 * kMs));
  CHECK(r.verdict == StateVerdict::kFresh);
  CHECK(r.state_age_s == Approx(0.002).margin(1e-9));
}

TEST_CASE("realtime: a writer clock ahead of ours is skew too, clocks in step are not", "[control_loop][clock_skew]") {
  for (const std::int64_t skew_ns : {std::int64_t{-500 * kMs}, std::int64_t{15 * kMs}}) {
    ControlLoop loop(config(), TimingMode::kRealtime);
    FakeClock clock;
    loop.start(clock.now.monotonic_ns);
    for (int i = 0; i < 50; ++i) {
      const LoopResult r = loop.step(clock.now, state(clock, 4, i + 1, 0.01 * i, skew_ns + 1 * kMs));
      CHECK(r.verdict == StateVerdict::kFresh);
      clock.advance(kPeriodNs);
    }
    INFO("skew " << skew_ns << " ns");
    // -0.5 s: states from the future; 15 ms (1 ms link): within the 20 ms tolerance, ages as they are.
    CHECK(loop.counters().clock_skew == (skew_ns < 0));
    REQUIRE(loop.counters().state_clock_offset_s.has_value());
    CHECK(*loop.counters().state_clock_offset_s == Approx(-static_cast<double>(skew_ns + kMs) * 1e-9));
  }
}

TEST_CASE("realtime: a new state writer starts the clock estimate afresh and can clear the skew",
          "[control_loop][clock_skew]") {
  ControlLoop loop(config(), TimingMode::kRealtime);
  FakeClock clock;
  loop.start(clock.now.monotonic_ns);
  for (int i = 0; i < 30; ++i) {
    (void)loop.step(clock.now, state(clock, 5, i + 1, 0.01 * i, -300 * kMs));  // 0.3 s ahead
    clock.advance(kPeriodNs);
  }
  REQUIRE(loop.counters().clock_skew);
  // The plant restarts on a computer whose clock is right: a new writer, silent old one.
  for (int i = 0; i < 20; ++i) clock.advance(kPeriodNs);
  bool cleared = false;
  for (int i = 0; i < 30; ++i) {
    const LoopResult r = loop.step(clock.now, state(clock, 6, i + 1, 1.0 + 0.01 * i, 1 * kMs));
    CHECK(r.verdict == StateVerdict::kFresh);
    cleared = cleared || r.clock_skew_cleared;
    clock.advance(kPeriodNs);
  }
  CHECK(cleared);
  CHECK_FALSE(loop.counters().clock_skew);
  CHECK(*loop.counters().state_clock_offset_s == Approx(-0.001));
}

TEST_CASE("samples the node's validation refused are counted and reported", "[control_loop]") {
  ControlLoop loop(config(), TimingMode::kRealtime);
  loop.count_invalid();
  loop.count_invalid();
  CHECK(loop.counters().invalid_rejected == 2);
  CHECK(controller_timing(loop, 0).nonfinite_rejected == 2);
  CHECK(loop.counters().stale_rejected == 0);
}

TEST_CASE("lockstep: the wall-clock age does not matter", "[control_loop]") {
  ControlLoop loop(config(), TimingMode::kLockstep);
  FakeClock clock;
  const LoopResult r = loop.step(clock.now, state(clock, 1, 1, 0.0, 10'000 * kMs));
  CHECK(r.verdict == StateVerdict::kFresh);
  CHECK(r.action == LoopAction::kCommand);
  CHECK(loop.counters().stale_rejected == 0);
}

TEST_CASE("after stack.missing_state_periods without fresh state: zero thrust and the failsafe, cleared by the next",
          "[control_loop]") {
  io::RunConfig c = config();
  c.stack.missing_state_periods = 4;
  ControlLoop loop(c, TimingMode::kRealtime);
  FakeClock clock;
  loop.start(clock.now.monotonic_ns);
  REQUIRE(loop.step(clock.now, state(clock, 1, 1, 0.0)).action == LoopAction::kCommand);
  for (int i = 1; i < 4; ++i) {  // the grace: periods 1..3 without state
    clock.advance(kPeriodNs);
    const LoopResult r = loop.step(clock.now, std::nullopt);
    CHECK(r.action == LoopAction::kNone);
    CHECK_FALSE(loop.counters().failsafe);
  }
  clock.advance(kPeriodNs);
  LoopResult r = loop.step(clock.now, std::nullopt);  // the 4th
  CHECK(r.action == LoopAction::kFailsafe);
  CHECK(r.failsafe_started);
  CHECK(loop.counters().failsafe);
  CHECK(r.output.u.isZero(0.0));
  CHECK(r.output.status == ControlStatus::kNoFreshState);
  CHECK(r.state_seq == 1);   // answers the last state used
  CHECK(r.sim_time == 0.0);  // at its time
  CHECK(controller_timing(loop, 0).zero_thrust_failsafe);
  clock.advance(kPeriodNs);
  r = loop.step(clock.now, std::nullopt);  // still zero, not "started" again
  CHECK(r.action == LoopAction::kFailsafe);
  CHECK_FALSE(r.failsafe_started);
  // A stale state does not end it.
  clock.advance(kPeriodNs);
  r = loop.step(clock.now, state(clock, 1, 2, 0.06, 500 * kMs));
  CHECK(r.verdict == StateVerdict::kStale);
  CHECK(r.action == LoopAction::kFailsafe);
  clock.advance(kPeriodNs);
  r = loop.step(clock.now, state(clock, 1, 3, 0.07));
  CHECK(r.action == LoopAction::kCommand);
  CHECK(r.failsafe_cleared);
  CHECK_FALSE(loop.counters().failsafe);
  CHECK_FALSE(controller_timing(loop, 0).zero_thrust_failsafe);
  // The grace starts again from this state.
  for (int i = 1; i < 4; ++i) {
    clock.advance(kPeriodNs);
    CHECK(loop.step(clock.now, std::nullopt).action == LoopAction::kNone);
  }
  clock.advance(kPeriodNs);
  CHECK(loop.step(clock.now, std::nullopt).action == LoopAction::kFailsafe);
}

TEST_CASE("lockstep never enters the failsafe: it answers states only", "[control_loop]") {
  io::RunConfig c = config();
  c.stack.missing_state_periods = 2;
  ControlLoop loop(c, TimingMode::kLockstep);
  FakeClock clock;
  REQUIRE(loop.step(clock.now, state(clock, 1, 1, 0.0)).action == LoopAction::kCommand);
  for (int i = 0; i < 10; ++i) {
    clock.advance(kPeriodNs);
    CHECK(loop.step(clock.now, std::nullopt).action == LoopAction::kNone);
  }
  CHECK_FALSE(loop.counters().failsafe);
}

TEST_CASE("an out-of-order state from the same writer is refused and counted", "[control_loop]") {
  for (const TimingMode mode : {TimingMode::kRealtime, TimingMode::kLockstep}) {
    ControlLoop loop(config(), mode);
    FakeClock clock;
    REQUIRE(loop.step(clock.now, state(clock, 3, 5, 0.05)).action == LoopAction::kCommand);
    clock.advance(kPeriodNs);
    LoopResult r = loop.step(clock.now, state(clock, 3, 4, 0.04));  // older
    CHECK(r.verdict == StateVerdict::kOutOfOrder);
    CHECK(r.action == LoopAction::kNone);
    CHECK(r.writer_last_seq == 5);
    r = loop.step(clock.now, state(clock, 3, 5, 0.05));  // the same again
    CHECK(r.verdict == StateVerdict::kOutOfOrder);
    CHECK(loop.counters().stale_rejected == 2);
    CHECK(loop.counters().steps == 1);
    r = loop.step(clock.now, state(clock, 3, 6, 0.06));
    CHECK(r.verdict == StateVerdict::kFresh);
  }
}

TEST_CASE("a restarted plant (a new writer whose seq starts at 1 again) is commanded from", "[control_loop]") {
  for (const TimingMode mode : {TimingMode::kRealtime, TimingMode::kLockstep}) {
    ControlLoop loop(config(), mode);
    FakeClock clock;
    loop.start(clock.now.monotonic_ns);
    const std::uint64_t old_plant = 0x1111, new_plant = 0x2222;
    for (std::uint64_t seq = 1; seq <= 500; ++seq) {
      REQUIRE(loop.step(clock.now, state(clock, old_plant, seq, 0.01 * static_cast<double>(seq - 1))).action ==
              LoopAction::kCommand);
      clock.advance(kPeriodNs);
    }
    // The old plant dies (kill -9): periods without state, then (realtime) the failsafe.
    for (int i = 0; i < 20; ++i) {
      loop.step(clock.now, std::nullopt);
      clock.advance(kPeriodNs);
    }
    CHECK(loop.counters().failsafe == (mode == TimingMode::kRealtime));
    // The new plant starts over: seq 1, t = 0.
    for (std::uint64_t seq = 1; seq <= 3; ++seq) {
      const LoopResult r = loop.step(clock.now, state(clock, new_plant, seq, 0.01 * static_cast<double>(seq - 1)));
      CHECK(r.verdict == StateVerdict::kFresh);
      CHECK(r.action == LoopAction::kCommand);
      CHECK(r.state_seq == seq);
      CHECK(r.output.status == ControlStatus::kOk);
      clock.advance(kPeriodNs);
    }
    CHECK_FALSE(loop.counters().failsafe);
    CHECK(loop.counters().stale_rejected == 0);
    // A late sample of the old writer is refused: the new one is in use and alive.
    CHECK(loop.step(clock.now, state(clock, old_plant, 499, 4.98)).verdict == StateVerdict::kSecondWriter);
    CHECK(loop.step(clock.now, state(clock, new_plant, 4, 0.03)).verdict == StateVerdict::kFresh);
  }
}

TEST_CASE("more writers than slots: the least recently used one is forgotten, the rest are kept", "[control_loop]") {
  ControlLoop loop(config(), TimingMode::kLockstep);
  FakeClock clock;
  double t = 0.0;
  // Each writer takes over after the one before fell silent (a live one would keep control).
  auto at = [&](std::uint64_t w, std::uint64_t seq, double st) {
    clock.advance(20 * kPeriodNs);
    return loop.step(clock.now, state(clock, w, seq, st)).verdict;
  };
  for (std::uint64_t w = 1; w <= ControlLoop::kMaxWriters; ++w) REQUIRE(at(w, 10, t += 0.01) == StateVerdict::kFresh);
  REQUIRE(at(1, 11, t += 0.01) == StateVerdict::kFresh);   // 1 is recent now
  REQUIRE(at(100, 1, t += 0.01) == StateVerdict::kFresh);  // evicts 2
  CHECK(at(1, 11, t) == StateVerdict::kOutOfOrder);
  CHECK(at(3, 10, t) == StateVerdict::kOutOfOrder);
  CHECK(at(100, 1, t) == StateVerdict::kOutOfOrder);
  CHECK(at(2, 10, t += 0.01) == StateVerdict::kFresh);  // forgotten
}

TEST_CASE("a state of another navigation source is refused, counted and published", "[control_loop]") {
  for (const TimingMode mode : {TimingMode::kRealtime, TimingMode::kLockstep}) {
    ControlLoop loop(config(), mode);
    FakeClock clock;
    loop.start(clock.now.monotonic_ns);
    StateInput other = state(clock, 7, 1, 0.0);
    other.source_id = 2;
    const LoopResult r = loop.step(clock.now, other);
    CHECK(r.verdict == StateVerdict::kWrongSource);
    CHECK(r.action == LoopAction::kNone);
    CHECK(loop.counters().source_rejected == 1);
    CHECK(loop.counters().steps == 0);
    CHECK(controller_timing(loop, 0).source_rejected == 1);  // reaches ControllerStatus
    // The configured source is followed.
    CHECK(loop.step(clock.now, state(clock, 8, 1, 0.0)).verdict == StateVerdict::kFresh);
    // A configuration naming source 2 follows it instead.
    io::RunConfig c2 = config();
    c2.stack.state_source_id = 2;
    ControlLoop loop2(c2, mode);
    CHECK(loop2.step(clock.now, other).verdict == StateVerdict::kFresh);
  }
}

TEST_CASE("a second live writer of the same source is refused until the first falls silent", "[control_loop]") {
  for (const TimingMode mode : {TimingMode::kRealtime, TimingMode::kLockstep}) {
    ControlLoop loop(config(), mode);
    FakeClock clock;
    loop.start(clock.now.monotonic_ns);
    const std::uint64_t first = 0xA, second = 0xB;
    double t = 0.0;
    for (std::uint64_t seq = 1; seq <= 50; ++seq) {
      REQUIRE(loop.step(clock.now, state(clock, first, seq, t += 0.01)).verdict == StateVerdict::kFresh);
      // The intruder publishes between them, with plausible, newer states: never used.
      const LoopResult r = loop.step(clock.now, state(clock, second, seq, t + 0.005));
      CHECK(r.verdict == StateVerdict::kSecondWriter);
      CHECK(r.action == LoopAction::kNone);
      clock.advance(kPeriodNs);
    }
    CHECK(loop.counters().source_rejected == 50);
    CHECK(loop.counters().steps == 50);
    // The first falls silent for stack.missing_state_periods periods: the second may take over
    // (a restarted plant), and from then on the first is the intruder.
    clock.advance(10 * kPeriodNs);
    CHECK(loop.step(clock.now, state(clock, second, 51, t += 0.01)).verdict == StateVerdict::kFresh);
    CHECK(loop.step(clock.now, state(clock, first, 51, t + 0.005)).verdict == StateVerdict::kSecondWriter);
  }
}

TEST_CASE("an overrun is a step whose work lasted longer than a period", "[control_loop]") {
  ControlLoop loop(config(), TimingMode::kRealtime);
  const std::int64_t t0 = 1'000 * kMs;
  CHECK(loop.start(t0) == t0 + kPeriodNs);
  loop.finish(t0, t0 + kMs);  // 1 ms of work
  CHECK(loop.counters().overruns == 0);
  loop.finish(t0, t0 + kPeriodNs);  // exactly a period: not yet
  CHECK(loop.counters().overruns == 0);
  loop.finish(t0, t0 + 35 * kMs);  // a 35 ms stall
  CHECK(loop.counters().overruns == 1);
}

TEST_CASE("realtime: the watchdog ticks on the period grid from the last fresh state", "[control_loop][event]") {
  io::RunConfig c = config();
  c.stack.missing_state_periods = 3;
  ControlLoop loop(c, TimingMode::kRealtime);
  FakeClock clock;
  const std::int64_t t0 = clock.now.monotonic_ns;
  CHECK(loop.start(t0) == t0 + kPeriodNs);
  // A state 3.7 ms after start: the deadline moves to one period after it, not after start.
  clock.advance(3'700'000);
  const std::int64_t fresh = clock.now.monotonic_ns;
  REQUIRE(loop.step(clock.now, state(clock, 1, 1, 0.0)).action == LoopAction::kCommand);
  CHECK(loop.deadline() == fresh + kPeriodNs);
  // Woken early without a state (another vehicle's sample): nothing, the deadline stays.
  clock.advance(kMs);
  CHECK(loop.step(clock.now, std::nullopt).action == LoopAction::kNone);
  CHECK(loop.deadline() == fresh + kPeriodNs);
  // A refused state between ticks changes nothing either.
  CHECK(loop.step(clock.now, state(clock, 1, 1, 0.0)).verdict == StateVerdict::kOutOfOrder);
  CHECK(loop.deadline() == fresh + kPeriodNs);
  // Ticks 1 and 2: the grace; a late wake-up (tick 2 at +2.4 periods) keeps the grid.
  clock.now.monotonic_ns = fresh + kPeriodNs;
  CHECK(loop.step(clock.now, std::nullopt).action == LoopAction::kNone);
  CHECK(loop.deadline() == fresh + 2 * kPeriodNs);
  clock.now.monotonic_ns = fresh + 2 * kPeriodNs + 4 * kMs;
  CHECK(loop.step(clock.now, std::nullopt).action == LoopAction::kNone);
  CHECK(loop.deadline() == fresh + 3 * kPeriodNs);
  // Tick 3 = stack.missing_state_periods after the state: zero thrust.
  clock.now.monotonic_ns = fresh + 3 * kPeriodNs;
  const LoopResult r = loop.step(clock.now, std::nullopt);
  CHECK(r.action == LoopAction::kFailsafe);
  CHECK(r.failsafe_started);
  CHECK(loop.deadline() == fresh + 4 * kPeriodNs);
}

TEST_CASE("realtime: a burst of states never runs the law faster than the configured rate", "[control_loop][event]") {
  ControlLoop loop(config(), TimingMode::kRealtime);
  FakeClock clock;
  loop.start(clock.now.monotonic_ns);
  std::uint64_t seq = 0;
  // The node runs a step only from ready_at(): feed states as fast as that allows, for 1 s.
  const std::int64_t t0 = clock.now.monotonic_ns;
  std::int64_t previous = -1;
  std::int64_t closest = kPeriodNs;
  for (;;) {
    clock.advance(std::max<std::int64_t>(0, loop.ready_at() - clock.now.monotonic_ns));
    if (clock.now.monotonic_ns - t0 >= 1'000 * kMs) break;
    ++seq;
    REQUIRE(loop.step(clock.now, state(clock, 1, seq, 0.01 * static_cast<double>(seq))).action ==
            LoopAction::kCommand);
    if (previous >= 0) closest = std::min(closest, clock.now.monotonic_ns - previous);
    previous = clock.now.monotonic_ns;
  }
  // 1 s at 100 Hz: 100 steps, plus the bucket's half-period depth.
  CHECK(seq == 101);
  CHECK(closest >= kPeriodNs / 2);  // never two steps closer than half a period
}

TEST_CASE("realtime: a state late by less than half a period is answered at once, and so is the next",
          "[control_loop][event]") {
  ControlLoop loop(config(), TimingMode::kRealtime);
  FakeClock clock;
  loop.start(clock.now.monotonic_ns);
  const std::int64_t t0 = clock.now.monotonic_ns;
  REQUIRE(loop.step(clock.now, state(clock, 1, 1, 0.0)).action == LoopAction::kCommand);
  // The plant's period is ours, but state 2 comes 4 ms late and state 3 on time (6 ms after it).
  clock.now.monotonic_ns = t0 + kPeriodNs + 4 * kMs;
  CHECK(loop.ready_at() <= clock.now.monotonic_ns);
  REQUIRE(loop.step(clock.now, state(clock, 1, 2, 0.01)).action == LoopAction::kCommand);
  clock.now.monotonic_ns = t0 + 2 * kPeriodNs;
  CHECK(loop.ready_at() <= clock.now.monotonic_ns);  // not held back a period after state 2
  REQUIRE(loop.step(clock.now, state(clock, 1, 3, 0.02)).action == LoopAction::kCommand);
  // Steady again: every state at once, however long it goes on (no accumulated delay).
  for (std::uint64_t k = 3; k < 300; ++k) {
    clock.now.monotonic_ns = t0 + static_cast<std::int64_t>(k) * kPeriodNs;
    CHECK(loop.ready_at() <= clock.now.monotonic_ns);
    loop.step(clock.now, state(clock, 1, k + 1, 0.01 * static_cast<double>(k)));
  }
}

TEST_CASE("overruns and DDS deadline misses are kept apart and both published", "[control_loop]") {
  ControlLoop loop(config(), TimingMode::kRealtime);
  FakeClock clock;
  const std::int64_t t0 = clock.now.monotonic_ns;
  loop.start(t0);
  loop.finish(t0, t0 + 3 * kPeriodNs);  // one overrun
  loop.finish(t0, t0 + 3 * kPeriodNs);  // two
  loop.set_dds_deadline_misses(5);              // the reader's total, read after the overruns
  CHECK(loop.counters().overruns == 2);
  CHECK(loop.counters().dds_deadline_misses == 5);
  loop.set_dds_deadline_misses(6);  // the DDS total moves on: the overruns stay
  CHECK(loop.counters().overruns == 2);
  const dds::ControllerTiming t = controller_timing(loop, 0);
  CHECK(t.deadline_misses == 6);  // DDS's count alone
  CHECK(t.loop_overruns == 2);    // the loop's own, in its own field
  const ControlOutput out;
  const auv_msgs_ControllerStatus msg = dds::to_status_msg(out, t, 1, 1, 0.0);
  CHECK(msg.deadline_misses == 6);
  CHECK(msg.loop_overruns == 2);
}

TEST_CASE("realtime period statistics: mean, max and jitter between law steps", "[control_loop]") {
  ControlLoop loop(config(), TimingMode::kRealtime);
  FakeClock clock;
  loop.start(clock.now.monotonic_ns);
  std::uint64_t seq = 1;
  loop.step(clock.now, state(clock, 1, seq, 0.0));
  for (const std::int64_t p : {10 * kMs, 10 * kMs, 14 * kMs, 6 * kMs}) {
    clock.advance(p);
    loop.step(clock.now, std::nullopt);  // watchdog ticks are not periods
    ++seq;
    loop.step(clock.now, state(clock, 1, seq, 0.01 * static_cast<double>(seq)));
  }
  CHECK(loop.periods().count() == 4);
  CHECK(loop.periods().mean_ns() == 10 * kMs);
  CHECK(loop.periods().max_ns() == 14 * kMs);
  // The sample standard deviation of {10, 10, 14, 6} ms: sqrt(32/3) ms.
  CHECK(static_cast<double>(loop.periods().jitter_ns()) == Approx(std::sqrt(32.0 / 3.0) * 1e6).epsilon(1e-6));
  const dds::ControllerTiming t = controller_timing(loop, 0);
  CHECK(t.period_mean_ns == 10 * kMs);
  CHECK(t.period_max_ns == 14 * kMs);
  CHECK(t.period_jitter_ns == loop.periods().jitter_ns());
  // The same periods in the timing figures: errors {0, 0, 4, 4} ms, no miss.
  CHECK(loop.figures().periods() == 4);
  CHECK(loop.figures().period_error().max_ns() == 4 * kMs);
  CHECK(loop.figures().misses() == 0);
}

TEST_CASE("realtime: the silence of a failsafe is not a loop period", "[control_loop]") {
  ControlLoop loop(config(), TimingMode::kRealtime);
  FakeClock clock;
  loop.start(clock.now.monotonic_ns);
  loop.step(clock.now, state(clock, 1, 1, 0.0));
  clock.advance(kPeriodNs);
  loop.step(clock.now, state(clock, 1, 2, 0.01));
  for (int i = 0; i < 30; ++i) {  // 300 ms without state: the failsafe
    clock.advance(kPeriodNs);
    loop.step(clock.now, std::nullopt);
  }
  REQUIRE(loop.counters().failsafe);
  loop.step(clock.now, state(clock, 1, 3, 0.32));
  clock.advance(kPeriodNs);
  loop.step(clock.now, state(clock, 1, 4, 0.33));
  CHECK(loop.periods().count() == 2);
  CHECK(loop.periods().max_ns() == kPeriodNs);
  CHECK(loop.figures().misses() == 0);
}

TEST_CASE("lockstep period statistics are measured between law steps and published", "[control_loop]") {
  ControlLoop loop(config(), TimingMode::kLockstep);
  FakeClock clock;
  for (std::uint64_t seq = 1; seq <= 5; ++seq) {
    loop.step(clock.now, state(clock, 1, seq, 0.01 * static_cast<double>(seq - 1)));
    loop.step(clock.now, std::nullopt);  // idle polls between states are not periods
    clock.advance(seq % 2 == 0 ? 2 * kMs : kMs / 2);
  }
  CHECK(loop.periods().count() == 4);
  CHECK(loop.periods().max_ns() == 2 * kMs);
  const dds::ControllerTiming t = controller_timing(loop, 0);
  CHECK(t.period_mean_ns == (kMs / 2 + 2 * kMs + kMs / 2 + 2 * kMs) / 4);
  CHECK(t.period_max_ns == 2 * kMs);
  CHECK(t.period_jitter_ns > 0);
}

TEST_CASE("dt: lockstep the nominal period, realtime the sim-time gap clamped to 0.2..5 periods", "[control_loop]") {
  const io::RunConfig c = config();
  const double dt = 1.0 / c.scenario.controller_rate_hz;
  // The law stepped by hand with the dts the rules give; the loop must produce the same commands bit for bit.
  auto reference_run = [&](const double (&dts)[4], const double (&ts)[4]) {
    ApismController law(nominal_model(c.scenario), thruster_matrix(c.scenario), controller_params(c.scenario));
    law.allocator().set_strategy(c.scenario.allocation);
    FakeClock clock;
    Vec8 u = Vec8::Zero();
    for (int i = 0; i < 4; ++i)
      u = law.step(dts[i], state(clock, 1, 1, ts[i]).state, sample_reference(c.scenario.reference, ts[i])).u;
    return u;
  };
  auto loop_run = [&](TimingMode mode, const double (&ts)[4]) {
    ControlLoop loop(c, mode);
    FakeClock clock;
    Vec8 u = Vec8::Zero();
    for (int i = 0; i < 4; ++i) {
      u = loop.step(clock.now, state(clock, 1, static_cast<std::uint64_t>(i + 1), ts[i])).output.u;
      clock.advance(kPeriodNs);
    }
    return u;
  };
  // Gaps: 0.5 s (a stall), 1e-4 s (a burst), exactly one period.
  const double ts[4] = {0.0, 0.5, 0.5001, 0.5001 + dt};
  const double realtime_dts[4] = {dt, 5.0 * dt, 0.2 * dt, 0.5001 + dt - 0.5001};
  const double lockstep_dts[4] = {dt, dt, dt, dt};
  const Vec8 realtime = loop_run(TimingMode::kRealtime, ts);
  const Vec8 lockstep = loop_run(TimingMode::kLockstep, ts);
  CHECK(realtime == reference_run(realtime_dts, ts));
  CHECK(lockstep == reference_run(lockstep_dts, ts));
  CHECK(realtime != lockstep);  // the rules differ observably
}

#if AUV_COUNT_ALLOCATIONS  // (under AddressSanitizer the hook is out)
TEST_CASE("a step allocates nothing", "[control_loop]") {
  {
    const std::size_t before = g_allocations.load();
    int* volatile p = new int(1);
    delete p;
    REQUIRE(g_allocations.load() == before + 1);  // the counter sees allocations
  }
  for (const TimingMode mode : {TimingMode::kRealtime, TimingMode::kLockstep}) {
    ControlLoop loop(config(), mode);
    FakeClock clock;
    loop.start(clock.now.monotonic_ns);
    const StateInput s1 = state(clock, 1, 1, 0.0), s2 = state(clock, 2, 1, 0.01);
    const std::size_t before = g_allocations.load();
    loop.step(clock.now, s1);
    loop.step(clock.now, s1);  // out of order
    loop.step(clock.now, s2);  // a new writer
    for (int i = 0; i < 20; ++i) {
      clock.advance(kPeriodNs);
      loop.step(clock.now, std::nullopt);  // into the failsafe (realtime)
      loop.finish(clock.now.monotonic_ns, clock.now.monotonic_ns + 3 * kPeriodNs);
      loop.record_answer(kMs, 2'000);
      (void)loop.ready_at();
    }
    CHECK(g_allocations.load() == before);
  }
}
#endif

}  // namespace auv::controller
