#pragma once
/// SHA-1 (FIPS 180-4) and base64 (RFC 4648), only for the WebSocket handshake's
/// Sec-WebSocket-Accept (RFC 6455 §4.2.2): not for anything that needs a secure hash.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace auv::live {

/// The 20-byte SHA-1 digest of data.
std::array<std::uint8_t, 20> sha1(std::string_view data);

/// Standard base64 with '=' padding.
std::string base64_encode(std::string_view bytes);
/// Decodes padded standard base64; nullopt on any character, length or padding error.
std::optional<std::string> base64_decode(std::string_view text);

}  // namespace auv::live
