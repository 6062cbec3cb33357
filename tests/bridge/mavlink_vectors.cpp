// The C++ half of the MAVLink peer test (tests/bridge/peer/run_peer.sh): frames our encoder makes,
// for node-mavlink to decode, and the check of the frames node-mavlink encodes. The values are
// listed once, here; `write` exports them as JSON for the peer.
//   mavlink_vectors write OURS.bin VECTORS.json CALIBRATION.yaml   our frames + what they hold
//   mavlink_vectors check THEIRS.bin                               decode the peer's frames
// Exit status: 0 when every frame is as expected, 1 otherwise (each difference printed), 2 usage.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "auv/core/thruster_curve.hpp"
#include "auv/io/calibration.hpp"
#include "auv/bridge/mavlink.hpp"

namespace mav = auv::bridge::mavlink;

namespace {

/// One frame of a test vector: a message and its sender's header.
struct Vector {
  mav::Message msg;
  std::uint8_t sysid, compid, seq;
};

/// Frame bytes of a vector (our encoder).
mav::EncodedFrame encode(const Vector& v) {
  return std::visit([&](const auto& m) { return mav::encode(m, v.sysid, v.compid, v.seq); }, v.msg);
}

/// What the bridge will send: the companion computer's HEARTBEAT, thrusts through the T200
/// calibration as RC_CHANNELS_OVERRIDE (truncated and with extensions), actuator controls.
std::vector<Vector> ours(const auv::Calibration& cal) {
  const std::uint8_t sys = 1, comp = 191;  // MAV_COMP_ID_ONBOARD_COMPUTER
  mav::Heartbeat hb;
  hb.type = 18;       // MAV_TYPE_ONBOARD_CONTROLLER
  hb.autopilot = 8;   // MAV_AUTOPILOT_INVALID
  hb.system_status = 4;
  hb.custom_mode = 0xDEADBEEF;
  const double thrust[8] = {-30.0, -5.0, 0.0, 0.3, 5.0, 20.0, 45.0, 60.0};
  mav::RcChannelsOverride rc;
  rc.target_system = 1;
  rc.target_component = 1;
  for (std::size_t i = 0; i < 8; ++i)
    rc.chan_raw[i] = static_cast<std::uint16_t>(std::lround(auv::thrust_to_pwm(cal.thrusters[i], thrust[i])));
  mav::RcChannelsOverride rc_ext = rc;
  for (std::size_t i = 8; i < 18; ++i) rc_ext.chan_raw[i] = static_cast<std::uint16_t>(1100 + 37 * i);
  rc_ext.chan_raw[17] = mav::RcChannelsOverride::kRelease9to18;
  mav::SetActuatorControlTarget act;
  act.time_usec = 1234567890123456ULL;
  act.target_system = 1;
  act.target_component = 1;
  for (std::size_t i = 0; i < 8; ++i) {
    const auto& c = cal.thrusters[i];
    const double us = auv::thrust_to_pwm(c, thrust[i]);
    act.controls[i] = static_cast<float>(auv::pwm_to_normalised(c, us));
  }
  mav::ServoOutputRaw servo;  // ports and extensions zero: 20 bytes on the wire
  servo.time_usec = 4000000000u;
  for (std::size_t i = 0; i < 8; ++i) servo.servo_raw[i] = rc.chan_raw[i];
  return {{hb, sys, comp, 0}, {rc, sys, comp, 1}, {rc_ext, sys, comp, 2}, {act, sys, comp, 3}, {servo, sys, comp, 4},
          {hb, sys, comp, 255}};
}

/// What an ArduSub autopilot answers: its HEARTBEAT and SERVO_OUTPUT_RAW (both ports), as
/// node-mavlink encodes them; and the two commands, for our decoder.
std::vector<Vector> theirs() {
  const std::uint8_t sys = 1, comp = 1;  // MAV_COMP_ID_AUTOPILOT1
  mav::Heartbeat hb;
  hb.type = 12;        // MAV_TYPE_SUBMARINE
  hb.autopilot = 3;    // MAV_AUTOPILOT_ARDUPILOTMEGA
  hb.base_mode = 0x81; // armed, custom mode
  hb.custom_mode = 19; // MANUAL
  hb.system_status = 4;
  mav::ServoOutputRaw main_port;
  main_port.time_usec = 123456789;
  for (std::size_t i = 0; i < 8; ++i) main_port.servo_raw[i] = static_cast<std::uint16_t>(1100 + 100 * i);
  mav::ServoOutputRaw aux = main_port;
  aux.port = 1;
  for (std::size_t i = 8; i < 16; ++i) aux.servo_raw[i] = static_cast<std::uint16_t>(1500 + i);
  mav::RcChannelsOverride rc;
  rc.chan_raw[0] = 1234;
  rc.target_system = 7;
  mav::SetActuatorControlTarget act;
  act.time_usec = 9007199254740991ULL;  // 2^53 − 1: the largest exact JavaScript number
  act.controls = {-1.0f, -0.5f, 0.0f, 0.25f, 0.333333343f, 0.75f, 1.0f, 1e-7f};
  act.group_mlx = 2;
  return {{hb, sys, comp, 10}, {main_port, sys, comp, 11}, {aux, sys, comp, 12}, {rc, 255, 190, 13}, {act, sys, comp, 14}};
}

/// Writes a message's fields as JSON members, by their MAVLink names.
struct JsonFields {
  std::ostream& out;
  bool first = true;
  void name(const char* n) {
    out << (first ? "" : ", ") << '"' << n << "\": ";
    first = false;
  }
  void value(float f) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(f));
    out << buf;
  }
  template <class T>
  void value(T v) { out << static_cast<std::uint64_t>(v); }
  template <class T>
  void field(const char* n, const T& v, bool = false) {
    name(n);
    value(v);
  }
  template <class T, std::size_t N>
  void field(const char* n, const std::array<T, N>& v, bool = false) {
    name(n);
    out << '[';
    for (std::size_t i = 0; i < N; ++i) {
      if (i) out << ", ";
      value(v[i]);
    }
    out << ']';
  }
};

void write_json(std::ostream& out, const char* key, const std::vector<Vector>& vs) {
  out << "  \"" << key << "\": [\n";
  for (std::size_t i = 0; i < vs.size(); ++i) {
    const Vector& v = vs[i];
    std::visit(
        [&](const auto& m) {
          using M = std::decay_t<decltype(m)>;
          out << "    {\"msgid\": " << M::kId << ", \"name\": \"" << M::kName << "\", \"sysid\": " << int{v.sysid}
              << ", \"compid\": " << int{v.compid} << ", \"seq\": " << int{v.seq}
              << ", \"len\": " << int{encode(v).bytes[1]} << ", \"fields\": {";
          JsonFields j{out};
          M::visit(j, m);
          out << "}}" << (i + 1 < vs.size() ? "," : "") << "\n";
        },
        v.msg);
  }
  out << "  ]";
}

int write(const std::string& bin, const std::string& json, const auv::Calibration& cal) {
  const std::vector<Vector> vs = ours(cal);
  std::ofstream b(bin, std::ios::binary);
  for (const Vector& v : vs) {
    const mav::EncodedFrame f = encode(v);
    b.write(reinterpret_cast<const char*>(f.data()), static_cast<std::streamsize>(f.size));
  }
  std::ofstream j(json);
  j << "{\n";
  write_json(j, "ours", vs);
  j << ",\n";
  write_json(j, "theirs", theirs());
  j << "\n}\n";
  if (!b || !j) {
    std::cerr << "mavlink_vectors: cannot write " << bin << " or " << json << "\n";
    return 1;
  }
  std::cout << "mavlink_vectors: wrote " << vs.size() << " frames to " << bin << "\n";
  return 0;
}

int check(const std::string& bin) {
  std::ifstream in(bin, std::ios::binary);
  const std::vector<char> raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (raw.empty()) {
    std::cerr << "mavlink_vectors: " << bin << " is empty or missing\n";
    return 1;
  }
  std::vector<mav::Frame> frames;
  mav::Parser parser;
  auto keep = [&](const mav::Frame& f) { frames.push_back(f); };
  parser.feed(reinterpret_cast<const std::uint8_t*>(raw.data()), raw.size(), keep);
  parser.end_of_input(keep);
  const std::vector<Vector> want = theirs();
  int bad = 0;
  auto expect = [&](bool ok, const std::string& what) {
    if (!ok) {
      std::cerr << "mavlink_vectors: " << what << "\n";
      ++bad;
    }
  };
  const mav::ParserStats& s = parser.stats();
  expect(s.bad_crc == 0 && s.unknown_id == 0 && s.truncated == 0 && s.garbage_bytes == 0 && s.bad_flags == 0,
         "parser refused bytes of the peer's file (bad CRC " + std::to_string(s.bad_crc) + ", unknown " +
             std::to_string(s.unknown_id) + ", truncated " + std::to_string(s.truncated) + ")");
  expect(frames.size() == want.size(),
         "decoded " + std::to_string(frames.size()) + " frames, the peer wrote " + std::to_string(want.size()));
  for (std::size_t i = 0; i < std::min(frames.size(), want.size()); ++i) {
    const mav::Frame& f = frames[i];
    const Vector& v = want[i];
    const mav::EncodedFrame ref = encode(v);
    const std::string at = "frame " + std::to_string(i) + ": ";
    expect(f.header.sysid == v.sysid && f.header.compid == v.compid && f.header.seq == v.seq,
           at + "header sysid/compid/seq differ");
    expect(f.len == ref.bytes[1], at + "payload length " + std::to_string(f.len) + ", ours truncates to " +
                                      std::to_string(ref.bytes[1]));
    const std::optional<mav::Message> m = mav::decode(f);
    expect(m.has_value() && m->index() == v.msg.index(), at + "not the message the peer was given");
    if (!m || m->index() != v.msg.index()) continue;
    // Equal fields ⇔ equal frames from the same header (floats compared bit for bit).
    const mav::EncodedFrame again = encode(Vector{*m, v.sysid, v.compid, v.seq});
    expect(again.size == ref.size && std::equal(ref.data(), ref.data() + ref.size, again.data()),
           at + "decoded values differ from the ones the peer was given");
  }
  std::cout << "mavlink_vectors: " << frames.size() << " peer frames decoded, " << bad << " problems\n";
  return bad == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> a(argv + 1, argv + argc);
  const char* usage = "usage: mavlink_vectors write OURS.bin VECTORS.json CALIBRATION.yaml | check THEIRS.bin\n";
  if (a.size() == 1 && (a[0] == "-h" || a[0] == "--help")) {
    std::cout << usage;
    return 0;
  }
  try {
    if (a.size() == 4 && a[0] == "write") return write(a[1], a[2], auv::io::load_calibration(a[3]));
    if (a.size() == 2 && a[0] == "check") return check(a[1]);
  } catch (const std::exception& e) {
    std::cerr << "mavlink_vectors: " << e.what() << "\n";
    return 1;
  }
  std::cerr << usage;
  return 2;
}
