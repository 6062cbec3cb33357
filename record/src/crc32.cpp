// CRC-32 as MCAP uses it (spec, "Footer"/"Chunk"/"Data End": CRC32): the IEEE 802.3 polynomial,
// reflected (0xEDB88320), initial value and final xor 0xFFFFFFFF, which is zlib's crc32. Every chunk is
// checksummed once uncompressed and once in the data section; zlib's braided loop takes 7.4 ms for a
// fault1 recording's 45.8 MB where slicing-by-8 took 17.4 ms (2026-12-25, this project's 2-core VM).
#include <zlib.h>

#include "auv/record/mcap.hpp"

namespace auv::record {

std::uint32_t crc32(std::string_view bytes, std::uint32_t crc) {
  // crc32_z continues from a finished value, as this function's crc does; it takes the length as size_t.
  return static_cast<std::uint32_t>(
      ::crc32_z(crc, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<z_size_t>(bytes.size())));
}

}  // namespace auv::record
