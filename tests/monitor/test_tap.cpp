// auv-tap: the line format of each topic (from the message descriptions), `list` printing the QoS the
// writers really offer (from DCPSPublication), and `echo` giving up with exit 3 when nothing arrives.
#include <catch2/catch.hpp>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>

#include "auv/dds/dds.hpp"
#include "auv/dds/conversion.hpp"
#include "sample_format.hpp"
#include "tap.hpp"

using namespace std::chrono_literals;
using namespace auv;

namespace {

// Domains of these tests (outside the dds tests' 1..190 and the stack's 201, 211..217).
constexpr int kListDomain = 223;
constexpr int kEchoDomain = 224;

// What fn wrote to a FILE*.
template <class F>
std::string capture(F&& fn, int* status = nullptr) {
  std::FILE* f = std::tmpfile();
  REQUIRE(f);
  const int rc = fn(f);
  if (status) *status = rc;
  std::rewind(f);
  std::string out;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) out.append(buf, n);
  std::fclose(f);
  return out;
}

std::string line_of(const std::string& text, const std::string& start) {
  const auto at = text.find("\n" + start);
  if (at == std::string::npos) return {};
  const auto end = text.find('\n', at + 1);
  return text.substr(at + 1, end - at - 1);
}

}  // namespace

TEST_CASE("tap formats a fault command as the stack test expects", "[monitor][tap]") {
  dds::FaultSample f;
  f.vehicle_id = 7;
  f.event_id = 1;
  f.timeline_size = 1;
  f.event.thruster = 2;
  f.event.kind = FaultKind::kStuck;
  f.event.value = 5;
  f.event.start_s = 3;
  f.event.duration_s = 4;
  f.event.announced = false;
  auto m = dds::to_msg(f);
  REQUIRE(m);
  CHECK(tap::format_sample(*m) ==
        "FaultCommand vid=7 event=1/1 thruster=2 kind=stuck value=5 start=3 ramp=0 duration=4 period=1 announced=false");
  m->thruster = 0;
  CHECK(tap::format_sample(*m).find(" thruster=all ") != std::string::npos);
}

TEST_CASE("tap shows raw wire values and marks what the stack would refuse", "[monitor][tap]") {
  dds::CommandSample c;
  c.vehicle_id = 1;
  c.seq = 12;
  c.state_seq = 11;
  c.u.setConstant(150.0);
  c.saturated[0] = true;
  auto m = dds::to_msg(c);
  CHECK(tap::format_sample(m) ==
        "ThrusterCommand vid=1 seq=12 state_seq=11 u=[150,150,150,150,150,150,150,150] sat=[10000000] mode=apism "
        "status=ok age=n/a");
  const std::int32_t bad_mode = 9;
  std::memcpy(&m.mode, &bad_mode, sizeof bad_mode);  // as it could arrive off the wire
  const std::string line = tap::format_sample(m);
  CHECK(line.find(" mode=?9 ") != std::string::npos);
  CHECK(line.find(" INVALID(ThrusterCommand: unknown mode 9)") != std::string::npos);
}

TEST_CASE("tap names alarm bits, absent values and the loop overruns", "[monitor][tap]") {
  dds::HealthSample h;
  h.vehicle_id = 1;
  h.seq = 3;
  h.alarms = dds::kAlarmControllerLost | dds::kAlarmDeadlineMissed;
  h.message = "controller lost";
  const std::string line = tap::format_sample(dds::to_msg(h));
  CHECK(line.find(" alarms=0x9[controller-lost,deadline] ") != std::string::npos);
  CHECK(line.find(" msg=\"controller lost\" ") != std::string::npos);
  CHECK(line.find(" E=n/a") != std::string::npos);
  CHECK(line.find(" age=n/a") != std::string::npos);  // stamp 0: unset, no made-up age
  CHECK(line.find("INVALID") == std::string::npos);

  dds::ControllerStatusSample s;
  s.timing.loop_overruns = 3;
  s.timing.deadline_misses = 2;
  const std::string cs = tap::format_sample(dds::to_msg(s));
  CHECK(cs.find(" loop_overruns=3") != std::string::npos);
  CHECK(cs.find(" deadline_misses=2 ") != std::string::npos);
}

TEST_CASE("tap formats thruster status, whose device fault codes are whole numbers", "[monitor][tap]") {
  // `auv-tap echo thruster_status` threw on its first sample: {:.4g} is a format error for integers.
  dds::ThrusterStatusSample s;
  s.vehicle_id = 1;
  s.seq = 4;
  s.fault_code[2] = 17;
  s.commanded(0) = 12.5;
  std::string line;
  REQUIRE_NOTHROW(line = tap::format_sample(dds::to_msg(s)));
  CHECK(line.find("[0,0,17,0,0,0,0,0]") != std::string::npos);
  CHECK(line.find("[12.5,0,0,0,0,0,0,0]") != std::string::npos);
  CHECK(line.find("INVALID") == std::string::npos);

  dds::ControllerStatusSample c;  // the clock estimate: a number when known, n/a before
  c.timing.state_clock_offset_s = -0.5;
  c.timing.clock_skew = true;
  const std::string cs = tap::format_sample(dds::to_msg(c));
  CHECK(cs.find("state_clock_offset_s=-0.5") != std::string::npos);
  CHECK(cs.find("clock_skew=true") != std::string::npos);
}

TEST_CASE("tap shows every described field", "[monitor][tap]") {
  // By construction: a field added to the IDL and its description shows up in auv-tap echo.
  const std::string line = tap::format_sample(auv_msgs_ControllerStatus{});
  dds::for_each_field<auv_msgs_ControllerStatus>([&](const auto& f) {
    CHECK(line.find(std::string(" ") + f.tap_label() + "=") != std::string::npos);
  });
}

TEST_CASE("tap list prints the QoS the writers offer, from discovery", "[monitor][tap][dds]") {
  // A writer with QoS the stack never uses: a profile-based list would print 30 ms / keep-last 1.
  dds::DomainParticipant writer_side(kListDomain);
  dds::Topic<auv_msgs_VehicleState> topic(writer_side, dds::kVehicleStateTopic);
  dds::Qos qos = dds::vehicle_state_qos(123ms);
  qos.keep_last(7);
  dds::DataWriter<auv_msgs_VehicleState> writer(writer_side, topic, qos);

  tap::Tap t(kListDomain);
  int status = -1;
  const std::string out =
      capture([&](std::FILE* f) { return t.list(5s, tap::TopicId::kVehicleState, f); }, &status);
  INFO(out);
  CHECK(status == 0);
  const std::string line = line_of(out, "auv_VehicleState ");
  CHECK(line.find("reliable, volatile, keep-last 7, deadline 123 ms, liveliness automatic 500 ms") != std::string::npos);
  // A topic without writers shows no made-up QoS.
  CHECK(line_of(out, "auv_HealthStatus ").find(" -") != std::string::npos);
}

TEST_CASE("tap echo with no writer stops after its timeout with exit 3", "[monitor][tap][dds]") {
  tap::Tap t(kEchoDomain);
  int status = -1;
  const auto start = std::chrono::steady_clock::now();
  const std::string out = capture(
      [&](std::FILE* f) { return t.echo(tap::TopicId::kControllerStatus, std::nullopt, std::nullopt, 300ms, f); },
      &status);
  const auto took = std::chrono::steady_clock::now() - start;
  CHECK(status == tap::kExitTimedOut);
  CHECK(out.empty());
  CHECK(took >= 300ms);
  CHECK(took < 5s);
}
