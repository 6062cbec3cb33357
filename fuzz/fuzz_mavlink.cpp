// libFuzzer target: the MAVLink 2 streaming parser (bridge/) on arbitrary bytes. The first byte
// picks a chunk size (low 7 bits) and whether to repair checksums first (high bit: every complete,
// unsigned frame of a known id gets its right CRC, so mutated payloads reach the decoder instead of
// stopping at the checksum); the rest is fed in chunks of that size and, separately, at once. Properties:
// the two feeds deliver the same frames and counters (chunking never changes a verdict); every
// frame is of a known id, zero past its length, and decodes to a message whose re-encoding parses
// back to the same message; the frame counter equals the frames delivered.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "auv/bridge/mavlink.hpp"
#include "fuzz_support.hpp"

namespace mav = auv::bridge::mavlink;

namespace {

using Run = auv::fuzz::ParseRun<mav::Frame, mav::ParserStats>;

Run parse(const std::uint8_t* data, std::size_t size, std::size_t chunk) {
  return auv::fuzz::parse_in_chunks<mav::Parser, mav::Frame, mav::ParserStats>(
      data, size, chunk, [](mav::Parser& p, auto& keep) { p.end_of_input(keep); });
}

bool same(const mav::ParserStats& a, const mav::ParserStats& b) {
  return a.frames == b.frames && a.bad_crc == b.bad_crc && a.unknown_id == b.unknown_id &&
         a.signed_refused == b.signed_refused && a.bad_flags == b.bad_flags && a.truncated == b.truncated &&
         a.garbage_bytes == b.garbage_bytes;
}

bool same(const mav::Frame& a, const mav::Frame& b) {
  return a.len == b.len && a.header.msgid == b.header.msgid && a.header.seq == b.header.seq &&
         a.header.sysid == b.header.sysid && a.header.compid == b.header.compid && a.payload == b.payload;
}

/// Encodes a decoded message again, parses that, and checks it decodes to the same encoding.
void round_trip(const mav::Frame& f, const mav::Message& m) {
  const mav::EncodedFrame e =
      std::visit([&](const auto& x) { return mav::encode(x, f.header.sysid, f.header.compid, f.header.seq); }, m);
  const Run again = parse(e.data(), e.size, e.size);
  if (again.frames.size() != 1 || again.stats.frames != 1) auv::fuzz::fail("a re-encoded message does not parse");
  const std::optional<mav::Message> back = mav::decode(again.frames[0]);
  if (!back || back->index() != m.index()) auv::fuzz::fail("a re-encoded message decodes to another id");
  const mav::EncodedFrame e2 =
      std::visit([&](const auto& x) { return mav::encode(x, f.header.sysid, f.header.compid, f.header.seq); }, *back);
  if (e2.size != e.size || std::memcmp(e2.data(), e.data(), e.size) != 0)
    auv::fuzz::fail("decode(encode(m)) is not m");
}

/// Writes the right CRC into every complete, unsigned frame of a known id that starts in b.
void repair_checksums(std::vector<std::uint8_t>& b) {
  for (std::size_t i = 0; i + mav::kHeaderBytes <= b.size(); ++i) {
    if (b[i] != mav::kStx || b[i + 2] != 0) continue;
    const std::size_t len = b[i + 1], end = i + mav::kHeaderBytes + len;
    const std::uint32_t id = b[i + 7] | static_cast<std::uint32_t>(b[i + 8]) << 8 | static_cast<std::uint32_t>(b[i + 9]) << 16;
    const std::optional<mav::MessageInfo> info = mav::message_info(id);
    if (!info || end + mav::kChecksumBytes > b.size()) continue;
    const std::uint16_t crc = mav::crc_accumulate(info->crc_extra, mav::crc16(b.data() + i + 1, end - i - 1));
    auv::fuzz::store_le16(b, end, crc);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const Run whole = auv::fuzz::parse_whole_and_chunked(
      data, size, parse, repair_checksums, [](const auto& a, const auto& b) { return same(a, b); });
  mav::SequenceTracker seq;
  for (std::size_t i = 0; i < whole.frames.size(); ++i) {
    const mav::Frame& f = whole.frames[i];
    if (!mav::message_info(f.header.msgid)) auv::fuzz::fail("a frame of an unknown id was delivered");
    if (f.header.incompat != 0) auv::fuzz::fail("a signed or flagged frame was delivered");
    if (std::any_of(f.payload.begin() + f.len, f.payload.end(), [](std::uint8_t b) { return b != 0; }))
      auv::fuzz::fail("payload not zero past its length");
    const std::optional<mav::Message> m = mav::decode(f);
    if (!m) auv::fuzz::fail("a delivered frame does not decode");
    round_trip(f, *m);
    seq.observe(f.header.sysid, f.header.compid, f.header.seq);
  }
  const mav::SeqStats& s = seq.stats();
  if (s.old + s.restarts + s.untracked > whole.frames.size()) auv::fuzz::fail("sequence counters exceed the frames");
  return 0;
}
