// The thruster board protocol's codec: CRC-16/CCITT-FALSE and frame vectors (computed by an
// independent bitwise implementation, docs/thruster-board-protocol.md), round trips, truncation,
// corruption and resynchronisation, refusals counted, and the sequence check.
#include <cstdint>
#include <vector>

#include <catch2/catch.hpp>

#include "auv/bridge/board_protocol.hpp"

namespace board = auv::bridge::board;

namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes bytes_of(const board::EncodedFrame& f) { return Bytes(f.data(), f.data() + f.size); }

Bytes cat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const Bytes& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

struct Parsed {
  std::vector<board::Frame> frames;
  board::ParserStats stats;
  std::size_t pending = 0;
};

/// Parses in chunks of `chunk` bytes (0: all at once).
Parsed parse(const Bytes& in, std::size_t chunk = 0) {
  Parsed r;
  board::Parser p;
  const std::size_t step = chunk ? chunk : (in.empty() ? 1 : in.size());
  for (std::size_t i = 0; i < in.size(); i += step)
    p.feed(in.data() + i, std::min(step, in.size() - i), [&](const board::Frame& f) { r.frames.push_back(f); });
  r.stats = p.stats();
  r.pending = p.pending();
  return r;
}

/// The frame bytes given (start to payload) with their CRC appended.
Bytes with_crc(Bytes f) {
  const std::uint16_t crc = board::crc16(f.data() + 1, f.size() - 1);
  f.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  f.push_back(static_cast<std::uint8_t>(crc >> 8));
  return f;
}

board::Setpoint sample_setpoint() {
  board::Setpoint s;
  s.pulse_us = {1500, 1600, 1400, 1500, 1900, 1100, 1525, 1475};
  s.flags = board::kFlagArmed;
  return s;
}

board::Telemetry sample_telemetry() {
  board::Telemetry t;
  t.alive_mask = 0b11111011;
  t.status = board::kStatusArmed;
  t.rpm = {2230, -2230, 0, 400, 3700, -3650, 0, 0};
  t.current_ca = {150, 150, 0, 10, 2010, 2010, 10, 10};
  t.fault = {0, 0, board::kFaultNoEsc, 0, 0, 0, 0, 0};
  return t;
}

// Vectors from an independent bitwise CRC-16/CCITT-FALSE in Python (see the protocol document).
const Bytes kSetpointFrame = {0xa5, 0x11, 0x07, 0x01, 0x01, 0xdc, 0x05, 0x40, 0x06, 0x78, 0x05, 0xdc, 0x05,
                              0x6c, 0x07, 0x4c, 0x04, 0xf5, 0x05, 0xc3, 0x05, 0x01, 0xe8, 0x6f};
const Bytes kTelemetryFrame = {0xa5, 0x2a, 0x07, 0x81, 0x01, 0xfb, 0x01, 0xb6, 0x08, 0x4a, 0xf7, 0x00, 0x00, 0x90,
                               0x01, 0x74, 0x0e, 0xbe, 0xf1, 0x00, 0x00, 0x00, 0x00, 0x96, 0x00, 0x96, 0x00, 0x00,
                               0x00, 0x0a, 0x00, 0xda, 0x07, 0xda, 0x07, 0x0a, 0x00, 0x0a, 0x00, 0x00, 0x00, 0x01,
                               0x00, 0x00, 0x00, 0x00, 0x00, 0x54, 0x4b};

}  // namespace

TEST_CASE("Board CRC-16/CCITT-FALSE: the catalogue's check value", "[bridge][board]") {
  const std::uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  CHECK(board::crc16(check, sizeof check) == 0x29B1);
  static_assert(board::crc16(nullptr, 0) == 0xFFFF, "the initial value is the empty input's CRC");
  const std::uint8_t one[] = {0x00};
  CHECK(board::crc16(one, 1) == 0xE1F0);
}

TEST_CASE("Board frames: lengths from the field lists, and the byte-for-byte vectors", "[bridge][board]") {
  STATIC_REQUIRE(board::payload_length<board::Setpoint>() == 17);   // 8 × u16 + flags
  STATIC_REQUIRE(board::payload_length<board::Telemetry>() == 42);  // mask, status, 8 × (i16, u16, u8)
  STATIC_REQUIRE(board::kMaxFrame == 5 + 42 + 2);
  CHECK(bytes_of(board::encode(sample_setpoint(), 1, 7)) == kSetpointFrame);
  CHECK(bytes_of(board::encode(sample_telemetry(), 1, 7)) == kTelemetryFrame);
}

TEST_CASE("Board frames decode to what was encoded (signed RPM, extremes)", "[bridge][board]") {
  board::Telemetry t = sample_telemetry();
  t.rpm = {-32768, 32767, -1, 1, 0, -3650, 3700, 12};
  t.current_ca = {0, 65535, 1, 2, 3, 4, 5, 6};
  const Parsed p = parse(bytes_of(board::encode(t, 200, 255)));
  REQUIRE(p.frames.size() == 1);
  CHECK(p.frames[0].seq == 255);
  CHECK(p.frames[0].board_id == 200);
  CHECK_FALSE(board::decode<board::Setpoint>(p.frames[0]));  // the type decides
  const std::optional<board::Telemetry> back = board::decode<board::Telemetry>(p.frames[0]);
  REQUIRE(back);
  CHECK(back->rpm == t.rpm);
  CHECK(back->current_ca == t.current_ca);
  CHECK(back->fault == t.fault);
  CHECK(back->alive_mask == t.alive_mask);
  CHECK(back->status == t.status);
  const Parsed s = parse(kSetpointFrame);
  REQUIRE(s.frames.size() == 1);
  const std::optional<board::Setpoint> sp = board::decode<board::Setpoint>(s.frames[0]);
  REQUIRE(sp);
  CHECK(sp->pulse_us == sample_setpoint().pulse_us);
  CHECK(sp->flags == board::kFlagArmed);
}

TEST_CASE("Board parser: chunking, truncation, corruption and resynchronisation", "[bridge][board]") {
  const Bytes a = bytes_of(board::encode(sample_setpoint(), 1, 1));
  const Bytes b = bytes_of(board::encode(sample_telemetry(), 1, 2));
  SECTION("any chunking gives the same frames") {
    for (std::size_t chunk : {1, 2, 3, 7, 24, 100}) {
      const Parsed p = parse(cat({a, b, a}), chunk);
      CHECK(p.frames.size() == 3);
      CHECK(p.stats.frames == 3);
      CHECK(p.stats.bad_crc + p.stats.bad_length + p.stats.garbage_bytes == 0);
    }
  }
  SECTION("garbage between frames is skipped and counted") {
    const Parsed p = parse(cat({{0x00, 0x13, 0x37}, a, {0xFF, 0xFE}, b}));
    CHECK(p.frames.size() == 2);
    CHECK(p.stats.garbage_bytes == 5);
  }
  SECTION("a corrupted frame is counted and the next one still found") {
    for (std::size_t at = 1; at < a.size(); ++at) {
      Bytes bad = a;
      bad[at] ^= 0x10;
      const Parsed p = parse(cat({bad, b}));
      INFO("byte " << at);
      REQUIRE(p.frames.size() == 1);
      CHECK(p.frames[0].type == board::Telemetry::kType);
      CHECK(p.stats.bad_crc + p.stats.bad_length >= 1);
    }
  }
  SECTION("a false start inside garbage does not hide the frame behind it") {
    const Parsed p = parse(cat({{board::kStart, 0x03, 0x00}, a}));
    REQUIRE(p.frames.size() == 1);
    CHECK(p.stats.bad_crc == 1);
  }
  SECTION("a length no message has is refused at once") {
    const Parsed p = parse(cat({{board::kStart, 0xF0}, a}));
    REQUIRE(p.frames.size() == 1);
    CHECK(p.stats.bad_length == 1);
  }
  SECTION("a cut-short frame waits; the rest completes it") {
    const Bytes half(a.begin(), a.begin() + 10);
    const Parsed p = parse(half);
    CHECK(p.frames.empty());
    CHECK(p.pending == 10);
    CHECK(parse(cat({half, Bytes(a.begin() + 10, a.end())}), 3).frames.size() == 1);
  }
  SECTION("a checked frame of an unknown type or the wrong length is skipped whole") {
    Bytes unknown(a.begin(), a.end() - 2);  // the frame without its CRC, of type 0x42
    unknown[3] = 0x42;
    const Bytes short_len = with_crc({board::kStart, 2, 9, board::Setpoint::kType, 1, 0xDC, 0x05});
    unknown = with_crc(unknown);
    const Parsed p = parse(cat({unknown, short_len, b}));
    REQUIRE(p.frames.size() == 1);
    CHECK(p.stats.unknown_type == 1);
    CHECK(p.stats.bad_length == 1);
    CHECK(p.stats.bad_crc == 0);
  }
  SECTION("reset forgets a partial frame") {
    board::Parser p;
    std::size_t n = 0;
    p.feed(a.data(), 8, [&](const board::Frame&) { ++n; });
    p.reset();
    p.feed(b.data(), b.size(), [&](const board::Frame&) { ++n; });
    CHECK(n == 1);
    CHECK(p.pending() == 0);
  }
}

TEST_CASE("Board sequence check: in order, gaps, repeats, replays, answers to nothing sent", "[bridge][board]") {
  using V = board::SeqVerdict;
  board::SequenceCheck s;
  CHECK(s.observe(10).verdict == V::kFirst);
  CHECK(s.observe(11).verdict == V::kInOrder);
  CHECK(s.observe(11).verdict == V::kOld);   // a repeat
  CHECK(s.observe(5).verdict == V::kOld);    // a replay of an old one
  const board::SeqResult gap = s.observe(14);
  CHECK(gap.verdict == V::kGap);
  CHECK(gap.lost == 2);
  CHECK(s.observe(15, std::uint8_t{15}).verdict == V::kInOrder);
  CHECK(s.observe(16, std::uint8_t{15}).verdict == V::kOld);  // answers a set-point never sent
  CHECK(s.stats().lost == 2);
  CHECK(s.stats().old == 3);
  board::SequenceCheck w;  // wrapping modulo 256
  CHECK(w.observe(255).verdict == V::kFirst);
  CHECK(w.observe(0).verdict == V::kInOrder);
  CHECK(w.observe(255).verdict == V::kOld);
  CHECK(w.observe(0, std::uint8_t{200}).verdict == V::kOld);  // 56 ahead of the newest sent
  w.reset();
  CHECK(w.observe(77).verdict == V::kFirst);
}
