// The health evaluator's thresholds: each alarm on its trip side and on its non-trip side.
#include <catch2/catch.hpp>

#include "health_evaluator.hpp"

using namespace auv;
using auv::monitor::HealthEvaluator;
using auv::monitor::Liveliness;

namespace {

Liveliness all_alive() {
  Liveliness l;
  l.controller_alive = l.plant_alive = l.faults_alive = true;
  return l;
}

dds::ControllerStatusSample position_error(double metres) {
  dds::ControllerStatusSample s;
  s.eta_err << metres, 0, 0, 0, 0, 0;
  return s;
}

// One telemetry sample at t with the first n thrusters commanded at ±umax.
dds::ThrusterStatusSample saturated(double t, int n, double umax) {
  dds::ThrusterStatusSample s;
  s.sim_time = t;
  for (int i = 0; i < n; ++i) s.commanded(i) = (i % 2 ? -1.0 : 1.0) * umax;
  s.applied = s.commanded;
  return s;
}

struct Fixture {
  io::StackParams params;
  ScenarioConfig scenario;
  HealthEvaluator make() const { return HealthEvaluator(params, scenario); }
};

}  // namespace

TEST_CASE("All alive and quiet: no alarm, message ok", "[monitor][health]") {
  Fixture f;
  auto h = f.make().evaluate(all_alive());
  CHECK(h.alarms == 0u);
  CHECK(h.message == "ok");
  CHECK(h.vehicle_id == f.params.vehicle_id);
  CHECK_FALSE(h.effectiveness_estimate);  // no telemetry yet: no Ê, never a made-up one
}

TEST_CASE("Liveliness alarms follow the DDS statuses", "[monitor][health]") {
  Fixture f;
  auto e = f.make();
  Liveliness l = all_alive();
  l.controller_alive = false;
  CHECK(e.evaluate(l).alarms == dds::kAlarmControllerLost);
  l = all_alive();
  l.plant_alive = false;
  CHECK(e.evaluate(l).alarms == dds::kAlarmPlantLost);
  l = all_alive();
  l.deadline_misses = 1;
  const auto h = e.evaluate(l);
  CHECK(h.alarms == dds::kAlarmDeadlineMissed);
  CHECK(h.deadline_misses == 1u);
  l = all_alive();
  l.rejected = 1;
  CHECK(e.evaluate(l).alarms == dds::kAlarmNonFinite);
}

TEST_CASE("Tracking alarm: trips just above alarm_position_error_m, not at or below it", "[monitor][health]") {
  Fixture f;
  auto e = f.make();
  const double bound = f.params.alarm_position_error_m;
  e.observe(position_error(bound));
  CHECK((e.evaluate(all_alive()).alarms & dds::kAlarmTracking) == 0u);
  e.observe(position_error(bound * 1.01));
  const auto h = e.evaluate(all_alive());
  CHECK(h.alarms == dds::kAlarmTracking);
  CHECK(h.message.find("position error") != std::string::npos);
  e.observe(position_error(0.0));  // recovered: the alarm clears
  CHECK(e.evaluate(all_alive()).alarms == 0u);
}

TEST_CASE("Saturation alarm: over the share of a 1 s window, not at it", "[monitor][health]") {
  Fixture f;
  f.params.alarm_saturation_fraction = 0.5;
  const double umax = f.scenario.thrusters.umax_n;
  {
    auto e = f.make();
    for (int k = 0; k < 100; ++k) e.observe(saturated(k * 0.01, 4, umax));  // 4 of 8: exactly 50 %
    CHECK(e.saturation_share() == Approx(0.5));
    CHECK((e.evaluate(all_alive()).alarms & dds::kAlarmSaturation) == 0u);
  }
  {
    auto e = f.make();
    for (int k = 0; k < 100; ++k) e.observe(saturated(k * 0.01, 5, umax));  // 5 of 8
    CHECK((e.evaluate(all_alive()).alarms & dds::kAlarmSaturation) != 0u);
  }
  {
    // Saturation older than the 1 s window is forgotten.
    auto e = f.make();
    for (int k = 0; k < 100; ++k) e.observe(saturated(k * 0.01, 8, umax));
    for (int k = 0; k < 150; ++k) e.observe(saturated(2.0 + k * 0.01, 0, umax));
    CHECK(e.saturation_share() == 0.0);
    CHECK((e.evaluate(all_alive()).alarms & dds::kAlarmSaturation) == 0u);
  }
  {
    // Just below ±umax is not saturated.
    auto e = f.make();
    for (int k = 0; k < 100; ++k) e.observe(saturated(k * 0.01, 8, umax - 1e-3));
    CHECK(e.saturation_share() == 0.0);
  }
}

TEST_CASE("Failsafe alarm from the controller's or the plant's flag", "[monitor][health]") {
  Fixture f;
  {
    auto e = f.make();
    auto s = position_error(0.0);
    s.timing.zero_thrust_failsafe = true;
    e.observe(s);
    CHECK(e.evaluate(all_alive()).alarms == dds::kAlarmFailsafe);
    s.timing.zero_thrust_failsafe = false;
    e.observe(s);
    CHECK(e.evaluate(all_alive()).alarms == 0u);
  }
  {
    auto e = f.make();
    auto t = saturated(0.0, 0, 1.0);
    t.failsafe = true;
    e.observe(t);
    CHECK(e.evaluate(all_alive()).alarms == dds::kAlarmFailsafe);
  }
}

TEST_CASE("Clock-skew alarm from the controller's flag, naming the offset and the fix", "[monitor][health]") {
  Fixture f;
  auto e = f.make();
  auto s = position_error(0.0);
  s.timing.state_clock_offset_s = -0.5;
  e.observe(s);
  CHECK(e.evaluate(all_alive()).alarms == 0u);  // an offset alone is not an alarm: the controller judges it
  s.timing.clock_skew = true;
  e.observe(s);
  const dds::HealthSample h = e.evaluate(all_alive());
  CHECK(h.alarms == dds::kAlarmClockSkew);
  CHECK(h.message.find("clock skew -0.500 s") != std::string::npos);
  CHECK(h.message.find("chrony or PTP") != std::string::npos);
  CHECK(h.message.size() <= dds::kHealthMessageMax);
  CHECK(dds::alarm_names(h.alarms) == "clock-skew");
}

namespace {
/// 3 s of telemetry at 100 Hz, every thruster commanded 50 N; fill sets what the sample reports.
template <class Fill>
void feed_telemetry(HealthEvaluator& e, Fill&& fill) {
  for (int k = 0; k < 300; ++k) {
    dds::ThrusterStatusSample s;
    s.sim_time = k * 0.01;
    s.commanded.setConstant(50.0);
    fill(s);
    e.observe(s);
  }
}
}  // namespace

TEST_CASE("Ê comes with the first telemetry: a dead thruster is seen below 1, a healthy one at 1", "[monitor][health]") {
  Fixture f;
  auto e = f.make();
  feed_telemetry(e, [](dds::ThrusterStatusSample& s) {
    s.thrust = s.commanded;
    (*s.thrust)(5) = 0.0;  // T6 delivers nothing, as the device reports it
  });
  const auto h = e.evaluate(all_alive());
  REQUIRE(h.effectiveness_estimate);
  CHECK((*h.effectiveness_estimate)(5) < 0.2);
  CHECK((*h.effectiveness_estimate)(0) > 0.9);
}

TEST_CASE("Ê is estimated from the device's reported thrust, never from emulator ground truth", "[monitor][health]") {
  Fixture f;
  auto e = f.make();
  feed_telemetry(e, [](dds::ThrusterStatusSample& s) {
    s.applied = Vec8::Zero();  // ground truth says dead; the device reports nothing it delivered
    s.effectiveness = Vec8::Zero();
  });
  CHECK_FALSE(e.evaluate(all_alive()).effectiveness_estimate);
}

TEST_CASE("Unreachable alarm from the controller's rank guard, naming the axes given up", "[monitor][health]") {
  Fixture f;
  auto e = f.make();
  auto s = position_error(0.0);
  s.unreachable_axes = (1u << 1) | (1u << 5);  // sway and yaw
  e.observe(s);
  const auto h = e.evaluate(all_alive());
  CHECK(h.alarms == dds::kAlarmUnreachable);
  CHECK(h.message == "reference unreachable: y+yaw given up");
  CHECK(dds::alarm_names(h.alarms) == "unreachable");
  s.unreachable_axes = 0;
  e.observe(s);
  CHECK(e.evaluate(all_alive()).alarms == 0u);
}

TEST_CASE("Unreachable alarm from the controller's authority check, naming the axes short", "[monitor][health]") {
  Fixture f;
  auto e = f.make();
  auto s = position_error(0.0);
  s.short_axes = (1u << 2) | (1u << 3) | (1u << 4);  // depth, roll and pitch: the vertical four are too weak
  e.observe(s);
  auto h = e.evaluate(all_alive());
  CHECK(h.alarms == dds::kAlarmUnreachable);
  CHECK(h.message == "reference unreachable: too little authority on z+roll+pitch");
  // Both verdicts at once: each named.
  s.unreachable_axes = 1u << 5;
  e.observe(s);
  h = e.evaluate(all_alive());
  CHECK(h.message == "reference unreachable: yaw given up, too little authority on z+roll+pitch");
  // Active FTC gives up those no command delivers even alone.
  s.unreachable_axes = 0;
  s.given_up_axes = 1u << 2;
  e.observe(s);
  CHECK(e.evaluate(all_alive()).message == "reference unreachable: too little authority on z+roll+pitch (z given up)");
  // Many alarms at once outgrow the 128 bytes HealthStatus carries: the evaluator cuts the message itself, marked,
  // so the sample it streams to topics/ is the one published and recorded.
  s.eta_err << 0.743, 0, 0, 0, 0, 0;
  s.unreachable_axes = 1u << 5;
  s.timing.clock_skew = true;
  s.timing.state_clock_offset_s = 0.25;
  Liveliness l = all_alive();
  l.plant_alive = false;
  l.deadline_misses = 6;
  e.observe(s);
  const std::string long_message = e.evaluate(l).message;
  INFO(long_message);
  CHECK(long_message.size() <= dds::kHealthMessageMax);
  CHECK(long_message.rfind("…") == long_message.size() - std::string("…").size());
  CHECK(long_message.rfind("plant lost; 6 deadline misses; position error 0.743 m", 0) == 0);
  s = position_error(0.0);
  s.short_axes = (1u << 2) | (1u << 3) | (1u << 4);
  s.given_up_axes = 0;
  s.short_axes = 0;
  e.observe(s);
  CHECK(e.evaluate(all_alive()).alarms == 0u);
}
