// CRC-32 as MCAP uses it (spec, "Footer"/"Chunk"/"Data End": CRC32): the IEEE 802.3 polynomial,
// reflected (0xEDB88320), initial value and final xor 0xFFFFFFFF. Table-driven, one byte at a time.
#include <array>

#include "auv/record/mcap.hpp"

namespace auv::record {
namespace {

std::array<std::uint32_t, 256> make_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}

}  // namespace

std::uint32_t crc32(std::string_view bytes, std::uint32_t crc) {
  static const std::array<std::uint32_t, 256> table = make_table();
  std::uint32_t c = crc ^ 0xFFFFFFFFu;  // crc is a finished value: undo its final xor to continue
  for (const char ch : bytes) c = table[(c ^ static_cast<std::uint8_t>(ch)) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

}  // namespace auv::record
