// libFuzzer target: the thruster board protocol's streaming parser (bridge/board_protocol) on
// arbitrary bytes. The first byte picks a chunk size (low 7 bits) and whether to repair checksums
// first (high bit: every complete frame starting with 0xA5 and a possible length gets its right
// CRC, so mutated payloads reach the type, length and decode checks instead of stopping at the
// checksum); the rest is fed in chunks of that size and, separately, at once. Properties: the two
// feeds deliver the same frames and counters (chunking never changes a verdict); every frame is of
// a known type with that type's length and decodes; its re-encoding parses back to the same bytes;
// the frame counter equals the frames delivered; the sequence check never accepts a repeat.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "auv/bridge/board_protocol.hpp"
#include "fuzz_support.hpp"

namespace board = auv::bridge::board;

namespace {

using Run = auv::fuzz::ParseRun<board::Frame, board::ParserStats>;

Run parse(const std::uint8_t* data, std::size_t size, std::size_t chunk) {
  return auv::fuzz::parse_in_chunks<board::Parser, board::Frame, board::ParserStats>(
      data, size, chunk, [](board::Parser&, auto&) {});  // a stream: a partial frame just waits
}

bool same(const board::ParserStats& a, const board::ParserStats& b) {
  return a.frames == b.frames && a.bad_crc == b.bad_crc && a.bad_length == b.bad_length &&
         a.unknown_type == b.unknown_type && a.garbage_bytes == b.garbage_bytes;
}

bool same(const board::Frame& a, const board::Frame& b) {
  return a.seq == b.seq && a.type == b.type && a.board_id == b.board_id && a.len == b.len && a.payload == b.payload;
}

/// Encodes a decoded message again and checks the frame's bytes come back unchanged.
template <class M>
void round_trip(const board::Frame& f) {
  const std::optional<M> m = board::decode<M>(f);
  if (!m) auv::fuzz::fail("a delivered frame of a known type does not decode");
  const board::EncodedFrame e = board::encode(*m, f.board_id, f.seq);
  const Run again = parse(e.data(), e.size, e.size);
  if (again.frames.size() != 1 || !same(again.frames[0], f)) auv::fuzz::fail("decode(encode(m)) is not m");
}

/// Writes the right CRC into every complete frame with a possible length that starts in b.
void repair_checksums(std::vector<std::uint8_t>& b) {
  for (std::size_t i = 0; i + 2 <= b.size(); ++i) {
    if (b[i] != board::kStart || b[i + 1] > board::kMaxPayload) continue;
    const std::size_t end = i + board::kHeaderBytes + b[i + 1];
    if (end + board::kCrcBytes > b.size()) continue;
    const std::uint16_t crc = board::crc16(b.data() + i + 1, end - i - 1);
    auv::fuzz::store_le16(b, end, crc);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const Run whole = auv::fuzz::parse_whole_and_chunked(
      data, size, parse, repair_checksums, [](const auto& a, const auto& b) { return same(a, b); });
  board::SequenceCheck seq;
  std::optional<std::uint8_t> last;
  for (std::size_t i = 0; i < whole.frames.size(); ++i) {
    const board::Frame& f = whole.frames[i];
    const std::optional<std::size_t> len = board::type_length(f.type);
    if (!len || *len != f.len) auv::fuzz::fail("a frame of an unknown type or the wrong length was delivered");
    if (std::any_of(f.payload.begin() + f.len, f.payload.end(), [](std::uint8_t b) { return b != 0; }))
      auv::fuzz::fail("payload not zero past its length");
    if (f.type == board::Setpoint::kType) round_trip<board::Setpoint>(f);
    else round_trip<board::Telemetry>(f);
    const board::SeqResult r = seq.observe(f.seq);
    if (r.accepted() && last && f.seq == *last) auv::fuzz::fail("the sequence check accepted a repeat");
    if (r.accepted()) last = f.seq;
  }
  if (seq.stats().old > whole.frames.size()) auv::fuzz::fail("sequence counters exceed the frames");
  return 0;
}
