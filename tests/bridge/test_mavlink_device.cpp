// The MAVLink device over a loopback UDP pair (ephemeral ports), with our own codec playing the
// autopilot: the set-point messages, the 1 Hz HEARTBEAT and wrapping sequence numbers, the
// autopilot's HEARTBEAT timeout, SERVO_OUTPUT_RAW feedback and mismatch counting, the refusals
// (wrong source, bad CRC, replayed sequence), a byte-stream link, the config's rules, and no
// allocation in send() and poll().
#include <chrono>
#include <cmath>
#include <deque>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "auv/bridge/mavlink.hpp"
#include "auv/bridge/mavlink_device.hpp"
#include "auv/bridge/udp_link.hpp"
#include "auv/io/calibration.hpp"
#include "auv/io/config.hpp"

#include "../support/allocation_counter.hpp"

namespace mav = auv::bridge::mavlink;
using auv::bridge::MavlinkCommand;
using auv::bridge::MavlinkDeviceConfig;
using auv::bridge::ThrusterDevice;
using auv::bridge::UdpLink;
using auv::bridge::UdpLinkConfig;
using Catch::Matchers::Contains;
using Widths = std::array<double, auv::kThrusters>;

namespace {

constexpr std::int64_t kSecond = 1000000000;

const auv::Calibration& t200() {
  static const auv::Calibration c = auv::io::load_calibration(std::string(AUV_TEST_BRIDGE_CONFIG_DIR) + "/t200.yaml");
  return c;
}

/// The other end: an autopilot made of our own codec on a udpin link (it learns the device's port).
struct Autopilot {
  UdpLink link{UdpLinkConfig{"127.0.0.1:0", ""}};
  mav::Parser parser;
  std::uint8_t seq = 0;
  std::vector<mav::Frame> got;

  std::string address() const { return "127.0.0.1:" + std::to_string(link.local().port); }

  template <class M>
  mav::EncodedFrame frame(const M& m, std::uint8_t sysid = 1, std::uint8_t compid = 1) {
    return mav::encode(m, sysid, compid, seq++);
  }
  void send(const mav::EncodedFrame& f) { REQUIRE(link.write(f.data(), f.size)); }
  template <class M>
  void send(const M& m, std::uint8_t sysid = 1, std::uint8_t compid = 1) { send(frame(m, sysid, compid)); }

  /// Reads until `n` frames have arrived in all (2 s at most); false if they did not.
  bool receive(std::size_t n, std::chrono::milliseconds wait = std::chrono::seconds(2)) {
    const auto end = std::chrono::steady_clock::now() + wait;
    std::uint8_t buf[512];
    auto keep = [&](const mav::Frame& f) { got.push_back(f); };
    while (got.size() < n && std::chrono::steady_clock::now() < end) {
      const long r = link.read(buf, sizeof buf, 20000000);
      if (r <= 0) continue;
      parser.feed(buf, static_cast<std::size_t>(r), keep);
      parser.end_of_input(keep);
    }
    return got.size() >= n;
  }
  /// The frames received of message M, decoded.
  template <class M>
  std::vector<M> all() const {
    std::vector<M> out;
    for (const mav::Frame& f : got)
      if (auto m = mav::decode<M>(f)) out.push_back(*m);
    return out;
  }
};

std::unique_ptr<ThrusterDevice> device_for(Autopilot& ap, const MavlinkDeviceConfig& cfg = {}) {
  return auv::bridge::make_mavlink_device(cfg, t200(), std::make_unique<UdpLink>(UdpLinkConfig{"127.0.0.1:0", ap.address()}));
}

/// Polls (at simulated time now_ns) until pred() holds, 2 s of wall time at most.
template <class Pred>
bool poll_until(ThrusterDevice& d, std::int64_t now_ns, Pred pred) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (std::chrono::steady_clock::now() < end) {
    d.poll(now_ns, 20000000);
    if (pred()) return true;
  }
  return false;
}

/// Device and autopilot introduced: the device's first HEARTBEAT taught the autopilot its port.
struct Pair {
  Autopilot ap;
  std::unique_ptr<ThrusterDevice> dev;
  explicit Pair(const MavlinkDeviceConfig& cfg = {}) : dev(device_for(ap, cfg)) {
    dev->poll(0, 0);
    REQUIRE(ap.receive(1));
  }
  /// The autopilot reports these outputs (servo1..16 of port 0).
  void report(const std::array<std::uint16_t, 16>& servo, std::uint8_t port = 0) {
    mav::ServoOutputRaw s;
    s.servo_raw = servo;
    s.port = port;
    ap.send(s);
  }
};

std::array<std::uint16_t, 16> servos_of(const Widths& w) {
  std::array<std::uint16_t, 16> s{};
  for (std::size_t i = 0; i < w.size(); ++i) s[i] = static_cast<std::uint16_t>(std::lround(w[i]));
  return s;
}

const Widths kWidths = {1100, 1250.4, 1460, 1500, 1540, 1700.6, 1850, 1900};

}  // namespace

TEST_CASE("rc_override: one RC_CHANNELS_OVERRIDE per send, widths on each thruster's channel, the rest ignored",
          "[bridge][mavlink_device]") {
  MavlinkDeviceConfig cfg;
  cfg.channel = {3, 1, 2, 4, 9, 10, 11, 18};
  cfg.target_sysid = 7;
  cfg.target_compid = 2;
  Autopilot ap;
  auto dev = device_for(ap, cfg);
  CHECK_THAT(dev->describe(), Contains("mavlink rc_override over udp 127.0.0.1:") &&
                                Contains("-> " + ap.address() + " (sysid 1, autopilot 7/2)"));
  dev->poll(0, 0);  // its first HEARTBEAT
  REQUIRE(dev->send(Widths{1100, 1250.4, std::nan(""), 1500, 3000, 1700.6, 1850, 1000}, 0));
  REQUIRE(ap.receive(2));
  const mav::Frame& f = ap.got[1];
  CHECK(f.header.sysid == 1);
  CHECK(f.header.compid == 191);
  CHECK(f.header.seq == 1);  // after the HEARTBEAT's 0
  const auto rc = mav::decode<mav::RcChannelsOverride>(f);
  REQUIRE(rc);
  CHECK(rc->target_system == 7);
  CHECK(rc->target_component == 2);
  const std::array<std::uint16_t, 18> want = {
      1250, 1500 /* NaN: neutral */, 1100, 1500, 0xFFFF, 0xFFFF, 0xFFFF, 0xFFFF,  // chan5..8 unused: ignore
      1900 /* 3000 clamped to max_us */, 1701, 1850, 0, 0, 0, 0, 0, 0, 1100 /* 1000 clamped to min_us */};
  CHECK(rc->chan_raw == want);
  CHECK(dev->counters().frames_sent == 2);
}

TEST_CASE("actuator_target: SET_ACTUATOR_CONTROL_TARGET, group 0, controls through the calibration",
          "[bridge][mavlink_device]") {
  MavlinkDeviceConfig cfg;
  cfg.message = MavlinkCommand::kActuatorTarget;
  cfg.channel = {8, 7, 6, 5, 4, 3, 2, 1};
  Pair p(cfg);
  REQUIRE(p.dev->send(kWidths, 5 * kSecond));
  REQUIRE(p.ap.receive(2));
  const auto act = mav::decode<mav::SetActuatorControlTarget>(p.ap.got[1]);
  REQUIRE(act);
  CHECK(act->group_mlx == 0);
  CHECK(act->target_system == 1);
  CHECK(act->target_component == 1);
  CHECK(act->time_usec == 5000000);
  for (std::size_t i = 0; i < kWidths.size(); ++i) {
    const float want = static_cast<float>(auv::pwm_to_normalised(t200().thrusters[i], kWidths[i]));
    CHECK(act->controls[7 - i] == want);
  }
  CHECK(act->controls[0] == 1.0f);   // thruster 8 at max_us
  CHECK(act->controls[7] == -1.0f);  // thruster 1 at min_us
  CHECK(act->controls[4] == 0.0f);   // thruster 4 at neutral
}

TEST_CASE("HEARTBEAT at 1 Hz of the caller's clock, as an onboard controller, sequence numbers wrap",
          "[bridge][mavlink_device]") {
  Autopilot ap;
  auto dev = device_for(ap);
  for (int k = 0; k <= 50; ++k) dev->poll(k * kSecond / 10, 0);  // 0 .. 5 s every 100 ms
  dev->poll(6 * kSecond - 1, 0);                                 // just before the 7th
  REQUIRE(ap.receive(6));
  CHECK_FALSE(ap.receive(7, std::chrono::milliseconds(200)));
  const auto hbs = ap.all<mav::Heartbeat>();
  REQUIRE(hbs.size() == 6);
  CHECK(hbs[0].type == 18);
  CHECK(hbs[0].autopilot == 8);
  CHECK(hbs[0].system_status == 4);
  CHECK(hbs[0].mavlink_version == 3);
  // A late poll keeps the schedule: 6.7 s sends the 7th, and 7.0 s the 8th.
  dev->poll(6 * kSecond + 7 * kSecond / 10, 0);
  dev->poll(7 * kSecond, 0);
  REQUIRE(ap.receive(8));

  for (std::size_t k = 1; k <= 300; ++k) {
    REQUIRE(dev->send(kWidths, 7 * kSecond));
    if (k % 50 == 0) REQUIRE(ap.receive(8 + k));  // read as we go: the socket buffer holds a few hundred
  }
  for (std::size_t i = 1; i < ap.got.size(); ++i)
    REQUIRE(ap.got[i].header.seq == static_cast<std::uint8_t>(ap.got[i - 1].header.seq + 1));
  CHECK(ap.got.back().header.seq == static_cast<std::uint8_t>(307));
}

TEST_CASE("No autopilot HEARTBEAT for timeout_s: the device is not alive", "[bridge][mavlink_device]") {
  Pair p;
  CHECK_FALSE(p.dev->alive(0));  // never heard
  CHECK_FALSE(p.dev->feedback().last_heard_ns);
  mav::Heartbeat hb;
  hb.type = 12;  // MAV_TYPE_SUBMARINE
  hb.autopilot = 3;
  p.ap.send(hb);
  const std::int64_t t0 = 10 * kSecond;
  REQUIRE(poll_until(*p.dev, t0, [&] { return p.dev->counters().frames_received == 1; }));
  CHECK(p.dev->feedback().last_heard_ns == t0);
  CHECK(p.dev->alive(t0));
  CHECK(p.dev->alive(t0 + 3 * kSecond));
  CHECK_FALSE(p.dev->alive(t0 + 3 * kSecond + 1));

  SECTION("other messages do not keep it alive") {
    p.report(servos_of(kWidths));
    REQUIRE(poll_until(*p.dev, t0 + 2 * kSecond, [&] { return p.dev->counters().frames_received == 2; }));
    CHECK(p.dev->feedback().last_heard_ns == t0 + 2 * kSecond);
    CHECK_FALSE(p.dev->alive(t0 + 3 * kSecond + 1));
  }
  SECTION("a shorter timeout_s") {
    MavlinkDeviceConfig cfg;
    cfg.timeout_s = 0.5;
    Pair q(cfg);
    q.ap.send(hb);
    REQUIRE(poll_until(*q.dev, t0, [&] { return q.dev->alive(t0); }));
    CHECK(q.dev->alive(t0 + kSecond / 2));
    CHECK_FALSE(q.dev->alive(t0 + kSecond / 2 + 1));
  }
}

TEST_CASE("SERVO_OUTPUT_RAW: output_us per thruster's output, a lasting difference is a mismatch",
          "[bridge][mavlink_device]") {
  MavlinkDeviceConfig cfg;
  cfg.servo = {1, 2, 3, 4, 5, 6, 7, 20};  // thruster 8 on output 20: port 1's fourth
  Pair p(cfg);
  const auto& fb = p.dev->feedback();
  auto received = [&](std::uint64_t n) { return [&p, n] { return p.dev->counters().frames_received == n; }; };
  CHECK_FALSE(fb.thrusters[0].output_us);  // nothing reported yet

  REQUIRE(p.dev->send(kWidths, 0));
  auto out = servos_of(kWidths);
  out[7] = 0;  // output 8 unused
  p.report(out);
  REQUIRE(poll_until(*p.dev, 0, received(1)));
  for (std::size_t i = 0; i < 7; ++i) CHECK(fb.thrusters[i].output_us == std::round(kWidths[i]));
  CHECK_FALSE(fb.thrusters[7].output_us);  // thruster 8 is in port 1's message
  std::array<std::uint16_t, 16> port1{};
  port1[3] = 1900;
  p.report(port1, 1);
  REQUIRE(poll_until(*p.dev, 0, received(2)));
  CHECK(fb.thrusters[7].output_us == 1900.0);
  CHECK(fb.thrusters[0].output_us == 1100.0);  // port 1 leaves port 0's outputs alone
  CHECK(p.dev->counters().output_mismatches == 0);

  SECTION("an output one report behind is latency, not a mismatch") {
    Widths next = kWidths;
    next[0] = 1300;
    REQUIRE(p.dev->send(next, 0));
    p.report(servos_of(kWidths));  // still the previous width
    REQUIRE(poll_until(*p.dev, 0, received(3)));
    p.report(servos_of(next));
    REQUIRE(poll_until(*p.dev, 0, received(4)));
    CHECK(fb.thrusters[0].output_us == 1300.0);
    CHECK(p.dev->counters().output_mismatches == 0);
  }
  SECTION("within output_tolerance_us is agreement") {
    auto near = servos_of(kWidths);
    near[2] = static_cast<std::uint16_t>(near[2] + 5);
    for (int k = 0; k < 3; ++k) p.report(near);
    REQUIRE(poll_until(*p.dev, 0, received(5)));
    CHECK(p.dev->counters().output_mismatches == 0);
  }
  SECTION("a difference counts from its second report on, and stops when it ends") {
    auto wrong = servos_of(kWidths);
    wrong[2] = static_cast<std::uint16_t>(wrong[2] + 6);
    p.report(wrong);
    REQUIRE(poll_until(*p.dev, 0, received(3)));
    CHECK(p.dev->counters().output_mismatches == 0);  // could be latency
    p.report(wrong);
    REQUIRE(poll_until(*p.dev, 0, received(4)));
    CHECK(p.dev->counters().output_mismatches == 1);
    p.report(wrong);
    REQUIRE(poll_until(*p.dev, 0, received(5)));
    CHECK(p.dev->counters().output_mismatches == 2);
    CHECK(fb.thrusters[2].output_us == 1466.0);  // reported as it is
    p.report(servos_of(kWidths));
    p.report(wrong);
    REQUIRE(poll_until(*p.dev, 0, received(7)));
    CHECK(p.dev->counters().output_mismatches == 2);
  }
}

TEST_CASE("Wrong system id, corrupted frame, replayed sequence: each counted and ignored", "[bridge][mavlink_device]") {
  Pair p;
  const auto& fb = p.dev->feedback();
  const auto& c = p.dev->counters();
  REQUIRE(p.dev->send(kWidths, 0));
  const mav::EncodedFrame good = p.ap.frame(mav::ServoOutputRaw{0, servos_of(kWidths), 0});
  p.ap.send(good);
  REQUIRE(poll_until(*p.dev, 0, [&] { return c.frames_received == 1; }));
  std::array<std::uint16_t, 16> bogus{};
  bogus.fill(1234);

  SECTION("wrong system id") {
    p.ap.send(mav::ServoOutputRaw{0, bogus, 0}, 42, 1);
    REQUIRE(poll_until(*p.dev, 0, [&] { return c.wrong_source == 1; }));
  }
  SECTION("right system, another component") {
    p.ap.send(mav::ServoOutputRaw{0, bogus, 0}, 1, 100);
    REQUIRE(poll_until(*p.dev, 0, [&] { return c.wrong_source == 1; }));
  }
  SECTION("corrupted (checksum wrong)") {
    mav::EncodedFrame f = p.ap.frame(mav::ServoOutputRaw{0, bogus, 0});
    f.bytes[f.size - 1] ^= 0x5A;
    p.ap.send(f);
    REQUIRE(poll_until(*p.dev, 0, [&] { return c.bad_crc == 1; }));
    // The next good frame is accepted, one behind in the sequence: lost 1.
    p.ap.send(mav::ServoOutputRaw{0, servos_of(kWidths), 0});
    REQUIRE(poll_until(*p.dev, 0, [&] { return c.frames_received == 2; }));
    CHECK(c.lost == 1);
  }
  SECTION("replayed old sequence number") {
    for (int k = 0; k < 3; ++k) p.ap.send(mav::ServoOutputRaw{0, servos_of(kWidths), 0});
    mav::EncodedFrame old = mav::encode(mav::ServoOutputRaw{0, bogus, 0}, 1, 1, good.bytes[4]);
    p.ap.send(old);
    REQUIRE(poll_until(*p.dev, 0, [&] { return c.replayed == 1; }));
    CHECK(c.frames_received == 4);
    p.ap.send(good);  // the very same datagram again
    REQUIRE(poll_until(*p.dev, 0, [&] { return c.replayed == 2; }));
  }
  for (std::size_t i = 0; i < kWidths.size(); ++i) CHECK(fb.thrusters[i].output_us == std::round(kWidths[i]));
  CHECK(c.malformed == 0);
  CHECK(c.output_mismatches == 0);
}

namespace {

/// A byte-stream link in memory (a serial port's behaviour): what the test queues comes out in
/// reads of `chunk` bytes; `down` makes reads fail as an unplugged port does.
class StreamLink final : public auv::bridge::ByteLink {
 public:
  std::deque<std::uint8_t> in;
  std::vector<std::uint8_t> out;
  std::size_t chunk = 7;
  bool down = false;
  long read(std::uint8_t* buf, std::size_t cap, std::int64_t) override {
    if (down) return -1;
    std::size_t n = 0;
    while (n < cap && n < chunk && !in.empty()) {
      buf[n++] = in.front();
      in.pop_front();
    }
    return static_cast<long>(n);
  }
  bool write(const std::uint8_t* d, std::size_t n) override {
    if (down) return false;
    out.insert(out.end(), d, d + n);
    return true;
  }
  bool datagrams() const override { return false; }
  bool up() const override { return !down; }
  const auv::bridge::LinkCounters& counters() const override { return counters_; }
  std::string describe() const override { return "stream (test)"; }

 private:
  auv::bridge::LinkCounters counters_;
};

}  // namespace

TEST_CASE("Over a byte stream, frames split across reads are reassembled, a dead link is reported",
          "[bridge][mavlink_device]") {
  auto owned = std::make_unique<StreamLink>();
  StreamLink& link = *owned;
  auto dev = auv::bridge::make_mavlink_device(MavlinkDeviceConfig{}, t200(), std::move(owned));
  mav::Heartbeat hb;
  std::uint8_t seq = 0;
  for (int k = 0; k < 3; ++k) {
    const mav::EncodedFrame f = k == 1 ? mav::encode(mav::ServoOutputRaw{0, servos_of(kWidths), 0}, 1, 1, seq++)
                                       : mav::encode(hb, 1, 1, seq++);
    link.in.insert(link.in.end(), f.data(), f.data() + f.size);
  }
  dev->poll(0, 0);  // 64 reads of 7 bytes: enough for the three frames
  CHECK(dev->counters().frames_received == 3);
  CHECK(dev->counters().malformed == 0);  // no datagram ends mid-frame on a stream
  CHECK(dev->feedback().thrusters[5].output_us == 1701.0);
  CHECK(dev->alive(0));
  CHECK_FALSE(link.out.empty());  // our HEARTBEAT went out

  link.down = true;
  CHECK_FALSE(dev->send(kWidths, 0));
  dev->poll(0, 0);
  dev->poll(1, 0);
  CHECK(dev->counters().link_down == 1);  // once per loss
  CHECK_FALSE(dev->alive(0));
  link.down = false;
  dev->poll(2, 0);
  link.down = true;
  dev->poll(3, 0);
  CHECK(dev->counters().link_down == 2);
}

TEST_CASE("MAVLink device config: ranges, channel and output numbering, identities", "[bridge][mavlink_device]") {
  auto error_of = [](const MavlinkDeviceConfig& c) {
    try {
      auv::bridge::validate(c, "bridge.yaml", "device");
    } catch (const auv::io::ConfigError& e) {
      return e;
    }
    FAIL("no ConfigError");
    return auv::io::ConfigError("", "", "");
  };
  CHECK_NOTHROW(auv::bridge::validate(MavlinkDeviceConfig{}, "bridge.yaml", "device"));
  MavlinkDeviceConfig c;
  c.channel[3] = 0;
  auto e = error_of(c);
  CHECK(e.file() == "bridge.yaml");
  CHECK(e.key() == "device.channel[3]");
  CHECK_THAT(e.reason(), Contains("[1, 18]") && Contains("got 0"));
  c = {};
  c.channel[5] = 2;
  CHECK(error_of(c).key() == "device.channel[5]");
  CHECK_THAT(error_of(c).reason(), Contains("thruster 2"));
  c = {};
  c.channel[0] = 12;
  CHECK_NOTHROW(auv::bridge::validate(c, "f", "k"));  // fine for rc_override
  c.message = MavlinkCommand::kActuatorTarget;
  CHECK_THAT(error_of(c).reason(), Contains("1..8"));
  c = {};
  c.servo[7] = 33;
  CHECK(error_of(c).key() == "device.servo[7]");
  c.servo[7] = 1;
  CHECK_THAT(error_of(c).reason(), Contains("already thruster 1"));
  c = {};
  c.sysid = 256;
  CHECK(error_of(c).key() == "device.sysid");
  c = {};
  c.timeout_s = 0;
  CHECK(error_of(c).key() == "device.timeout_s");
  c.timeout_s = std::nan("");
  CHECK_THAT(error_of(c).reason(), Contains("finite"));
  c = {};
  c.output_tolerance_us = -1;
  CHECK(error_of(c).key() == "device.output_tolerance_us");
  c = {};
  c.compid = 1;
  CHECK(error_of(c).key() == "device.compid");
}

TEST_CASE("send() and poll() allocate nothing", "[bridge][mavlink_device]") {
  MavlinkDeviceConfig cfg;
  Pair rc(cfg);
  cfg.message = MavlinkCommand::kActuatorTarget;
  Pair act(cfg);
  std::size_t during = 0;
  for (int k = 0; k < 20; ++k) {
    mav::Heartbeat hb;
    rc.ap.send(hb);
    rc.report(servos_of(kWidths));
    act.ap.send(hb);
    mav::EncodedFrame bad = act.ap.frame(hb);
    bad.bytes[bad.size - 1] ^= 1;
    act.ap.send(bad);
    act.ap.send(hb, 9, 9);
    const std::size_t before = g_allocations.load();
    for (Pair* p : {&rc, &act}) {
      p->dev->send(kWidths, k * kSecond);
      p->dev->poll(k * kSecond, 5000000);
      p->dev->poll(k * kSecond, 5000000);
    }
    during += g_allocations.load() - before;
  }
  CHECK(rc.dev->counters().frames_received > 0);
  CHECK(act.dev->counters().bad_crc > 0);
  CHECK(act.dev->counters().wrong_source > 0);
  if (AUV_COUNT_ALLOCATIONS) CHECK(during == 0);
}
