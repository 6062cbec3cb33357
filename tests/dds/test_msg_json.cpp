// JSON of the IDL types, from the one description (msg_json.hpp): no DDS entity is created.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>

#include "auv/dds/msg_json.hpp"
#include "auv/io/json.hpp"

using namespace auv;
using namespace auv::dds;

namespace {

io::json::Value parsed(const std::string& text) {
  std::string error;
  const auto v = io::json::parse(text, &error);
  INFO(text << " : " << error);
  REQUIRE(v);
  return *v;
}

ThrusterStatusSample bridge_status() {
  ThrusterStatusSample s;
  s.vehicle_id = 7;
  s.seq = 18446744073709551615ull;  // beyond a double's 53 bits: must come back exactly
  s.sim_time = 0.1 + 0.2;           // 0.30000000000000004: shortest round trip, not "0.3"
  for (int i = 0; i < kThrusters; ++i) s.commanded[i] = -150.0 + 37.123456789 * i;
  s.thrust = s.commanded * 0.5;
  s.rpm.reset();  // a device without RPM: null, never zeros
  s.thruster_alive = std::array<bool, kThrusters>{true, false, true, true, true, true, true, true};
  s.fault_code[3] = 4000000000u;
  s.device_state = DeviceState::kFailsafe;
  s.failsafe = true;
  s.commands_rejected = 12;
  s.stamp_ns = 1765800000123456789;
  return s;
}

}  // namespace

TEST_CASE("a sample's JSON reads back to the same sample, integers and doubles exactly", "[dds][json]") {
  const ThrusterStatusSample s = bridge_status();
  const std::string text = to_json<auv_msgs_ThrusterStatus>(s);
  CHECK(text.find("\"seq\":18446744073709551615") != std::string::npos);
  CHECK(text.find("\"sim_time\":0.30000000000000004") != std::string::npos);
  CHECK(text.find("\"rpm\":null") != std::string::npos);
  CHECK(text.find("\"device_state\":\"failsafe\"") != std::string::npos);
  CHECK(text.find("\"thruster_alive\":[true,false,true") != std::string::npos);
  std::string why;
  const auto back = from_json<auv_msgs_ThrusterStatus>(parsed(text), &why);
  INFO(why);
  REQUIRE(back);
  CHECK(back->seq == s.seq);
  CHECK(back->stamp_ns == s.stamp_ns);
  CHECK(back->sim_time == s.sim_time);
  CHECK(back->commanded == s.commanded);
  REQUIRE(back->thrust);
  CHECK(*back->thrust == *s.thrust);
  CHECK_FALSE(back->rpm);
  CHECK_FALSE(back->applied);
  CHECK(back->fault_code == s.fault_code);
  CHECK(to_json<auv_msgs_ThrusterStatus>(*back) == text);
}

TEST_CASE("every recorded type's JSON reads back unchanged", "[dds][json]") {
  HealthSample h;
  h.vehicle_id = 1;
  h.message = "controller lost: \"quoted\"\tand a tab";
  h.alarms = 5;
  h.effectiveness_estimate = Vec8::Constant(0.83);
  std::string why;
  const std::string ht = to_json<auv_msgs_HealthStatus>(h);
  const auto hb = from_json<auv_msgs_HealthStatus>(parsed(ht), &why);
  REQUIRE(hb);
  CHECK(hb->message == h.message);
  CHECK(to_json<auv_msgs_HealthStatus>(*hb) == ht);

  FaultSample f;
  f.vehicle_id = 1;
  f.event_id = 2;
  f.timeline_size = 2;
  f.event.thruster = 3;
  f.event.kind = FaultKind::kEffectiveness;
  f.event.value = 0.83;
  f.event.start_s = 20.0;
  const std::string ft = to_json<auv_msgs_FaultCommand>(f);
  const auto fb = from_json<auv_msgs_FaultCommand>(parsed(ft), &why);
  REQUIRE(fb);
  CHECK(to_json<auv_msgs_FaultCommand>(*fb) == ft);
}

TEST_CASE("JSON that is not what the description says is refused with the field named", "[dds][json]") {
  std::string text = to_json<auv_msgs_ThrusterStatus>(bridge_status());
  std::string why;
  SECTION("a missing field") {
    const auto at = text.find("\"failsafe\":true,");
    text.erase(at, std::string("\"failsafe\":true,").size());
    CHECK_FALSE(from_json<auv_msgs_ThrusterStatus>(parsed(text), &why));
    CHECK(why == "ThrusterStatus: no field failsafe");
  }
  SECTION("an array of the wrong size") {
    const auto at = text.find("\"fault_code\":[");
    text.insert(at + std::string("\"fault_code\":[").size(), "0,");
    CHECK_FALSE(from_json<auv_msgs_ThrusterStatus>(parsed(text), &why));
    CHECK(why == "ThrusterStatus: fault_code has the wrong type or size");
  }
  SECTION("an unknown enum name") {
    const auto at = text.find("\"failsafe\",");
    text.replace(at, std::string("\"failsafe\"").size(), "\"exploded\"");
    CHECK_FALSE(from_json<auv_msgs_ThrusterStatus>(parsed(text), &why));
    CHECK(why == "ThrusterStatus: device_state has the wrong type or size");
  }
  SECTION("a non-finite number where the table asks for a finite one") {
    const auto at = text.find("\"sim_time\":0.30000000000000004");
    text.replace(at, std::string("\"sim_time\":0.30000000000000004").size(), "\"sim_time\":null");
    CHECK_FALSE(from_json<auv_msgs_ThrusterStatus>(parsed(text), &why));
    CHECK(why == "ThrusterStatus: sim_time is not finite");
  }
  SECTION("a fraction where an integer belongs") {
    const auto at = text.find("\"commands_rejected\":12");
    text.replace(at, std::string("\"commands_rejected\":12").size(), "\"commands_rejected\":12.5");
    CHECK_FALSE(from_json<auv_msgs_ThrusterStatus>(parsed(text), &why));
    CHECK(why == "ThrusterStatus: commands_rejected has the wrong type or size");
  }
}

TEST_CASE("the JSON Schema of a type lists every field of its description, typed", "[dds][json]") {
  const io::json::Value schema = parsed(json_schema<auv_msgs_ThrusterStatus>());
  REQUIRE(schema.get("title"));
  CHECK(schema.get("title")->string == "auv_msgs::ThrusterStatus");
  const io::json::Value* props = schema.get("properties");
  REQUIRE(props);
  std::size_t fields = 0;
  for_each_field<auv_msgs_ThrusterStatus>([&](const auto&) { ++fields; });
  CHECK(props->object.size() == fields);
  REQUIRE(schema.get("required"));
  CHECK(schema.get("required")->array.size() == fields);
  const io::json::Value* rpm = props->get("rpm");
  REQUIRE(rpm);
  REQUIRE(rpm->get("type"));
  CHECK(rpm->get("type")->array.size() == 2);  // ["array", "null"]: optional
  CHECK(rpm->get("minItems")->number == kThrusters);
  CHECK(rpm->get("description")->string == "unit: rev/min");
  const io::json::Value* state = props->get("device_state");
  REQUIRE(state->get("enum"));
  CHECK(state->get("enum")->array.size() == static_cast<std::size_t>(EnumNames<DeviceState>::kCount));
  CHECK(props->get("seq")->get("type")->string == "integer");
  CHECK(props->get("failsafe")->get("type")->string == "boolean");
}
