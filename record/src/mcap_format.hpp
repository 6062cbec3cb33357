#pragma once
// The MCAP wire format shared by the writer and the reader (https://mcap.dev/spec, version 0):
// the magic, the opcodes, and little-endian field encoding ("Serialization": fixed-width integers
// little-endian; String = uint32 byte length + bytes; Map and Array = uint32 byte length + entries).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace auv::record::format {

/// "Magic": 0x89 M C A P 0x30 \r \n, at both ends of the file.
inline constexpr std::string_view kMagic{"\x89MCAP0\r\n", 8};
/// Every record: opcode (1 byte) + content length (uint64) before its content.
inline constexpr std::size_t kRecordPrefix = 9;

/// "Records": the opcodes of format version 0.
enum Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

/// The record's name in the spec, for messages ("opcode 0x.." when unknown).
inline std::string op_name(std::uint8_t op) {
  static constexpr const char* kNames[] = {"",        "Header",     "Footer",          "Schema",
                                           "Channel", "Message",    "Chunk",           "MessageIndex",
                                           "ChunkIndex", "Attachment", "AttachmentIndex", "Statistics",
                                           "Metadata",   "MetadataIndex", "SummaryOffset", "DataEnd"};
  if (op >= 1 && op <= 0x0F) return kNames[op];
  static constexpr char kHex[] = "0123456789abcdef";
  return std::string("opcode 0x") + kHex[op >> 4] + kHex[op & 0xF];
}

// ---- writing: append little-endian fields to a buffer ----
template <class T>
inline void put(std::string& out, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i) out.push_back(static_cast<char>((static_cast<std::uint64_t>(v) >> (8 * i)) & 0xFFu));
}
inline void put_u8(std::string& out, std::uint8_t v) { put(out, v); }
inline void put_u16(std::string& out, std::uint16_t v) { put(out, v); }
inline void put_u32(std::string& out, std::uint32_t v) { put(out, v); }
inline void put_u64(std::string& out, std::uint64_t v) { put(out, v); }
/// Overwrites 8 bytes at pos with v (a length known only once the content is written).
inline void patch_u64(std::string& out, std::size_t pos, std::uint64_t v) {
  for (std::size_t i = 0; i < 8; ++i) out[pos + i] = static_cast<char>((v >> (8 * i)) & 0xFFu);
}
/// "String": uint32 byte length + UTF-8 bytes.
inline void put_string(std::string& out, std::string_view s) {
  put_u32(out, static_cast<std::uint32_t>(s.size()));
  out.append(s);
}

/// Appends one record: opcode, a length patched once fill(out) has appended the content.
template <class Fill>
inline void put_record(std::string& out, std::uint8_t op, Fill&& fill) {
  put_u8(out, op);
  const std::size_t length_at = out.size();
  put_u64(out, 0);
  fill(out);
  patch_u64(out, length_at, out.size() - length_at - 8);
}

/// Appends a Map or Array: a uint32 byte length patched once fill(out) has appended the entries.
template <class Fill>
inline void put_sized32(std::string& out, Fill&& fill) {
  const std::size_t length_at = out.size();
  put_u32(out, 0);
  fill(out);
  const std::uint64_t n = out.size() - length_at - 4;
  for (std::size_t i = 0; i < 4; ++i) out[length_at + i] = static_cast<char>((n >> (8 * i)) & 0xFFu);
}

// ---- reading: a bounds-checked cursor over a record's content ----
/// Reads fields in order; any read past the end sets ok = false and yields zeros/empties, so a
/// parser reads all its fields and checks ok once.
struct Cursor {
  std::string_view bytes;
  std::size_t pos = 0;
  bool ok = true;

  std::size_t left() const { return bytes.size() - pos; }
  bool need(std::uint64_t n) {
    if (ok && n <= left()) return true;
    ok = false;
    return false;
  }
  template <class T>
  T get() {
    if (!need(sizeof(T))) return T{};
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) v |= static_cast<std::uint64_t>(static_cast<std::uint8_t>(bytes[pos + i])) << (8 * i);
    pos += sizeof(T);
    return static_cast<T>(v);
  }
  std::uint8_t u8() { return get<std::uint8_t>(); }
  std::uint16_t u16() { return get<std::uint16_t>(); }
  std::uint32_t u32() { return get<std::uint32_t>(); }
  std::uint64_t u64() { return get<std::uint64_t>(); }
  /// n raw bytes (a view into bytes).
  std::string_view take(std::uint64_t n) {
    if (!need(n)) return {};
    const std::string_view v = bytes.substr(pos, static_cast<std::size_t>(n));
    pos += static_cast<std::size_t>(n);
    return v;
  }
  /// "String" (and uint32 length-prefixed Bytes).
  std::string_view string32() { return take(u32()); }
  /// uint64 length-prefixed Bytes.
  std::string_view bytes64() { return take(u64()); }
  /// The rest of the content.
  std::string_view rest() { return take(left()); }
};

}  // namespace auv::record::format
