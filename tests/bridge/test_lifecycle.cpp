// The bridge's lifecycle alone (no DDS, time as an argument): every transition, never armed by a
// command, neutral on stale commands or a lost device, recovery, and what each state sends.
#include <cmath>
#include <limits>
#include <string>

#include <catch2/catch.hpp>

#include "auv/bridge/lifecycle.hpp"
#include "auv/io/calibration.hpp"

using auv::Vec8;
using auv::bridge::Lifecycle;
using auv::bridge::LifecycleState;
using Catch::Matchers::Contains;

namespace {

const std::string kT200 = std::string(AUV_TEST_BRIDGE_CONFIG_DIR) + "/t200.yaml";
constexpr std::int64_t kMs = 1'000'000;
constexpr double kTimeout = 0.1;  // s

auv::Calibration t200() { return auv::io::load_calibration(kT200); }

Vec8 some_thrust() {
  Vec8 u;
  u << 5, -5, 10, -10, 0.5, -0.3, 20, 0;
  return u;
}

/// A lifecycle configured at t = 0.
Lifecycle configured() {
  Lifecycle l(t200(), kTimeout);
  REQUIRE(l.configure(0));
  return l;
}

bool is_neutral(const Lifecycle& l) {
  for (std::size_t i = 0; i < auv::kThrusters; ++i)
    if (l.output().pwm_us[i] != l.neutral()[i]) return false;
  return l.output().commanded.isZero();
}

}  // namespace

TEST_CASE("lifecycle: unconfigured sends neutral, refuses to arm, configure leads to disarmed") {
  Lifecycle l(t200(), kTimeout);
  CHECK(l.state() == LifecycleState::kUnconfigured);
  CHECK(is_neutral(l));
  std::string why;
  CHECK_FALSE(l.arm(0, "test", &why));
  CHECK_THAT(why, Contains("not configured"));
  CHECK_FALSE(l.disarm(0, "test"));
  l.command(some_thrust(), 0);
  CHECK_FALSE(l.step(1 * kMs, true));
  CHECK(is_neutral(l));
  const auto t = l.configure(2 * kMs);
  REQUIRE(t);
  CHECK(t->from == LifecycleState::kUnconfigured);
  CHECK(t->to == LifecycleState::kDisarmed);
  CHECK_THAT(t->reason, Contains("configured"));
  CHECK_FALSE(l.configure(3 * kMs));  // once
}

TEST_CASE("lifecycle: commands never arm, disarmed stays neutral whatever arrives") {
  Lifecycle l = configured();
  for (int k = 1; k <= 100; ++k) {
    l.command(some_thrust(), k * 10 * kMs);
    CHECK_FALSE(l.step(k * 10 * kMs, true));
    CHECK(l.state() == LifecycleState::kDisarmed);
    CHECK(is_neutral(l));
  }
}

TEST_CASE("lifecycle: armed waits, neutral, for a fresh command and a live device, then running with calibrated widths") {
  Lifecycle l = configured();
  // A command from before the arm request does not count: only one received after it does.
  l.command(some_thrust(), 5 * kMs);
  const auto a = l.arm(10 * kMs, "ops");
  REQUIRE(a);
  CHECK(a->from == LifecycleState::kDisarmed);
  CHECK(a->to == LifecycleState::kArmed);
  CHECK_THAT(a->reason, Contains("ops"));
  CHECK_FALSE(l.step(20 * kMs, true));
  CHECK(l.state() == LifecycleState::kArmed);
  CHECK(is_neutral(l));
  // A fresh command but a dead device: still armed and neutral.
  l.command(some_thrust(), 25 * kMs);
  CHECK_FALSE(l.step(30 * kMs, false));
  CHECK(l.state() == LifecycleState::kArmed);
  CHECK(is_neutral(l));
  // Both: running.
  const auto r = l.step(40 * kMs, true);
  REQUIRE(r);
  CHECK(r->from == LifecycleState::kArmed);
  CHECK(r->to == LifecycleState::kRunning);
  CHECK(l.output().commanded == some_thrust());
  CHECK_FALSE(l.output().failsafe);
  // The widths move towards the calibration's at the slew limit, then reach them.
  const auto cal = t200();
  for (std::int64_t t = 50; t <= 400; t += 10) {
    l.command(some_thrust(), t * kMs);
    l.step(t * kMs, true);
  }
  for (std::size_t i = 0; i < auv::kThrusters; ++i)
    CHECK(l.output().pwm_us[i] == Approx(auv::thrust_to_pwm(cal.thrusters[i], some_thrust()[static_cast<int>(i)])).margin(1e-9));
  // Arming again changes nothing.
  std::string why;
  CHECK_FALSE(l.arm(410 * kMs, "ops", &why));
  CHECK_THAT(why, Contains("already running"));
}

TEST_CASE("lifecycle: the slew limit holds the first steps of running") {
  Lifecycle l = configured();
  l.arm(0, "ops");
  Vec8 full = Vec8::Constant(51.48);  // the T200 table's end: 1900 µs
  l.command(full, 1 * kMs);
  l.step(2 * kMs, true);  // → running, the first width moves from neutral
  l.command(full, 11 * kMs);
  l.step(12 * kMs, true);
  // 4000 µs/s over 10 ms: at most 40 µs from the last width.
  const double w = l.output().pwm_us[0];
  CHECK(w > 1500.0);
  CHECK(w <= 1500.0 + 4000.0 * 0.012 + 1e-9);
}

TEST_CASE("lifecycle: stale commands → failsafe (neutral, reported), fresh again → running") {
  Lifecycle l = configured();
  l.arm(0, "ops");
  l.command(some_thrust(), 1 * kMs);
  REQUIRE(l.step(2 * kMs, true));
  CHECK(l.state() == LifecycleState::kRunning);
  // Just at the timeout: still running.
  CHECK_FALSE(l.step(101 * kMs, true));
  CHECK(l.state() == LifecycleState::kRunning);
  const auto f = l.step(102 * kMs, true);
  REQUIRE(f);
  CHECK(f->from == LifecycleState::kRunning);
  CHECK(f->to == LifecycleState::kFailsafe);
  CHECK_THAT(f->reason, Contains("commands stale"));
  CHECK(is_neutral(l));
  CHECK(l.output().failsafe);
  CHECK(l.counters().failsafe_trips == 1);
  l.command(some_thrust(), 200 * kMs);
  const auto back = l.step(201 * kMs, true);
  REQUIRE(back);
  CHECK(back->to == LifecycleState::kRunning);
  CHECK_FALSE(l.output().failsafe);
  CHECK(l.output().commanded == some_thrust());
}

TEST_CASE("lifecycle: a silent device → failsafe, and running again only when it answers and commands are fresh") {
  Lifecycle l = configured();
  l.arm(0, "ops");
  l.command(some_thrust(), 1 * kMs);
  l.step(2 * kMs, true);
  l.command(some_thrust(), 10 * kMs);
  const auto f = l.step(12 * kMs, false);
  REQUIRE(f);
  CHECK(f->to == LifecycleState::kFailsafe);
  CHECK_THAT(f->reason, Contains("device not alive"));
  CHECK(is_neutral(l));
  // The device is back but the commands went stale meanwhile: still failsafe.
  CHECK_FALSE(l.step(300 * kMs, true));
  CHECK(l.state() == LifecycleState::kFailsafe);
  // Commands back, device silent: still failsafe.
  l.command(some_thrust(), 310 * kMs);
  CHECK_FALSE(l.step(311 * kMs, false));
  CHECK(is_neutral(l));
  // Both back.
  const auto r = l.step(312 * kMs, true);
  REQUIRE(r);
  CHECK(r->from == LifecycleState::kFailsafe);
  CHECK(r->to == LifecycleState::kRunning);
  CHECK(l.counters().failsafe_trips == 1);
}

TEST_CASE("lifecycle: disarm from armed, running and failsafe leads to disarmed and neutral, re-arm needs new commands") {
  for (const LifecycleState from : {LifecycleState::kArmed, LifecycleState::kRunning, LifecycleState::kFailsafe}) {
    Lifecycle l = configured();
    l.arm(0, "ops");
    if (from != LifecycleState::kArmed) {
      l.command(some_thrust(), 1 * kMs);
      l.step(2 * kMs, true);
      if (from == LifecycleState::kFailsafe) l.step(3 * kMs, false);
    }
    REQUIRE(l.state() == from);
    const auto d = l.disarm(4 * kMs, "ops");
    REQUIRE(d);
    CHECK(d->from == from);
    CHECK(d->to == LifecycleState::kDisarmed);
    CHECK(is_neutral(l));
    CHECK_FALSE(l.step(5 * kMs, true));
    CHECK(is_neutral(l));
    CHECK_FALSE(l.disarm(6 * kMs, "ops"));  // already disarmed
    // Armed again: the command from before does not make it run.
    l.arm(7 * kMs, "ops");
    CHECK_FALSE(l.step(8 * kMs, true));
    CHECK(l.state() == LifecycleState::kArmed);
  }
}

TEST_CASE("lifecycle: a non-finite command is refused, counted and never reaches a width") {
  Lifecycle l = configured();
  l.arm(0, "ops");
  Vec8 good = some_thrust();
  l.command(good, 1 * kMs);
  l.step(2 * kMs, true);
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                     -std::numeric_limits<double>::infinity()}) {
    Vec8 u = good;
    u[3] = bad;
    CHECK_FALSE(l.command(u, 3 * kMs));
  }
  CHECK(l.counters().commands_nonfinite == 3);
  CHECK(l.counters().commands_accepted == 1);
  for (std::int64_t t = 4; t < 100; t += 10) {
    l.step(t * kMs, true);
    for (double w : l.output().pwm_us) CHECK(std::isfinite(w));
    CHECK(l.output().commanded == good);
  }
  // Only non-finite commands since: they do not keep the bridge running.
  CHECK(l.step(102 * kMs, true));
  CHECK(l.state() == LifecycleState::kFailsafe);
}

TEST_CASE("lifecycle: time running is counted") {
  Lifecycle l = configured();
  l.arm(0, "ops");
  for (std::int64_t t = 10; t <= 1000; t += 10) {
    l.command(some_thrust(), t * kMs);
    l.step(t * kMs, true);
  }
  // Running from the step at 10 ms to the one at 1000 ms.
  CHECK(l.counters().running_ns == 990 * kMs);
}

TEST_CASE("lifecycle: state names") {
  CHECK(std::string(to_string(LifecycleState::kUnconfigured)) == "unconfigured");
  CHECK(std::string(to_string(LifecycleState::kFailsafe)) == "failsafe");
}

TEST_CASE("lifecycle: requests for another vehicle, too old or stamped ahead are refused before the lifecycle") {
  using auv::bridge::request_refusal;
  constexpr std::int64_t kNow = 1'700'000'000'000'000'000;
  constexpr std::int64_t kS = 1'000'000'000;
  CHECK_FALSE(request_refusal(1, kNow, 1, kNow));
  CHECK_FALSE(request_refusal(1, kNow - kS, 1, kNow));  // exactly 1 s old: still taken
  CHECK_FALSE(request_refusal(1, kNow + kS / 2, 1, kNow));
  const auto other = request_refusal(2, kNow, 1, kNow);
  REQUIRE(other);
  CHECK_THAT(*other, Contains("for vehicle 2, not 1"));
  const auto old = request_refusal(1, kNow - kS - 1'000'000, 1, kNow);
  REQUIRE(old);
  CHECK_THAT(*old, Contains("too old by 1.001 s"));
  const auto ahead = request_refusal(1, kNow + 3 * kS, 1, kNow);
  REQUIRE(ahead);
  CHECK_THAT(*ahead, Contains("stamped ahead by 3.000 s"));
  CHECK_THAT(*ahead, Contains("chrony or PTP"));  // two computers: the clocks may be what is wrong
}
