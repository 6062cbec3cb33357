#pragma once
/// RFC 6455 WebSocket pieces without I/O: the handshake's accept key, frame encoding and a
/// streaming decoder that checks the framing rules and reassembles fragmented messages.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace auv::live::ws {

/// Frame opcodes (RFC 6455 §5.2).
enum class Opcode : std::uint8_t { kContinuation = 0x0, kText = 0x1, kBinary = 0x2, kClose = 0x8, kPing = 0x9, kPong = 0xA };

/// Close status codes we send (RFC 6455 §7.4.1).
inline constexpr std::uint16_t kCloseNormal = 1000;
inline constexpr std::uint16_t kCloseGoingAway = 1001;
inline constexpr std::uint16_t kCloseProtocolError = 1002;
inline constexpr std::uint16_t kCloseInvalidData = 1007;
inline constexpr std::uint16_t kCloseTooBig = 1009;

/// Sec-WebSocket-Accept for a client's Sec-WebSocket-Key: base64(SHA-1(key + the RFC's GUID)).
std::string accept_key(std::string_view client_key);

/// Whether text is well-formed UTF-8 (no overlong forms, surrogates or code points past U+10FFFF).
bool valid_utf8(std::string_view text);

/// Bytes of a frame header for a payload of this size (unmasked: 2, 4 or 10).
std::size_t header_size(std::size_t payload_size);
/// Writes an unmasked frame header into out (header_size(payload_size) bytes).
void write_header(char* out, Opcode opcode, std::size_t payload_size, bool fin = true);
/// One whole frame: header (with the mask key when mask is not null, as a client sends) and payload.
std::string encode_frame(Opcode opcode, std::string_view payload, bool fin = true, const std::uint8_t* mask = nullptr);
/// A close frame's payload: the status code (big-endian) and a reason (cut to fit 125 bytes).
std::string close_payload(std::uint16_t code, std::string_view reason);

/// What the decoder produced: a whole data message (text or binary, fragments joined), or one
/// control frame (close, ping, pong; they may arrive between the fragments of a message).
struct Message {
  Opcode opcode = Opcode::kText;
  std::string payload;
};

/// A streaming decoder of one connection's frames.
class Decoder {
 public:
  enum class Result { kNeedMore, kMessage, kError };

  /// max_message: bytes of one (reassembled) message; require_mask: frames must be masked (a
  /// server decoding a client, §5.1) or must not be (a client decoding a server).
  Decoder(std::size_t max_message, bool require_mask) : max_message_(max_message), require_mask_(require_mask) {}

  /// Appends received bytes.
  void feed(std::string_view bytes);
  /// The next message or control frame into *out; kError sets error_code()/error() and stays there.
  Result next(Message* out);
  /// The close code to send after kError: 1002 (framing), 1007 (a text message that is not UTF-8)
  /// or 1009 (too big).
  std::uint16_t error_code() const { return error_code_; }
  const std::string& error() const { return error_; }

 private:
  Result fail(std::uint16_t code, std::string reason);

  std::size_t max_message_;
  bool require_mask_;
  std::string buffer_;         ///< received, not yet decoded (from offset_)
  std::size_t offset_ = 0;
  bool in_message_ = false;    ///< a fragmented message has started
  Opcode message_opcode_ = Opcode::kText;
  std::string message_;        ///< fragments so far
  std::uint16_t error_code_ = 0;
  std::string error_;
};

}  // namespace auv::live::ws
