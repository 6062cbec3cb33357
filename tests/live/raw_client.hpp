#pragma once
// A WebSocket client over a raw TCP socket for the server tests: it writes exactly the bytes a
// test wants (fragments, unmasked frames, bad handshakes) and reads with deadlines, never sleeps.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "auv/io/json.hpp"
#include "websocket.hpp"

namespace auv::live::test {

namespace json = auv::io::json;


inline const std::uint8_t kClientMask[4] = {0x12, 0x34, 0x56, 0x78};

class RawClient {
 public:
  RawClient() = default;
  RawClient(const RawClient&) = delete;
  RawClient& operator=(const RawClient&) = delete;
  ~RawClient() { close(); }

  /// Connects to 127.0.0.1:port; rcvbuf > 0 shrinks the receive buffer first (a slow client).
  bool connect(std::uint16_t port, int rcvbuf = 0) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    if (rcvbuf > 0) ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
    const int one = 1;  // frames go out one send() each: no Nagle delay between them
    ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(port);
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    return ::connect(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
  }
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  int fd() const { return fd_; }

  bool send_all(std::string_view bytes) {
    while (!bytes.empty()) {
      const ssize_t n = ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL);
      if (n <= 0) return false;
      bytes.remove_prefix(static_cast<std::size_t>(n));
    }
    return true;
  }
  bool send_frame(ws::Opcode op, std::string_view payload, bool fin = true) {
    return send_all(ws::encode_frame(op, payload, fin, kClientMask));
  }
  bool send_text(std::string_view text) { return send_frame(ws::Opcode::kText, text); }

  /// Reads up to `max` bytes, waiting at most timeout; "" on timeout, nullopt on EOF/error.
  std::optional<std::string> read_some(std::chrono::milliseconds timeout, std::size_t max = 65536) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return std::string();
    std::string buf(max, '\0');
    const ssize_t n = ::recv(fd_, buf.data(), buf.size(), 0);
    if (n <= 0) return std::nullopt;
    buf.resize(static_cast<std::size_t>(n));
    return buf;
  }

  /// Everything until the server closes (an HTTP exchange), within timeout.
  std::string read_until_close(std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    std::string all;
    while (std::chrono::steady_clock::now() < deadline) {
      auto part = read_some(std::chrono::milliseconds(100));
      if (!part) break;
      all += *part;
    }
    return all;
  }

  /// Sends a WebSocket upgrade; returns the response head (through "\r\n\r\n"); bytes after it stay
  /// for read_message().
  std::string upgrade(const std::string& headers = "Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n",
                      const std::string& key = "dGhlIHNhbXBsZSBub25jZQ==") {
    send_all("GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
             "Sec-WebSocket-Key: " + key + "\r\nSec-WebSocket-Version: 13\r\n" + headers + "\r\n");
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    std::string got;
    while (std::chrono::steady_clock::now() < deadline) {
      const std::size_t end = got.find("\r\n\r\n");
      if (end != std::string::npos) {
        decoder_.feed(std::string_view(got).substr(end + 4));
        return got.substr(0, end + 4);
      }
      auto part = read_some(std::chrono::milliseconds(100));
      if (!part) break;
      got += *part;
    }
    return got;
  }

  /// The next message from the server (pings answered are not hidden: every frame is returned).
  std::optional<ws::Message> read_message(std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    ws::Message m;
    for (;;) {
      const auto r = decoder_.next(&m);
      if (r == ws::Decoder::Result::kMessage) return m;
      if (r == ws::Decoder::Result::kError) return std::nullopt;
      const auto now = std::chrono::steady_clock::now();
      if (now >= deadline) return std::nullopt;
      auto part = read_some(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now) +
                            std::chrono::milliseconds(1));
      if (!part) return std::nullopt;
      decoder_.feed(*part);
    }
  }

  /// The next text message parsed as JSON whose "op" is op (other messages are skipped).
  std::optional<json::Value> read_op(const std::string& op, std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      auto m = read_message(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()));
      if (!m) return std::nullopt;
      if (m->opcode != ws::Opcode::kText) continue;
      std::string error;
      auto v = json::parse(m->payload, &error);
      if (v && v->get("op") && v->get("op")->string == op) return v;
    }
    return std::nullopt;
  }

 private:
  int fd_ = -1;
  ws::Decoder decoder_{64u << 20, false};
};

}  // namespace auv::live::test
