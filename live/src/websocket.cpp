#include "websocket.hpp"

#include "sha1.hpp"
#include "auv/io/utf8.hpp"

namespace auv::live::ws {

using io::utf8_char_length;

namespace {

/// RFC 6455 §1.3: the GUID appended to the client's key.
constexpr std::string_view kGuid = "258EAFA5-E914-47DA-95CA-C5AB0DC85B11";
/// Longest control-frame payload (§5.5).
constexpr std::size_t kMaxControlPayload = 125;

bool is_control(Opcode op) { return (static_cast<std::uint8_t>(op) & 0x8u) != 0; }

}  // namespace

bool valid_utf8(std::string_view text) {
  const auto* p = reinterpret_cast<const unsigned char*>(text.data());
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t len = utf8_char_length(p + i, text.size() - i);
    if (len == 0) return false;
    i += len;
  }
  return true;
}

std::string accept_key(std::string_view client_key) {
  std::string text(client_key);
  text += kGuid;
  const auto digest = sha1(text);
  return base64_encode(std::string_view(reinterpret_cast<const char*>(digest.data()), digest.size()));
}

std::size_t header_size(std::size_t payload_size) {
  return payload_size < 126 ? 2 : payload_size <= 0xFFFF ? 4 : 10;
}

void write_header(char* out, Opcode opcode, std::size_t payload_size, bool fin) {
  out[0] = static_cast<char>((fin ? 0x80u : 0u) | static_cast<std::uint8_t>(opcode));
  if (payload_size < 126) {
    out[1] = static_cast<char>(payload_size);
  } else if (payload_size <= 0xFFFF) {
    out[1] = 126;
    out[2] = static_cast<char>(payload_size >> 8);
    out[3] = static_cast<char>(payload_size & 0xFFu);
  } else {
    out[1] = 127;
    const auto n = static_cast<std::uint64_t>(payload_size);
    for (int i = 0; i < 8; ++i) out[2 + i] = static_cast<char>(n >> (56 - 8 * i));
  }
}

std::string encode_frame(Opcode opcode, std::string_view payload, bool fin, const std::uint8_t* mask) {
  const std::size_t header = header_size(payload.size());
  std::string out(header + (mask ? 4 : 0) + payload.size(), '\0');
  write_header(out.data(), opcode, payload.size(), fin);
  if (!mask) {
    out.replace(header, payload.size(), payload);
    return out;
  }
  out[1] = static_cast<char>(out[1] | 0x80);
  for (int i = 0; i < 4; ++i) out[header + i] = static_cast<char>(mask[i]);
  for (std::size_t i = 0; i < payload.size(); ++i)
    out[header + 4 + i] = static_cast<char>(static_cast<std::uint8_t>(payload[i]) ^ mask[i % 4]);
  return out;
}

std::string close_payload(std::uint16_t code, std::string_view reason) {
  std::string out;
  out += static_cast<char>(code >> 8);
  out += static_cast<char>(code & 0xFFu);
  out += reason.substr(0, kMaxControlPayload - 2);
  return out;
}

void Decoder::feed(std::string_view bytes) {
  if (offset_ > 0 && offset_ == buffer_.size()) {
    buffer_.clear();
    offset_ = 0;
  } else if (offset_ > 65536 && offset_ * 2 > buffer_.size()) {
    buffer_.erase(0, offset_);
    offset_ = 0;
  }
  buffer_.append(bytes);
}

Decoder::Result Decoder::fail(std::uint16_t code, std::string reason) {
  error_code_ = code;
  error_ = std::move(reason);
  return Result::kError;
}

Decoder::Result Decoder::next(Message* out) {
  if (error_code_ != 0) return Result::kError;
  for (;;) {
    const std::size_t avail = buffer_.size() - offset_;
    if (avail < 2) return Result::kNeedMore;
    const auto* p = reinterpret_cast<const std::uint8_t*>(buffer_.data() + offset_);
    const bool fin = (p[0] & 0x80u) != 0;
    if ((p[0] & 0x70u) != 0) return fail(kCloseProtocolError, "reserved bits set (no extension was negotiated)");
    const auto opcode = static_cast<Opcode>(p[0] & 0x0Fu);
    switch (opcode) {
      case Opcode::kContinuation: case Opcode::kText: case Opcode::kBinary:
      case Opcode::kClose: case Opcode::kPing: case Opcode::kPong: break;
      default: return fail(kCloseProtocolError, "unknown opcode " + std::to_string(p[0] & 0x0Fu));
    }
    const bool masked = (p[1] & 0x80u) != 0;
    if (masked != require_mask_) return fail(kCloseProtocolError, masked ? "masked frame" : "unmasked frame from a client");
    std::uint64_t len = p[1] & 0x7Fu;
    std::size_t pos = 2;
    if (len == 126) {
      if (avail < 4) return Result::kNeedMore;
      len = std::uint64_t{p[2]} << 8 | p[3];
      pos = 4;
    } else if (len == 127) {
      if (avail < 10) return Result::kNeedMore;
      len = 0;
      for (int i = 0; i < 8; ++i) len = len << 8 | p[2 + i];
      if (len >> 63) return fail(kCloseProtocolError, "64-bit length with the top bit set");
      pos = 10;
    }
    if (is_control(opcode)) {
      if (!fin) return fail(kCloseProtocolError, "fragmented control frame");
      if (len > kMaxControlPayload) return fail(kCloseProtocolError, "control frame longer than 125 bytes");
    } else {
      if (opcode == Opcode::kContinuation && !in_message_) return fail(kCloseProtocolError, "continuation without a message");
      if (opcode != Opcode::kContinuation && in_message_) return fail(kCloseProtocolError, "new message inside a fragmented one");
      const std::uint64_t so_far = in_message_ ? message_.size() : 0;
      if (len > max_message_ || so_far + len > max_message_)
        return fail(kCloseTooBig, "message longer than " + std::to_string(max_message_) + " bytes");
    }
    const std::size_t mask_pos = pos;
    if (masked) pos += 4;
    if (avail < pos + len) return Result::kNeedMore;
    std::string_view body(buffer_.data() + offset_ + pos, static_cast<std::size_t>(len));
    std::string payload(body);
    if (masked)
      for (std::size_t i = 0; i < payload.size(); ++i) payload[i] = static_cast<char>(payload[i] ^ p[mask_pos + i % 4]);
    offset_ += pos + static_cast<std::size_t>(len);
    if (is_control(opcode)) {
      out->opcode = opcode;
      out->payload = std::move(payload);
      return Result::kMessage;
    }
    if (opcode != Opcode::kContinuation) {
      message_opcode_ = opcode;
      message_ = std::move(payload);
    } else {
      message_ += payload;
    }
    in_message_ = !fin;
    if (fin) {
      if (message_opcode_ == Opcode::kText && !valid_utf8(message_))
        return fail(kCloseInvalidData, "a text message that is not UTF-8");
      out->opcode = message_opcode_;
      out->payload = std::move(message_);
      message_.clear();
      return Result::kMessage;
    }
  }
}

}  // namespace auv::live::ws
