// Pure conversion tests: no DDS entity is created.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>

#include "auv/dds/conversion.hpp"

using namespace auv::dds;

namespace {
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Puts an out-of-range integer into a C enum field the way the wire deserializer can.
template <class E>
void set_raw(E& field, std::int32_t value) {
  static_assert(sizeof(E) == sizeof value, "idlc enums are 32-bit");
  std::memcpy(&field, &value, sizeof value);
}

auv_msgs_FaultCommand good_fault() {
  auv_msgs_FaultCommand m{};
  m.vehicle_id = 1;
  m.event_id = 3;
  m.thruster = 2;
  m.kind = auv_msgs_EFFECTIVENESS;
  m.value = 0.4;
  m.start_s = 5.0;
  m.period_s = 1.0;
  m.announced = true;
  return m;
}
}  // namespace

TEST_CASE("VehicleState round-trips and rejects NaN and Inf", "[dds][conversion]") {
  auv::VehicleState s;
  s.t = 1.5;
  for (int i = 0; i < 6; ++i) {
    s.eta[i] = 0.1 * i;
    s.nu[i] = -0.2 * i;
  }
  auto m = to_msg(s, 4, 42, 123456789, 7);
  CHECK(m.source_id == 7);
  CHECK(m.vehicle_id == 4);
  CHECK(m.seq == 42);
  CHECK(m.stamp_ns == 123456789);
  std::string why;
  auto back = from_msg(m, &why);
  REQUIRE(back);
  CHECK(back->state.t == 1.5);
  CHECK(back->state.eta == s.eta);
  CHECK(back->state.nu == s.nu);
  CHECK(back->seq == 42);

  auto bad = m;
  bad.eta[3] = kNan;
  CHECK_FALSE(from_msg(bad, &why));
  CHECK(why.find("eta") != std::string::npos);
  bad = m;
  bad.nu[0] = kInf;
  CHECK_FALSE(from_msg(bad, &why));
  CHECK(why.find("nu") != std::string::npos);
  bad = m;
  bad.sim_time = -kInf;
  CHECK_FALSE(from_msg(bad));  // reason is optional
}

TEST_CASE("ThrusterCommand from a ControlOutput, bad thrust or enums rejected", "[dds][conversion]") {
  auv::ControlOutput out;
  for (int i = 0; i < 8; ++i) out.u[i] = 10.0 * i;
  out.clipped[7] = true;
  out.status = auv::ControlStatus::kSingularAttitude;
  auto m = to_command_msg(out, auv::ControllerMode::kApismPaper, 2, 9, 8, 4242);
  CHECK(m.state_seq == 8);
  CHECK(m.stamp_ns == 4242);  // the publication time, so a command's age can be judged from a recording
  CHECK(m.mode == auv_msgs_APISM_PAPER);
  CHECK(m.status == auv_msgs_STATUS_SINGULAR_ATTITUDE);
  CHECK(m.saturated[7]);
  CHECK_FALSE(m.saturated[0]);
  auto back = from_msg(m);
  REQUIRE(back);
  CHECK(back->u == out.u);
  CHECK(back->status == auv::ControlStatus::kSingularAttitude);
  CHECK(back->mode == auv::ControllerMode::kApismPaper);
  CHECK(back->stamp_ns == 4242);

  std::string why;
  auto bad = m;
  bad.u[1] = kNan;
  CHECK_FALSE(from_msg(bad, &why));
  CHECK(why.find("not finite") != std::string::npos);
  bad = m;
  set_raw(bad.mode, 5);
  CHECK_FALSE(from_msg(bad, &why));
  CHECK(why.find("mode") != std::string::npos);
  bad = m;
  set_raw(bad.status, -1);
  CHECK_FALSE(from_msg(bad, &why));
  CHECK(why.find("status") != std::string::npos);
}

TEST_CASE("FaultCommand validates thruster id, kind, numbers and effectiveness", "[dds][conversion]") {
  std::string why;
  auto ok = from_msg(good_fault(), &why);
  REQUIRE(ok);
  CHECK(ok->event_id == 3);
  CHECK(ok->event.thruster == 2);
  CHECK(ok->event.kind == auv::FaultKind::kEffectiveness);
  CHECK(ok->event.value == 0.4);

  for (int id : {-1, 9, 100}) {
    auto m = good_fault();
    m.thruster = id;
    CHECK_FALSE(from_msg(m, &why));
    CHECK(why.find("thruster") != std::string::npos);
  }
  for (int id : {0, 1, 8}) {
    auto m = good_fault();
    m.thruster = id;
    CHECK(from_msg(m));
  }
  auto m = good_fault();
  set_raw(m.kind, 7);
  CHECK_FALSE(from_msg(m, &why));
  CHECK(why.find("kind") != std::string::npos);

  m = good_fault();
  m.value = 1.5;  // effectiveness above 1
  CHECK_FALSE(from_msg(m, &why));
  CHECK(why.find("effectiveness") != std::string::npos);
  m.value = -0.1;
  CHECK_FALSE(from_msg(m));

  m = good_fault();
  m.start_s = kNan;
  CHECK_FALSE(from_msg(m, &why));
  CHECK(why.find("finite") != std::string::npos);
  m = good_fault();
  m.ramp_s = kInf;
  CHECK_FALSE(from_msg(m));
}

TEST_CASE("FaultEvent to_msg refuses invalid events and round-trips valid ones", "[dds][conversion]") {
  FaultSample f;
  f.vehicle_id = 1;
  f.event_id = 11;
  f.event.thruster = 5;
  f.event.kind = auv::FaultKind::kBias;
  f.event.value = 20.0;
  f.event.duration_s = 3.0;
  f.event.announced = false;
  auto m = to_msg(f);
  REQUIRE(m);
  CHECK(m->kind == auv_msgs_BIAS);
  auto back = from_msg(*m);
  REQUIRE(back);
  CHECK(back->event.value == 20.0);
  CHECK(back->event.duration_s == 3.0);
  CHECK_FALSE(back->event.announced);

  std::string why;
  f.event.thruster = 9;
  CHECK_FALSE(to_msg(f, &why));
  CHECK_FALSE(why.empty());
  f.event.thruster = 1;
  f.event.value = kNan;
  CHECK_FALSE(to_msg(f));
}

TEST_CASE("ThrusterStatus rejects effectiveness outside [0,1] and non-finite values", "[dds][conversion]") {
  ThrusterStatusSample s;
  s.vehicle_id = 3;
  s.sim_time = 2.0;
  s.effectiveness = auv::Vec8::Ones();
  (*s.effectiveness)[2] = 0.25;
  s.applied = auv::Vec8::Zero();
  (*s.applied)[1] = 12.0;
  s.thrust = s.applied;
  s.device_state = auv::DeviceState::kFailsafe;
  s.failsafe = true;
  auto m = to_msg(s);
  CHECK(m.applied_valid);
  CHECK(m.effectiveness_valid);
  CHECK(m.thrust_valid);
  CHECK_FALSE(m.rpm_valid);
  CHECK(m.device_state == auv_msgs_DEVICE_FAILSAFE);
  auto back = from_msg(m);
  REQUIRE(back);
  CHECK(back->effectiveness == s.effectiveness);
  CHECK(back->thrust == s.thrust);
  CHECK_FALSE(back->rpm);
  CHECK(back->device_state == auv::DeviceState::kFailsafe);
  CHECK(back->failsafe);

  std::string why;
  auto bad = m;
  bad.effectiveness[0] = 1.01;
  CHECK_FALSE(from_msg(bad, &why));
  CHECK(why.find("[0, 1]") != std::string::npos);
  bad = m;
  bad.effectiveness[0] = kNan;
  CHECK_FALSE(from_msg(bad));
  bad = m;
  bad.applied[4] = kInf;
  CHECK_FALSE(from_msg(bad));
  bad = m;
  bad.thrust[4] = kNan;
  CHECK_FALSE(from_msg(bad));
  bad = m;
  set_raw(bad.device_state, 9);
  CHECK_FALSE(from_msg(bad, &why));
  CHECK(why.find("device_state") != std::string::npos);
}

TEST_CASE("ThrusterStatus from a bridge carries measurements and no ground truth", "[dds][conversion]") {
  ThrusterStatusSample s;  // what a hardware bridge fills: no applied, no effectiveness
  s.vehicle_id = 1;
  s.commanded = auv::Vec8::Constant(20.0);
  s.thrust = auv::Vec8::Constant(19.5);
  s.rpm = auv::Vec8::Constant(1800.0);
  s.current = auv::Vec8::Constant(3.25);
  s.thruster_alive = std::array<bool, auv::kThrusters>{true, true, true, false, true, true, true, true};
  s.fault_code[3] = 17;
  s.device_state = auv::DeviceState::kRunning;
  auto m = to_msg(s);
  CHECK_FALSE(m.applied_valid);
  CHECK_FALSE(m.effectiveness_valid);
  CHECK(m.rpm_valid);
  CHECK(m.fault_code[3] == 17u);
  // Invalid ground truth is not read: garbage there is neither refused nor converted.
  m.effectiveness[0] = kNan;
  m.applied[0] = kInf;
  auto back = from_msg(m);
  REQUIRE(back);
  CHECK_FALSE(back->applied);
  CHECK_FALSE(back->effectiveness);
  CHECK(back->rpm == s.rpm);
  CHECK(back->current == s.current);
  CHECK(back->thruster_alive == s.thruster_alive);
  CHECK(back->fault_code == s.fault_code);
  m.rpm[2] = kNan;  // a valid measurement must be finite
  CHECK_FALSE(from_msg(m));
}

TEST_CASE("BridgeRequest round trip, an unknown request kind is refused", "[dds][conversion]") {
  BridgeRequestSample r;
  r.vehicle_id = 2;
  r.seq = 5;
  r.request = auv::BridgeRequestKind::kDisarm;
  r.stamp_ns = 99;
  r.requester = "launch.sh";
  auto m = to_msg(r);
  auto back = from_msg(m);
  REQUIRE(back);
  CHECK(back->request == auv::BridgeRequestKind::kDisarm);
  CHECK(back->requester == "launch.sh");
  std::string why;
  set_raw(m.request, 2);
  CHECK_FALSE(from_msg(m, &why));
  CHECK(why.find("request") != std::string::npos);
}

TEST_CASE("ControllerStatus from ControlOutput and timing, NaN rejected", "[dds][conversion]") {
  auv::ControlOutput out;
  out.eta_err[0] = 0.5;
  out.tau_reach[5] = -3.0;
  out.beta_hat = 0.7;
  ControllerTiming timing;
  timing.compute_time_ns = 12000;
  timing.deadline_misses = 2;
  timing.zero_thrust_failsafe = true;
  timing.loop_overruns = 4;  // loop periods overrun: its own field, not the deadline misses
  auto m = to_status_msg(out, timing, 1, 77, 3.25);
  CHECK(m.loop_overruns == 4);
  CHECK(m.seq == 77);
  CHECK(m.sim_time == 3.25);
  CHECK(m.compute_time_ns == 12000);
  CHECK(m.zero_thrust_failsafe);
  auto back = from_msg(m);
  REQUIRE(back);
  CHECK(back->eta_err == out.eta_err);
  CHECK(back->tau_reach == out.tau_reach);
  CHECK(back->timing.deadline_misses == 2);
  CHECK(back->timing.loop_overruns == 4);

  auto bad = m;
  bad.beta_hat = kNan;
  CHECK_FALSE(from_msg(bad));
  bad = m;
  bad.tau_nn[2] = kInf;
  CHECK_FALSE(from_msg(bad));
  bad = m;
  bad.period_max_ns = -1;
  std::string why;
  CHECK_FALSE(from_msg(bad, &why));
  CHECK(why == "ControllerStatus: period_max_ns is negative");  // the field is named, not "a number"
}

TEST_CASE("Enum names are written once and every IDL value has one", "[dds][conversion]") {
  CHECK(std::string(EnumNames<auv::ControlStatus>::name(auv::ControlStatus::kNoFreshState)) == "no-fresh-state");
  CHECK(std::string(EnumNames<auv::FaultKind>::name(auv::FaultKind::kStuck)) == auv::to_string(auv::FaultKind::kStuck));
  CHECK(alarm_names(kAlarmPlantLost | kAlarmFailsafe) == "plant-lost,failsafe");
  CHECK(alarm_names(0).empty());
  for (int i = 0; i < kAlarmCount; ++i) CHECK(alarm_names(1u << i) == kAlarmNames[i]);
  // An out-of-range status is refused by the table's enum check, naming the field.
  auto m = to_command_msg(auv::ControlOutput{}, auv::ControllerMode::kApism, 1, 1, 1, 1);
  set_raw(m.status, EnumNames<auv::ControlStatus>::kCount);
  std::string why;
  CHECK_FALSE(from_msg(m, &why));
  CHECK(why == "ThrusterCommand: unknown status 5");
}

TEST_CASE("HealthStatus: message bounded, effectiveness estimate validated", "[dds][conversion]") {
  HealthSample h;
  h.vehicle_id = 2;
  h.controller_alive = true;
  h.alarms = kAlarmPlantLost | kAlarmDeadlineMissed;
  h.message = std::string(300, 'x');
  h.effectiveness_estimate = auv::Vec8::Constant(0.5);
  auto m = to_msg(h);
  CHECK(std::strlen(m.message) == kHealthMessageMax);
  CHECK(m.effectiveness_valid);
  auto back = from_msg(m);
  REQUIRE(back);
  CHECK(back->message == std::string(kHealthMessageMax, 'x'));
  REQUIRE(back->effectiveness_estimate);
  CHECK(*back->effectiveness_estimate == auv::Vec8::Constant(0.5));
  CHECK(back->alarms == (kAlarmPlantLost | kAlarmDeadlineMissed));

  std::string why;
  auto bad = m;
  bad.effectiveness_estimate[3] = 2.0;
  CHECK_FALSE(from_msg(bad, &why));
  CHECK(why.find("[0, 1]") != std::string::npos);
  bad.effectiveness_estimate[3] = kNan;
  CHECK_FALSE(from_msg(bad));
  bad.effectiveness_valid = false;  // an invalid estimate is ignored, not converted
  auto ignored = from_msg(bad);
  REQUIRE(ignored);
  CHECK_FALSE(ignored->effectiveness_estimate);
  bad = m;
  std::memset(bad.message, 'y', sizeof bad.message);
  CHECK_FALSE(from_msg(bad, &why));
  CHECK(why.find("terminated") != std::string::npos);
}
