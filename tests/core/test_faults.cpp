// Fault model τu = B E (sat(u) + Δu) and the fault timeline (spec §2, §4).
#include <cmath>
#include <limits>

#include <catch2/catch.hpp>

#include "auv/core/faults.hpp"
#include "test_helpers.hpp"

using namespace auv;
using auv::test::max_abs_diff;

namespace {
FaultEvent eff(int thruster, double value, double start, double ramp = 0.0) {
  FaultEvent e;
  e.thruster = thruster;
  e.kind = FaultKind::kEffectiveness;
  e.value = value;
  e.start_s = start;
  e.ramp_s = ramp;
  return e;
}
}  // namespace

TEST_CASE("applied_thrust = E (sat(u) + du), stuck overrides, dead = 0", "[faults]") {
  ThrusterFaultState f;
  Vec8 u;
  u << 10, -200, 300, 50, -50, 0, 100, 149;
  // Healthy: just the saturation.
  Vec8 expected;
  expected << 10, -150, 150, 50, -50, 0, 100, 149;
  CHECK(max_abs_diff(applied_thrust(f, u, 150.0), expected) == 0.0);

  f.effectiveness << 0.5, 0.5, 1, 1, 1, 0, 1, 1;  // thruster 6 dead
  f.bias_n << 0, 0, 0, 5, 0, 10, 0, 0;
  f.stuck[6] = true;
  f.stuck_n(6) = -42.0;
  const Vec8 a = applied_thrust(f, u, 150.0);
  CHECK(a(0) == Approx(5.0));
  CHECK(a(1) == Approx(-75.0));   // E applied after saturation
  CHECK(a(2) == Approx(150.0));
  CHECK(a(3) == Approx(55.0));    // bias added to the saturated command
  CHECK(a(4) == Approx(-50.0));
  CHECK(a(5) == 0.0);             // dead, bias included
  CHECK(a(6) == -42.0);           // stuck, whatever the command
  CHECK(a(7) == Approx(149.0));
}

TEST_CASE("fault1: E = diag(.83, 1, .83, 1, ...) from t = 20 s", "[faults]") {
  FaultSchedule s;
  REQUIRE(s.add(eff(1, 0.83, 20.0)));
  REQUIRE(s.add(eff(3, 0.83, 20.0)));
  CHECK(s.first_onset_s() == 20.0);
  CHECK(max_abs_diff(s.evaluate(0.0).effectiveness, Vec8::Ones()) == 0.0);
  CHECK(max_abs_diff(s.evaluate(19.999).effectiveness, Vec8::Ones()) == 0.0);
  Vec8 e;
  e << 0.83, 1, 0.83, 1, 1, 1, 1, 1;
  CHECK(max_abs_diff(s.evaluate(20.0).effectiveness, e) < 1e-15);
  CHECK(max_abs_diff(s.evaluate(150.0).effectiveness, e) < 1e-15);
  CHECK(s.evaluate(150.0).bias_n.cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("fault2: gradual e = 1 - (t-20)/600 clamped at 0", "[faults]") {
  FaultSchedule s;
  REQUIRE(s.add(eff(kAllThrusters, 0.0, 20.0, 600.0)));
  auto e_at = [&](double t) { return s.evaluate(t).effectiveness; };
  CHECK(max_abs_diff(e_at(10.0), Vec8::Ones()) == 0.0);
  CHECK(max_abs_diff(e_at(20.0), Vec8::Ones()) < 1e-15);
  CHECK(max_abs_diff(e_at(320.0), Vec8::Constant(0.5)) < 1e-12);
  CHECK(max_abs_diff(e_at(95.0), Vec8::Constant(1.0 - 75.0 / 600.0)) < 1e-12);
  CHECK(max_abs_diff(e_at(620.0), Vec8::Zero()) < 1e-12);
  CHECK(max_abs_diff(e_at(700.0), Vec8::Zero()) == 0.0);
}

TEST_CASE("intermittent faults switch on and off each period", "[faults]") {
  FaultSchedule s;
  FaultEvent e;
  e.thruster = 2;
  e.kind = FaultKind::kIntermittent;
  e.value = 0.3;
  e.start_s = 10.0;
  e.period_s = 2.0;
  REQUIRE(s.add(e));
  CHECK(s.evaluate(9.0).effectiveness(1) == 1.0);
  CHECK(s.evaluate(10.0).effectiveness(1) == Approx(0.3));
  CHECK(s.evaluate(10.9).effectiveness(1) == Approx(0.3));
  CHECK(s.evaluate(11.1).effectiveness(1) == 1.0);
  CHECK(s.evaluate(12.5).effectiveness(1) == Approx(0.3));
  CHECK(s.evaluate(13.5).effectiveness(1) == 1.0);
  // Other thrusters untouched.
  CHECK(s.evaluate(10.5).effectiveness(0) == 1.0);
}

TEST_CASE("duration clears a fault, and stuck, dead and bias events", "[faults]") {
  FaultSchedule s;
  FaultEvent stuck;
  stuck.thruster = 5;
  stuck.kind = FaultKind::kStuck;
  stuck.value = 80.0;
  stuck.start_s = 5.0;
  stuck.duration_s = 3.0;
  REQUIRE(s.add(stuck));
  FaultEvent dead;
  dead.thruster = 8;
  dead.kind = FaultKind::kDead;
  dead.start_s = 1.0;
  REQUIRE(s.add(dead));
  FaultEvent bias;
  bias.thruster = 4;
  bias.kind = FaultKind::kBias;
  bias.value = 20.0;
  bias.start_s = 2.0;
  bias.ramp_s = 4.0;
  REQUIRE(s.add(bias));
  CHECK(s.size() == 3);
  CHECK(s.first_onset_s() == 1.0);  // sorted by start
  CHECK(s.event(0).kind == FaultKind::kDead);

  const ThrusterFaultState a = s.evaluate(6.0);
  CHECK(a.stuck[4]);
  CHECK(a.stuck_n(4) == 80.0);
  CHECK(a.effectiveness(7) == 0.0);
  CHECK(a.bias_n(3) == Approx(20.0));
  CHECK(s.evaluate(4.0).bias_n(3) == Approx(10.0));  // half-way through the ramp
  const ThrusterFaultState b = s.evaluate(8.0);      // stuck cleared at 5 + 3 s
  CHECK_FALSE(b.stuck[4]);
  CHECK(b.effectiveness(7) == 0.0);  // permanent
  Vec8 u = Vec8::Constant(10.0);
  CHECK(applied_thrust(a, u, 150.0)(4) == 80.0);
  CHECK(applied_thrust(b, u, 150.0)(4) == 10.0);
  CHECK(applied_thrust(a, u, 150.0)(7) == 0.0);
}

TEST_CASE("later events override earlier ones on the same thruster", "[faults]") {
  FaultSchedule s;
  REQUIRE(s.add(eff(1, 0.2, 30.0)));
  REQUIRE(s.add(eff(1, 0.6, 10.0)));
  CHECK(s.evaluate(20.0).effectiveness(0) == Approx(0.6));
  CHECK(s.evaluate(40.0).effectiveness(0) == Approx(0.2));
}

TEST_CASE("invalid fault events are rejected with a reason", "[faults]") {
  const char* why = nullptr;
  FaultEvent ok = eff(1, 0.5, 1.0);
  CHECK(fault_event_is_valid(ok, &why));

  FaultEvent e = eff(9, 0.5, 1.0);
  why = nullptr;
  CHECK_FALSE(fault_event_is_valid(e, &why));
  REQUIRE(why != nullptr);
  CHECK(std::string(why).find("thruster") != std::string::npos);

  e = eff(-1, 0.5, 1.0);
  CHECK_FALSE(fault_event_is_valid(e));

  e = eff(2, 1.5, 1.0);
  why = nullptr;
  CHECK_FALSE(fault_event_is_valid(e, &why));
  REQUIRE(why != nullptr);
  CHECK(std::string(why).find("effectiveness") != std::string::npos);

  e = eff(2, std::numeric_limits<double>::quiet_NaN(), 1.0);
  why = nullptr;
  CHECK_FALSE(fault_event_is_valid(e, &why));
  REQUIRE(why != nullptr);
  CHECK(std::string(why).find("finite") != std::string::npos);

  e = eff(2, 0.5, std::numeric_limits<double>::infinity());
  CHECK_FALSE(fault_event_is_valid(e));
  e = eff(2, 0.5, -1.0);
  CHECK_FALSE(fault_event_is_valid(e));
  e = eff(2, 0.5, 1.0, -2.0);
  CHECK_FALSE(fault_event_is_valid(e));
  e = eff(2, 0.5, 1.0);
  e.kind = FaultKind::kIntermittent;
  e.period_s = 0.0;
  CHECK_FALSE(fault_event_is_valid(e));

  FaultSchedule s;
  CHECK_FALSE(s.add(eff(9, 0.5, 1.0)));
  CHECK_FALSE(s.add(eff(1, 1.5, 1.0)));
  CHECK(s.size() == 0);
  for (int i = 0; i < kMaxFaultEvents; ++i) REQUIRE(s.add(eff(1, 0.5, static_cast<double>(i))));
  CHECK_FALSE(s.add(eff(1, 0.5, 100.0)));  // full
  CHECK(s.size() == kMaxFaultEvents);
}
