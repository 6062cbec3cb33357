#pragma once
/// The UTF-8 rule shared by the WebSocket decoder (text frames must be UTF-8, RFC 6455 §8.1) and
/// the JSON writer (what the live server sends in text frames must be, too).
#include <cstddef>
#include <cstdint>

namespace auv::io {

/// Bytes of the well-formed UTF-8 character at p (n bytes available), or 0 when it is not one
/// (a stray continuation byte, an overlong form, a surrogate, past U+10FFFF or cut short).
inline std::size_t utf8_char_length(const unsigned char* p, std::size_t n) {
  if (n == 0) return 0;
  const std::uint8_t b = p[0];
  if (b < 0x80) return 1;
  std::size_t len = 0;
  std::uint32_t cp = 0, min = 0;
  if ((b & 0xE0) == 0xC0) len = 2, cp = b & 0x1Fu, min = 0x80;
  else if ((b & 0xF0) == 0xE0) len = 3, cp = b & 0x0Fu, min = 0x800;
  else if ((b & 0xF8) == 0xF0) len = 4, cp = b & 0x07u, min = 0x10000;
  else return 0;
  if (len > n) return 0;
  for (std::size_t k = 1; k < len; ++k) {
    if ((p[k] & 0xC0) != 0x80) return 0;
    cp = cp << 6 | (p[k] & 0x3Fu);
  }
  if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  return len;
}

}  // namespace auv::io
