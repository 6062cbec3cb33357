// The MAVLink 2 codec against the published specification: CRC, CRC_EXTRA, layout, a frame built
// by hand, round trips, truncation, refusals, resynchronisation and sequence tracking.
#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include <catch2/catch.hpp>

#include "auv/bridge/mavlink.hpp"

#include "../support/allocation_counter.hpp"

namespace mav = auv::bridge::mavlink;
using Bytes = std::vector<std::uint8_t>;

namespace {

Bytes bytes_of(const mav::EncodedFrame& f) { return Bytes(f.data(), f.data() + f.size); }

template <class M>
Bytes frame(const M& m, std::uint8_t seq = 0, std::uint8_t sysid = 1, std::uint8_t compid = 1) {
  return bytes_of(mav::encode(m, sysid, compid, seq));
}

/// Everything a parser delivers for a byte string, fed at once (then the end of the input).
struct Parsed {
  std::vector<mav::Frame> frames;
  mav::ParserStats stats;
};
Parsed parse(const Bytes& in, std::size_t chunk = 0, bool end = true) {
  Parsed out;
  mav::Parser p;
  auto keep = [&](const mav::Frame& f) { out.frames.push_back(f); };
  if (chunk == 0) chunk = in.size() ? in.size() : 1;
  for (std::size_t i = 0; i < in.size(); i += chunk) p.feed(in.data() + i, std::min(chunk, in.size() - i), keep);
  if (end) p.end_of_input(keep);
  out.stats = p.stats();
  return out;
}

Bytes cat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const Bytes& b : parts) out.insert(out.end(), b.begin(), b.end());
  return out;
}

/// A MAVLink 2 frame of any id, built from the spec's layout (for ids the codec does not know).
Bytes raw_frame(std::uint32_t msgid, std::uint8_t crc_extra, const Bytes& payload, std::uint8_t incompat = 0) {
  Bytes b(mav::kHeaderBytes + payload.size());
  const std::uint8_t header[mav::kHeaderBytes] = {mav::kStx, static_cast<std::uint8_t>(payload.size()), incompat, 0, 5, 1,
                                                  1, static_cast<std::uint8_t>(msgid), static_cast<std::uint8_t>(msgid >> 8),
                                                  static_cast<std::uint8_t>(msgid >> 16)};
  std::copy(header, header + mav::kHeaderBytes, b.begin());
  std::copy(payload.begin(), payload.end(), b.begin() + mav::kHeaderBytes);
  const std::uint16_t crc = mav::crc_accumulate(crc_extra, mav::crc16(b.data() + 1, b.size() - 1));
  b.push_back(static_cast<std::uint8_t>(crc));
  b.push_back(static_cast<std::uint8_t>(crc >> 8));
  if (incompat & mav::kIncompatSigned) b.resize(b.size() + mav::kSignatureBytes, 0x5A);
  return b;
}

mav::ServoOutputRaw sample_servo() {
  mav::ServoOutputRaw s;
  s.time_usec = 0x01020304;
  for (std::size_t i = 0; i < 16; ++i) s.servo_raw[i] = static_cast<std::uint16_t>(1000 + 50 * i);
  s.port = 2;
  return s;
}

/// Checks a visitor's walk: base fields by non-increasing element size, extensions after.
struct OrderCheck {
  std::size_t last = 8;
  bool ext_seen = false, ok = true;
  template <class T>
  void field(const char*, const T&, bool extension = false) {
    using E = mav::detail::Element<T>;
    const std::size_t size = sizeof(typename E::Type);
    if (extension) { ext_seen = true; return; }
    if (ext_seen || size > last) ok = false;
    last = size;
  }
};
template <class M>
bool wire_order_ok() {
  OrderCheck c;
  M m{};
  M::visit(c, m);
  return c.ok;
}

}  // namespace

TEST_CASE("CRC-16/MCRF4XX has the catalogue's check value", "[bridge][mavlink]") {
  const char* s = "123456789";
  CHECK(mav::crc16(reinterpret_cast<const std::uint8_t*>(s), 9) == 0x6F91);
}

TEST_CASE("CRC_EXTRA and payload lengths follow from the field lists as the XML defines them", "[bridge][mavlink]") {
  // The published CRC_EXTRA of each message (common.xml / minimal.xml as mavgen computes them).
  STATIC_REQUIRE(mav::crc_extra<mav::Heartbeat>() == 50);
  STATIC_REQUIRE(mav::crc_extra<mav::ServoOutputRaw>() == 222);
  STATIC_REQUIRE(mav::crc_extra<mav::RcChannelsOverride>() == 124);
  STATIC_REQUIRE(mav::crc_extra<mav::SetActuatorControlTarget>() == 168);
  CHECK(mav::base_length<mav::Heartbeat>() == 9);
  CHECK(mav::max_length<mav::Heartbeat>() == 9);
  CHECK(mav::base_length<mav::ServoOutputRaw>() == 21);
  CHECK(mav::max_length<mav::ServoOutputRaw>() == 37);
  CHECK(mav::base_length<mav::RcChannelsOverride>() == 18);
  CHECK(mav::max_length<mav::RcChannelsOverride>() == 38);
  CHECK(mav::base_length<mav::SetActuatorControlTarget>() == 43);
  CHECK(mav::max_length<mav::SetActuatorControlTarget>() == 43);
  CHECK(wire_order_ok<mav::Heartbeat>());
  CHECK(wire_order_ok<mav::ServoOutputRaw>());
  CHECK(wire_order_ok<mav::RcChannelsOverride>());
  CHECK(wire_order_ok<mav::SetActuatorControlTarget>());
  REQUIRE(mav::message_info(36).has_value());
  CHECK(mav::message_info(36)->crc_extra == 222);
  CHECK_FALSE(mav::message_info(30).has_value());
}

TEST_CASE("A HEARTBEAT frame is byte for byte the one the spec's layout gives", "[bridge][mavlink]") {
  mav::Heartbeat hb;
  hb.type = 18;  // MAV_TYPE_ONBOARD_CONTROLLER
  hb.autopilot = 8;
  hb.system_status = 4;
  hb.mavlink_version = 3;
  // STX len incompat compat seq sysid compid msgid(3) | custom_mode(4) type autopilot base_mode
  // system_status mavlink_version | CRC over bytes 1.. and CRC_EXTRA 50, little-endian (computed
  // with a bitwise CRC-16/MCRF4XX, poly 0x8408 reflected, independent of this codec).
  const Bytes want = {0xFD, 0x09, 0x00, 0x00, 0x00, 0x01, 0xBF, 0x00, 0x00, 0x00, 0x00,
                      0x00, 0x00, 0x00, 0x12, 0x08, 0x00, 0x04, 0x03, 0xAE, 0xC6};
  CHECK(frame(hb, 0, 1, 191) == want);
  const Parsed p = parse(want);
  REQUIRE(p.frames.size() == 1);
  const auto back = mav::decode<mav::Heartbeat>(p.frames[0]);
  REQUIRE(back);
  CHECK(back->type == 18);
  CHECK(back->autopilot == 8);
  CHECK(back->system_status == 4);
  CHECK(back->mavlink_version == 3);
  CHECK(p.frames[0].header.compid == 191);
  CHECK_FALSE(mav::decode<mav::ServoOutputRaw>(p.frames[0]));
}

TEST_CASE("Every message survives encode and parse with its header", "[bridge][mavlink]") {
  mav::Heartbeat hb;
  hb.custom_mode = 0xA1B2C3D4;
  hb.type = 12;
  hb.autopilot = 3;
  hb.base_mode = 0x81;
  hb.system_status = 4;
  mav::RcChannelsOverride rc;
  for (std::size_t i = 0; i < 18; ++i) rc.chan_raw[i] = static_cast<std::uint16_t>(1100 + 40 * i);
  rc.target_system = 1;
  rc.target_component = 1;
  mav::SetActuatorControlTarget act;
  act.time_usec = 0x0102030405060708ULL;
  act.controls = {-1.0f, -0.5f, 0.0f, 0.125f, 0.3f, 0.75f, 1.0f, -1e-7f};
  act.group_mlx = 3;
  act.target_system = 9;
  act.target_component = 10;
  const mav::ServoOutputRaw servo = sample_servo();
  const Bytes all = cat({frame(hb, 250, 7, 8), frame(servo, 251, 7, 8), frame(rc, 252, 7, 8), frame(act, 253, 7, 8)});
  const Parsed p = parse(all);
  REQUIRE(p.frames.size() == 4);
  CHECK(p.stats.frames == 4);
  for (std::size_t i = 0; i < 4; ++i) {
    CHECK(p.frames[i].header.seq == 250 + i);
    CHECK(p.frames[i].header.sysid == 7);
    CHECK(p.frames[i].header.compid == 8);
  }
  // Equal fields ⇔ equal frames (every field, floats bit for bit).
  CHECK(frame(*mav::decode<mav::Heartbeat>(p.frames[0]), 250, 7, 8) == frame(hb, 250, 7, 8));
  CHECK(frame(*mav::decode<mav::ServoOutputRaw>(p.frames[1]), 251, 7, 8) == frame(servo, 251, 7, 8));
  CHECK(frame(*mav::decode<mav::RcChannelsOverride>(p.frames[2]), 252, 7, 8) == frame(rc, 252, 7, 8));
  const auto act_back = mav::decode<mav::SetActuatorControlTarget>(p.frames[3]);
  REQUIRE(act_back);
  CHECK(act_back->time_usec == act.time_usec);
  CHECK(act_back->controls == act.controls);
  CHECK(act_back->group_mlx == 3);
  const auto any = mav::decode(p.frames[2]);
  REQUIRE(any);
  CHECK(std::holds_alternative<mav::RcChannelsOverride>(*any));
  CHECK(std::get<mav::RcChannelsOverride>(*any).chan_raw[17] == 1100 + 40 * 17);
}

TEST_CASE("Trailing zeros are truncated on send and restored on receive", "[bridge][mavlink]") {
  SECTION("SERVO_OUTPUT_RAW without port and extensions: 20 of 37 bytes") {
    mav::ServoOutputRaw s = sample_servo();
    s.port = 0;
    for (std::size_t i = 8; i < 16; ++i) s.servo_raw[i] = 0;
    const Bytes b = frame(s);
    CHECK(b[1] == 20);
    CHECK(b.size() == mav::kHeaderBytes + 20 + mav::kChecksumBytes);
    const Parsed p = parse(b);
    REQUIRE(p.frames.size() == 1);
    const auto back = mav::decode<mav::ServoOutputRaw>(p.frames[0]);
    CHECK(back->port == 0);
    CHECK(back->servo_raw[7] == s.servo_raw[7]);
    CHECK(back->servo_raw[15] == 0);
  }
  SECTION("RC_CHANNELS_OVERRIDE: the spec's ignore values, 0 in 9..18, let it shrink to 18 bytes") {
    mav::RcChannelsOverride rc;
    for (std::size_t i = 0; i < 8; ++i) CHECK(rc.chan_raw[i] == 0xFFFF);
    for (std::size_t i = 8; i < 18; ++i) CHECK(rc.chan_raw[i] == 0);
    rc.target_system = 1;
    rc.target_component = 1;
    CHECK(frame(rc)[1] == 18);
    rc.target_component = 0;  // a zero base field is cut too when it trails
    CHECK(frame(rc)[1] == 17);
    rc.chan_raw[9] = 1500;  // chan10 forces the payload out to 22 bytes
    CHECK(frame(rc)[1] == 22);
  }
  SECTION("an all-zero payload keeps its first byte") {
    mav::Heartbeat hb;
    hb.mavlink_version = 0;
    const Bytes b = frame(hb);
    CHECK(b[1] == 1);
    const Parsed p = parse(b);
    REQUIRE(p.frames.size() == 1);
    CHECK(mav::decode<mav::Heartbeat>(p.frames[0])->custom_mode == 0);
  }
  SECTION("a payload longer than this codec knows (newer extensions) is read, extras ignored") {
    const Bytes b = raw_frame(0, 50, {1, 0, 0, 0, 6, 8, 0, 4, 3, 0xEE, 0xEE});
    const Parsed p = parse(b);
    REQUIRE(p.frames.size() == 1);
    CHECK(mav::decode<mav::Heartbeat>(p.frames[0])->custom_mode == 1);
    CHECK(mav::decode<mav::Heartbeat>(p.frames[0])->mavlink_version == 3);
  }
}

TEST_CASE("A corrupted frame is counted and the stream recovers", "[bridge][mavlink]") {
  const Bytes good = frame(sample_servo(), 1);
  for (std::size_t at : {std::size_t{1}, std::size_t{5}, std::size_t{7}, std::size_t{12}, good.size() - 1}) {
    Bytes bad = good;
    bad[at] ^= 0x10;
    const Parsed p = parse(cat({bad, frame(sample_servo(), 2)}));
    INFO("byte " << at << " flipped");
    REQUIRE(p.frames.size() == 1);
    CHECK(p.frames[0].header.seq == 2);
    CHECK(p.stats.bad_crc + p.stats.unknown_id + p.stats.truncated >= 1);
  }
  Bytes bad = good;
  bad[20] ^= 0x01;  // a payload bit: only the CRC can tell
  const Parsed p = parse(cat({bad, good}));
  CHECK(p.stats.bad_crc == 1);
  CHECK(p.frames.size() == 1);
}

TEST_CASE("The parser resynchronises on garbage, whatever the chunking", "[bridge][mavlink]") {
  mav::Heartbeat hb;
  const Bytes f1 = frame(hb, 1), f2 = frame(sample_servo(), 2), f3 = frame(hb, 3);
  // A false start that claims a known id and 48 bytes: it swallows f1 and part of f2 until its
  // CRC fails; the search restarts one byte after it and finds every frame.
  const Bytes stray = {0xFD, 48, 0, 0, 9, 1, 1, 0, 0, 0};
  const Bytes junk = {0x00, 0xFD, 0xFD, 0x42, 0x13};
  const Bytes in = cat({junk, stray, f1, f2, junk, f3, f3});
  for (std::size_t chunk : {std::size_t{0}, std::size_t{1}, std::size_t{3}, std::size_t{17}}) {
    INFO("chunk " << chunk);
    const Parsed p = parse(in, chunk);
    REQUIRE(p.frames.size() == 4);
    CHECK(p.frames[0].header.seq == 1);
    CHECK(p.frames[1].header.seq == 2);
    CHECK(p.frames[3].header.seq == 3);
    CHECK(p.stats.frames == 4);
    CHECK(p.stats.bad_crc >= 1);
    CHECK(p.stats.garbage_bytes > 0);
  }
  SECTION("a false start at the end of a datagram is a truncated frame; what follows it is found") {
    const Parsed p = parse(cat({stray, f1}), 0, true);
    CHECK(p.frames.size() == 1);
    CHECK(p.stats.truncated == 1);
  }
}

TEST_CASE("Signed, flagged, unknown and cut-short frames are refused and counted", "[bridge][mavlink]") {
  const Bytes good = frame(mav::Heartbeat{}, 9);
  SECTION("signing (incompat 0x01) is refused, the whole frame skipped") {
    const Parsed p = parse(cat({raw_frame(0, 50, {1, 0, 0, 0, 6, 8, 0, 4, 3}, mav::kIncompatSigned), good}));
    CHECK(p.stats.signed_refused == 1);
    REQUIRE(p.frames.size() == 1);
    CHECK(p.frames[0].header.seq == 9);
  }
  SECTION("an incompat flag MAVLink 2 does not define is no frame") {
    const Parsed p = parse(cat({raw_frame(0, 50, {1, 0, 0, 0, 6, 8, 0, 4, 3}, 0x02), good}));
    CHECK(p.stats.bad_flags == 1);
    CHECK(p.frames.size() == 1);
  }
  SECTION("a message id the codec does not know is skipped whole") {
    Bytes attitude(28, 0xFD);  // ATTITUDE (30): its 0xFD bytes must not be taken for frames
    const Parsed p = parse(cat({raw_frame(30, 39, attitude), good}));
    CHECK(p.stats.unknown_id == 1);
    CHECK(p.stats.bad_crc == 0);
    REQUIRE(p.frames.size() == 1);
    CHECK(p.frames[0].header.seq == 9);
  }
  SECTION("the input ends in the middle of a frame") {
    const Bytes half(good.begin(), good.begin() + 12);
    const Parsed p = parse(cat({good, half}));
    CHECK(p.frames.size() == 1);
    CHECK(p.stats.truncated == 1);
    const Parsed streaming = parse(cat({good, half}), 0, false);  // a stream may still complete it
    CHECK(streaming.stats.truncated == 0);
  }
}

TEST_CASE("Encoding, decoding and parsing allocate nothing", "[bridge][mavlink]") {
  const std::size_t probe = g_allocations.load();
  void* volatile p = ::operator new(8);  // a call, not a new-expression: it cannot be elided
  ::operator delete(p);
  if (AUV_COUNT_ALLOCATIONS) REQUIRE(g_allocations.load() == probe + 1);  // the hook sees allocations
  const Bytes in = cat({frame(sample_servo(), 1), {0x00, 0xFD, 0x01}, frame(mav::Heartbeat{}, 2)});
  mav::Parser parser;
  std::size_t seen = 0;
  const std::size_t before = g_allocations.load();
  parser.feed(in.data(), in.size(), [&](const mav::Frame& f) {
    if (const auto m = mav::decode(f)) seen += m->index() + 1;
    const mav::EncodedFrame e = mav::encode(mav::RcChannelsOverride{}, 1, 1, f.header.seq);
    seen += e.size > 0 ? 0 : 100;
  });
  parser.end_of_input([&](const mav::Frame&) { ++seen; });
  if (AUV_COUNT_ALLOCATIONS) CHECK(g_allocations.load() == before);
  CHECK(seen == 2 + 1);  // ServoOutputRaw (index 1) and Heartbeat (index 0)
}

TEST_CASE("Sequence numbers: gaps, repeats, replays, restarts, per sender", "[bridge][mavlink]") {
  using V = mav::SeqVerdict;
  mav::SequenceTracker t;
  CHECK(t.observe(1, 1, 250).verdict == V::kFirst);
  CHECK(t.observe(1, 1, 251).verdict == V::kInOrder);
  const mav::SeqResult gap = t.observe(1, 1, 3);  // 252..255, 0..2 lost across the wrap
  CHECK(gap.verdict == V::kGap);
  CHECK(gap.lost == 7);
  CHECK(t.observe(1, 1, 3).verdict == V::kOld);    // a repeat
  CHECK(t.observe(1, 1, 251).verdict == V::kOld);  // a replayed older frame
  CHECK_FALSE(t.observe(1, 1, 200).accepted());
  CHECK(t.observe(1, 1, 4).verdict == V::kInOrder);  // the real stream goes on
  CHECK(t.observe(2, 1, 77).verdict == V::kFirst);   // another sender has its own counter
  CHECK(t.observe(1, 2, 0).verdict == V::kFirst);
  CHECK(t.observe(2, 1, 78).verdict == V::kInOrder);
  CHECK(t.stats().lost == 7);
  CHECK(t.stats().old == 3);
  SECTION("a sender that restarts from 0 is accepted after kRestartRun frames in order") {
    for (int i = 0; i + 1 < mav::SequenceTracker::kRestartRun; ++i)
      CHECK(t.observe(1, 1, static_cast<std::uint8_t>(200 + i)).verdict == V::kOld);
    CHECK(t.observe(1, 1, static_cast<std::uint8_t>(200 + mav::SequenceTracker::kRestartRun - 1)).verdict ==
          V::kRestart);
    CHECK(t.observe(1, 1, static_cast<std::uint8_t>(200 + mav::SequenceTracker::kRestartRun)).verdict ==
          V::kInOrder);
    CHECK(t.stats().restarts == 1);
  }
  SECTION("the window's edges: 128 ahead is a gap, 129 ahead (= 127 behind) is old") {
    mav::SequenceTracker w;
    w.observe(5, 5, 0);
    const mav::SeqResult edge = w.observe(5, 5, 128);
    CHECK(edge.verdict == V::kGap);
    CHECK(edge.lost == 127);
    CHECK(w.observe(5, 5, 1).verdict == V::kOld);  // 129 ahead of 128
    CHECK(w.observe(5, 5, 129).verdict == V::kInOrder);
  }
  SECTION("senders beyond the table are accepted unchecked and counted") {
    mav::SequenceTracker full;
    for (std::size_t i = 0; i < mav::SequenceTracker::kMaxPeers; ++i)
      CHECK(full.observe(static_cast<std::uint8_t>(i), 1, 0).verdict == V::kFirst);
    CHECK(full.observe(200, 1, 0).verdict == V::kUntracked);
    CHECK(full.stats().untracked == 1);
  }
}
