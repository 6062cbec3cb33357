// libFuzzer target: the MCAP reader (record/, auv::record::read_mcap_bytes) on arbitrary bytes.
// The first byte's high bit repairs the file's checksums first (each uncompressed chunk's size and
// CRC, the Data End CRC and the footer's summary CRC), so mutated records get past the CRC checks to
// the record parsers; the rest is the file. Properties: only std::runtime_error, and only for bytes
// that do not start with the magic; complete exactly when no problem was found; the counters stay
// within the input; a damaged file names each problem's byte offset; reading a prefix of the input
// gives a prefix of the messages (nothing after a cut changes what came before it).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

#include "auv/record/mcap.hpp"
#include "fuzz_support.hpp"

namespace rec = auv::record;

namespace {

std::uint64_t get_le(const std::string& b, std::size_t at, std::size_t n) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(static_cast<std::uint8_t>(b[at + i])) << (8 * i);
  return v;
}

void set_le(std::string& b, std::size_t at, std::size_t n, std::uint64_t v) {
  for (std::size_t i = 0; i < n; ++i) b[at + i] = static_cast<char>((v >> (8 * i)) & 0xFFu);
}

/// Rewrites the checksums of every whole top-level record that has one (see the file comment).
void repair_checksums(std::string& b) {
  for (std::size_t at = 8; at + 9 <= b.size();) {
    const std::uint8_t op = static_cast<std::uint8_t>(b[at]);
    const std::uint64_t length = get_le(b, at + 1, 8);
    if (length > b.size() - at - 9) return;
    const std::size_t c = at + 9;
    if (op == 0x06 && length >= 40) {  // Chunk: times 16, size 8, crc 4, compression, records
      const std::uint64_t compression = get_le(b, c + 28, 4);
      if (compression == 0 && get_le(b, c + 32, 8) == length - 40) {
        set_le(b, c + 16, 8, length - 40);
        set_le(b, c + 24, 4, rec::crc32(std::string_view(b).substr(c + 40, length - 40)));
      }
    } else if (op == 0x0F && length >= 4) {  // Data End
      set_le(b, c, 4, rec::crc32(std::string_view(b).substr(0, at)));
    } else if (op == 0x02 && length >= 20) {  // Footer
      const std::uint64_t from = get_le(b, c, 8) != 0 ? get_le(b, c, 8) : at;
      if (from <= at) set_le(b, c + 16, 4, rec::crc32(std::string_view(b).substr(from, at + 25 - from)));
      return;
    }
    at += 9 + length;
  }
}

bool starts_with_magic(std::string_view b) { return b.substr(0, 8) == std::string_view("\x89MCAP0\r\n", 8); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  std::string bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  if (data[0] & 0x80u) repair_checksums(bytes);
  if (!starts_with_magic(bytes)) {
    bool threw = false;
    auv::fuzz::only_throws<std::runtime_error>([&] {
      threw = true;
      rec::read_mcap_bytes(bytes, "fuzz.mcap");
      threw = false;
    });
    if (!threw) auv::fuzz::fail("bytes without the magic were accepted");
    return 0;
  }
  rec::McapFile f;
  auv::fuzz::only_throws<std::exception>([&] {
    try {
      f = rec::read_mcap_bytes(bytes, "fuzz.mcap");
    } catch (const std::exception& e) {
      auv::fuzz::fail(std::string("read_mcap_bytes threw on a file with the magic: ") + e.what());
    }
  });
  const rec::McapReadReport& r = f.report;
  if (r.complete != r.problems.empty()) auv::fuzz::fail("complete disagrees with the problems found");
  if (r.file_size != bytes.size() || r.valid_bytes > r.file_size) auv::fuzz::fail("sizes past the input");
  if ((r.chunks + r.bad_chunks) * 9 > bytes.size()) auv::fuzz::fail("more chunks than the input can hold");
  for (const std::string& p : r.problems)
    if (p.rfind("byte ", 0) != 0) auv::fuzz::fail("a problem without its byte offset: " + p);
  if (r.describe(f.messages.size()).empty()) auv::fuzz::fail("an empty description");
  const std::size_t cut = std::max<std::size_t>(8, bytes.size() / 2);
  const rec::McapFile half = rec::read_mcap_bytes(std::string_view(bytes).substr(0, cut), "fuzz.mcap");
  const auto same = [](const rec::McapMessage& a, const rec::McapMessage& b) {
    return a.channel_id == b.channel_id && a.sequence == b.sequence && a.log_time == b.log_time && a.data == b.data;
  };
  if (half.messages.size() > f.messages.size() ||
      !std::equal(half.messages.begin(), half.messages.end(), f.messages.begin(), same))
    auv::fuzz::fail("the messages of a prefix are not a prefix of the messages");
  return 0;
}
