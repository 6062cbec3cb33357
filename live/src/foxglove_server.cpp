#include "auv/live/foxglove_server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/uio.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <algorithm>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>
#include <unordered_map>

#include <spdlog/spdlog.h>

#include "http.hpp"
#include "auv/io/json.hpp"
#include "sha1.hpp"
#include "websocket.hpp"

namespace auv::live {

namespace json = io::json;  // the project's one JSON reader and quoting

namespace {

using Clock = std::chrono::steady_clock;

constexpr std::string_view kSubprotocol = "foxglove.websocket.v1";
/// Longest message a client may send (frame or reassembled message); beyond it: close 1009.
constexpr std::size_t kMaxClientMessage = 1u << 20;
/// Bytes read from one client per loop turn (so one busy client cannot starve the others).
constexpr std::size_t kReadPerTurn = 1u << 20;
/// How long a closing connection may go without progress (bytes written, or the peer's FIN).
constexpr auto kCloseTimeout = std::chrono::seconds(2);
/// Largest static file served (the dashboard's files are small).
constexpr std::size_t kMaxStaticFile = 64u << 20;
/// Binary opcodes (spec: "Binary messages").
constexpr std::uint8_t kServerMessageData = 0x01;
constexpr std::uint8_t kClientMessageData = 0x01;
/// Bytes before the payload of a MessageData: opcode, subscription id, log time.
constexpr std::size_t kMessageDataHeader = 1 + 4 + 8;
/// iovecs per sendmsg.
constexpr int kIovPerSend = 64;

void put_le32(char* out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out[i] = static_cast<char>(v >> (8 * i));
}
std::uint32_t get_le32(const char* in) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = v << 8 | static_cast<std::uint8_t>(in[i]);
  return v;
}

bool same_channel(const Channel& a, const Channel& b) {
  return a.id == b.id && a.topic == b.topic && a.encoding == b.encoding && a.schema_name == b.schema_name &&
         a.schema == b.schema && a.schema_encoding == b.schema_encoding;
}

std::string channel_json(const Channel& c) {
  return "{\"id\":" + std::to_string(c.id) + ",\"topic\":" + json::quote(c.topic) +
         ",\"encoding\":" + json::quote(c.encoding) + ",\"schemaName\":" + json::quote(c.schema_name) +
         ",\"schema\":" + json::quote(c.schema) + ",\"schemaEncoding\":" + json::quote(c.schema_encoding) + "}";
}

std::string status_json(int level, std::string_view message) {
  return "{\"op\":\"status\",\"level\":" + std::to_string(level) + ",\"message\":" + json::quote(message) + "}";
}

std::string text_frame(std::string_view json_text) { return ws::encode_frame(ws::Opcode::kText, json_text); }

void set_nonblocking(int fd) { ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK); }

/// A channel a client advertised.
struct ClientChannel {
  std::string topic;
  std::string encoding;
};

}  // namespace

struct FoxgloveServer::Impl {
  /// One connection. "io:" fields belong to the I/O thread alone; "mu:" fields are under mu_.
  struct Client {
    enum class State { kHttp, kWebSocket, kClosing };
    std::uint32_t id = 0;
    int fd = -1;
    State state = State::kHttp;                  // mu: written under mu_, read by the I/O thread freely
    std::string head;                            // io: the HTTP request head so far
    ws::Decoder decoder{kMaxClientMessage, true};  // io
    std::map<std::uint32_t, ClientChannel> client_channels;  // io: by client channel id
    std::map<std::uint32_t, std::uint32_t> subscriptions;     // mu: subscription id → channel id
    std::unordered_map<std::uint32_t, std::uint32_t> by_channel;  // mu: channel id → subscription id
    std::deque<std::string> out;                 // mu: frames queued, in order
    std::size_t out_bytes = 0;                   // mu
    std::map<std::uint32_t, std::string> newest;  // mu: over budget, the newest MessageData per subscription
    std::size_t sending_bytes = 0;               // mu: bytes the I/O thread holds in `sending`
    std::deque<std::string> sending;             // io: frames being written
    std::size_t send_offset = 0;                 // io: bytes of sending.front() written
    std::size_t sending_left = 0;                // io: bytes of `sending` not written yet
    bool was_websocket = false;                  // io: counted in clients_now
    bool shut = false;                           // io: our side is shut down (waiting for the peer's FIN)
    bool peer_eof = false;                       // io: the peer shut its side; nothing more to read
    bool dead = false;                           // io: to be removed
    Clock::time_point close_deadline{};          // io
  };

  ServerOptions options;
  std::string static_root;  // realpath of options.static_dir ("" when none)
  int listen_fd = -1;
  int wake_fd = -1;
  std::uint16_t bound_port = 0;
  std::thread thread;
  std::atomic<bool> running{false};
  std::atomic<bool> wake_pending{false};
  std::atomic<std::uint64_t> total_subscriptions{0};
  std::string session_id;

  mutable std::mutex mu;
  std::map<std::uint32_t, std::unique_ptr<Client>> clients;  // structure written by the I/O thread under mu
  std::map<std::uint32_t, Channel> channels;                 // mu
  std::map<std::string, std::string> metadata;               // mu
  std::shared_ptr<const ClientMessageHandler> handler;       // mu
  ServerStats stats;                                         // mu
  std::uint32_t next_client_id = 1;                          // io

  // Rate-limited warnings (I/O thread).
  Clock::time_point last_warn{};
  std::uint64_t suppressed_warnings = 0;

  void wake() {
    if (wake_pending.exchange(true)) return;
    const std::uint64_t one = 1;
    [[maybe_unused]] const auto n = ::write(wake_fd, &one, sizeof one);
  }

  void warn(const std::string& message) {
    const auto now = Clock::now();
    if (now - last_warn < std::chrono::seconds(1)) {
      ++suppressed_warnings;
      return;
    }
    if (suppressed_warnings > 0)
      spdlog::warn("live: {} ({} similar warnings suppressed in the last second)", message, suppressed_warnings);
    else
      spdlog::warn("live: {}", message);
    last_warn = now;
    suppressed_warnings = 0;
  }

  // ---- queueing (callers hold mu) ----

  void queue_locked(Client& c, std::string frame) {
    c.out_bytes += frame.size();
    c.out.push_back(std::move(frame));
  }

  /// A MessageData for subscription sub: queued, or (over budget) kept as the newest of sub.
  void queue_message_locked(Client& c, std::uint32_t sub, std::string frame) {
    if (c.out_bytes + c.sending_bytes + frame.size() <= options.max_queue_bytes && c.newest.empty()) {
      queue_locked(c, std::move(frame));
      ++stats.messages_sent;
      return;
    }
    auto [it, inserted] = c.newest.try_emplace(sub);
    if (!inserted) ++stats.messages_dropped;
    it->second = std::move(frame);
  }

  void unsubscribe_locked(Client& c, std::uint32_t sub) {
    const auto it = c.subscriptions.find(sub);
    if (it == c.subscriptions.end()) return;
    c.by_channel.erase(it->second);
    c.subscriptions.erase(it);
    c.newest.erase(sub);
    total_subscriptions.fetch_sub(1);
  }

  std::string server_info_locked() const {
    std::string s = "{\"op\":\"serverInfo\",\"name\":" + json::quote(options.name) + ",\"capabilities\":[";
    if (handler) s += "\"clientPublish\"";
    s += "],\"supportedEncodings\":[\"json\"],\"metadata\":{";
    bool first = true;
    for (const auto& [key, value] : metadata) {
      if (!first) s += ',';
      first = false;
      s += json::quote(key) + ":" + json::quote(value);
    }
    s += "},\"sessionId\":" + json::quote(session_id) + "}";
    return s;
  }

  static std::string advertise_json(const std::vector<const Channel*>& list) {
    std::string s = "{\"op\":\"advertise\",\"channels\":[";
    for (std::size_t i = 0; i < list.size(); ++i) s += (i ? "," : "") + channel_json(*list[i]);
    return s + "]}";
  }

  // ---- I/O-thread helpers that take mu ----

  void queue(Client& c, std::string frame) {
    std::lock_guard<std::mutex> lock(mu);
    queue_locked(c, std::move(frame));
  }

  void error_status(Client& c, const std::string& message) {
    {
      std::lock_guard<std::mutex> lock(mu);
      ++stats.protocol_errors;
      queue_locked(c, text_frame(status_json(2, message)));
    }
    warn("client " + std::to_string(c.id) + ": " + message);
  }

  /// Starts closing: nothing more is queued for c; what is queued is still written.
  void begin_close(Client& c, std::string last_frame = {}) {
    std::lock_guard<std::mutex> lock(mu);
    if (!last_frame.empty()) queue_locked(c, std::move(last_frame));
    if (c.state == Client::State::kClosing) return;
    c.state = Client::State::kClosing;
    total_subscriptions.fetch_sub(c.subscriptions.size());
    c.subscriptions.clear();
    c.by_channel.clear();
    c.newest.clear();
    c.close_deadline = Clock::now() + kCloseTimeout;
  }

  /// Answers a bad HTTP request (or handshake) with status and why, counts it and closes.
  void refuse_http(Client& c, int status, const std::string& why, std::string_view extra_headers = {}) {
    {
      std::lock_guard<std::mutex> lock(mu);
      ++stats.protocol_errors;
    }
    warn("client " + std::to_string(c.id) + ": " + why);
    begin_close(c, http::response(status, "text/plain; charset=utf-8", why + "\n", false, extra_headers));
  }

  void close_with(Client& c, std::uint16_t code, const std::string& reason) {
    begin_close(c, ws::encode_frame(ws::Opcode::kClose, ws::close_payload(code, reason)));
  }

  // ---- HTTP ----

  void serve_http(Client& c, const http::Request& req) {
    {
      std::lock_guard<std::mutex> lock(mu);
      ++stats.http_requests;
    }
    const bool head_only = req.method == "HEAD";
    auto reply = [&](int status, std::string_view type, std::string_view body) {
      begin_close(c, http::response(status, type, body, head_only));
    };
    auto error_page = [&](int status) {
      reply(status, "text/plain; charset=utf-8", std::to_string(status) + " " + std::string(http::reason(status)) + "\n");
    };
    if (req.method != "GET" && !head_only) return error_page(405);
    const http::PathResult path = http::resolve_path(req.target);
    if (path.status != 200) {
      warn("HTTP " + std::to_string(path.status) + " for " + req.target);
      return error_page(path.status);
    }
    if (static_root.empty()) return error_page(404);
    const std::string full = static_root + "/" + path.relative;
    char resolved[PATH_MAX];
    struct stat st {};
    if (!::realpath(full.c_str(), resolved) || ::stat(resolved, &st) != 0 || !S_ISREG(st.st_mode) ||
        static_cast<std::size_t>(st.st_size) > kMaxStaticFile)
      return error_page(404);
    if (std::string_view(resolved).rfind(static_root + "/", 0) != 0) return error_page(403);  // a symlink out
    std::ifstream in(resolved, std::ios::binary);
    std::ostringstream body;
    body << in.rdbuf();
    if (!in) return error_page(404);
    reply(200, http::content_type(path.relative), body.str());
  }

  void handshake(Client& c, const http::Request& req) {
    const std::string_view key = req.header("sec-websocket-key");
    const auto key_bytes = base64_decode(key);  // RFC 6455 §4.1: 16 random bytes, base64
    std::string why;
    if (req.method != "GET") why = "WebSocket handshake with method " + req.method;
    else if (!key_bytes || key_bytes->size() != 16) why = "WebSocket handshake without a valid Sec-WebSocket-Key";
    else if (req.header("sec-websocket-version") != "13") why = "WebSocket handshake without Sec-WebSocket-Version 13";
    if (!why.empty()) return refuse_http(c, 400, why, "Sec-WebSocket-Version: 13\r\n");
    std::string response =
        "HTTP/1.1 101 Switching Protocols\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Accept: " +
        ws::accept_key(key) + "\r\n";
    if (req.header_has_token("sec-websocket-protocol", kSubprotocol))
      response += "Sec-WebSocket-Protocol: " + std::string(kSubprotocol) + "\r\n";
    response += "\r\n";
    std::lock_guard<std::mutex> lock(mu);
    queue_locked(c, std::move(response));
    queue_locked(c, text_frame(server_info_locked()));
    std::vector<const Channel*> list;
    for (const auto& [id, channel] : channels) list.push_back(&channel);
    if (!list.empty()) queue_locked(c, text_frame(advertise_json(list)));
    c.state = Client::State::kWebSocket;
    c.was_websocket = true;
    ++stats.clients_now;
  }

  void on_head(Client& c, std::string_view head) {
    const auto req = http::parse_request(head);
    if (!req) return refuse_http(c, 400, "malformed HTTP request");
    if (req->header_has_token("upgrade", "websocket")) handshake(c, *req);
    else serve_http(c, *req);
  }

  // ---- Foxglove ops ----

  void on_json(Client& c, const std::string& text) {
    std::string error;
    const auto msg = json::parse(text, &error, json::Limits{32, kMaxClientMessage});
    if (!msg) return error_status(c, "invalid JSON: " + error);
    const json::Value* op = msg->get("op");
    if (!op || op->type != json::Value::Type::kString) return error_status(c, "a JSON message without a string \"op\"");
    const auto list = [&](const char* name) -> const json::Value* {
      const json::Value* v = msg->get(name);
      if (!v || v->type != json::Value::Type::kArray) {
        error_status(c, op->string + " without an array \"" + name + "\"");
        return nullptr;
      }
      return v;
    };
    if (op->string == "subscribe") {
      const json::Value* subs = list("subscriptions");
      if (!subs) return;
      for (const json::Value& s : subs->array) {
        std::uint32_t id = 0, channel = 0;
        const json::Value* idv = s.get("id");
        const json::Value* chv = s.get("channelId");
        if (!idv || !chv || !idv->as_u32(&id) || !chv->as_u32(&channel)) {
          error_status(c, "subscribe: a subscription needs an integer id and channelId");
          continue;
        }
        std::string problem;
        {
          std::lock_guard<std::mutex> lock(mu);
          if (c.state != Client::State::kWebSocket) return;
          if (!channels.count(channel)) problem = "subscribe: unknown channel " + std::to_string(channel);
          else if (c.subscriptions.count(id)) problem = "subscribe: subscription id " + std::to_string(id) + " is in use";
          else if (c.by_channel.count(channel)) problem = "subscribe: already subscribed to channel " + std::to_string(channel);
          if (problem.empty()) {
            c.subscriptions[id] = channel;
            c.by_channel[channel] = id;
            total_subscriptions.fetch_add(1);
          }
        }
        if (!problem.empty()) error_status(c, problem);
      }
    } else if (op->string == "unsubscribe") {
      const json::Value* ids = list("subscriptionIds");
      if (!ids) return;
      for (const json::Value& v : ids->array) {
        std::uint32_t id = 0;
        bool known = false;
        if (v.as_u32(&id)) {
          std::lock_guard<std::mutex> lock(mu);
          known = c.subscriptions.count(id) > 0;
          unsubscribe_locked(c, id);
        }
        if (!known) error_status(c, "unsubscribe: unknown subscription " + std::to_string(id));
      }
    } else if (op->string == "advertise") {
      bool publish_allowed = false;
      {
        std::lock_guard<std::mutex> lock(mu);
        publish_allowed = handler != nullptr;
      }
      if (!publish_allowed) return error_status(c, "advertise: this server has no clientPublish capability");
      const json::Value* chans = list("channels");
      if (!chans) return;
      for (const json::Value& ch : chans->array) {
        std::uint32_t id = 0;
        const json::Value* idv = ch.get("id");
        const json::Value* topic = ch.get("topic");
        const json::Value* encoding = ch.get("encoding");
        const json::Value* schema_name = ch.get("schemaName");
        const auto is_string = [](const json::Value* v) { return v && v->type == json::Value::Type::kString; };
        if (!idv || !idv->as_u32(&id) || !is_string(topic) || !is_string(encoding) || !is_string(schema_name)) {
          error_status(c, "advertise: a channel needs an integer id and string topic, encoding and schemaName");
          continue;
        }
        if (c.client_channels.count(id)) {
          error_status(c, "advertise: client channel " + std::to_string(id) + " is advertised already");
          continue;
        }
        c.client_channels[id] = ClientChannel{topic->string, encoding->string};
      }
    } else if (op->string == "unadvertise") {
      const json::Value* ids = list("channelIds");
      if (!ids) return;
      for (const json::Value& v : ids->array) {
        std::uint32_t id = 0;
        if (!v.as_u32(&id) || c.client_channels.erase(id) == 0)
          error_status(c, "unadvertise: unknown client channel " + std::to_string(id));
      }
    } else {
      error_status(c, "unsupported op \"" + op->string + "\"");
    }
  }

  void on_binary(Client& c, const std::string& data) {
    if (data.empty()) return error_status(c, "an empty binary message");
    if (static_cast<std::uint8_t>(data[0]) != kClientMessageData)
      return error_status(c, "unsupported binary opcode " + std::to_string(static_cast<std::uint8_t>(data[0])));
    if (data.size() < 5) return error_status(c, "a client MessageData shorter than 5 bytes");
    const std::uint32_t channel = get_le32(data.data() + 1);
    const auto it = c.client_channels.find(channel);
    if (it == c.client_channels.end()) return error_status(c, "MessageData on unknown client channel " + std::to_string(channel));
    std::shared_ptr<const ClientMessageHandler> h;
    {
      std::lock_guard<std::mutex> lock(mu);
      ++stats.client_messages;
      h = handler;
    }
    if (!h) return;
    ClientMessage m;
    m.client_id = c.id;
    m.topic = it->second.topic;
    m.encoding = it->second.encoding;
    m.payload = data.substr(5);
    (*h)(m);  // without mu: the handler may publish
  }

  void on_ws_bytes(Client& c, std::string_view bytes) {
    c.decoder.feed(bytes);
    ws::Message msg;
    for (;;) {
      if (c.state != Client::State::kWebSocket) return;
      const auto result = c.decoder.next(&msg);
      if (result == ws::Decoder::Result::kNeedMore) return;
      if (result == ws::Decoder::Result::kError) {
        {
          std::lock_guard<std::mutex> lock(mu);
          ++stats.protocol_errors;
        }
        warn("client " + std::to_string(c.id) + ": " + c.decoder.error() + ": closing");
        close_with(c, c.decoder.error_code(), c.decoder.error());
        return;
      }
      switch (msg.opcode) {
        case ws::Opcode::kText: on_json(c, msg.payload); break;
        case ws::Opcode::kBinary: on_binary(c, msg.payload); break;
        case ws::Opcode::kPing: queue(c, ws::encode_frame(ws::Opcode::kPong, msg.payload)); break;
        case ws::Opcode::kClose: {
          // Echo the status code (§5.5.1); a close without one is answered without one.
          const std::string echo = msg.payload.size() >= 2 ? msg.payload.substr(0, 2) : std::string();
          begin_close(c, ws::encode_frame(ws::Opcode::kClose, echo));
          return;
        }
        default: break;  // pong
      }
    }
  }

  // ---- sockets ----

  void read_client(Client& c) {
    char buf[65536];
    std::size_t total = 0;
    while (total < kReadPerTurn) {
      const ssize_t n = ::recv(c.fd, buf, sizeof buf, 0);
      if (n == 0) {  // the peer closed (or only shut its side: what we still owe it is written first)
        if (c.state == Client::State::kClosing && !c.shut && has_output(c)) c.peer_eof = true;
        else c.dead = true;
        return;
      }
      if (n < 0) {
        if (errno == EINTR) continue;
        if (errno != EAGAIN && errno != EWOULDBLOCK) c.dead = true;
        return;
      }
      total += static_cast<std::size_t>(n);
      const std::string_view bytes(buf, static_cast<std::size_t>(n));
      if (c.state == Client::State::kHttp) {
        c.head.append(bytes);
        const std::size_t end = c.head.find("\r\n\r\n");
        if (end == std::string::npos || end + 4 > http::kMaxHeaderBytes) {
          if (c.head.size() > http::kMaxHeaderBytes) refuse_http(c, 431, "HTTP request head longer than 16 KiB");
          continue;
        }
        const std::string head = c.head.substr(0, end + 4);
        const std::string rest = c.head.substr(end + 4);
        c.head.clear();
        c.head.shrink_to_fit();
        on_head(c, head);
        if (c.state == Client::State::kWebSocket && !rest.empty()) on_ws_bytes(c, rest);
      } else if (c.state == Client::State::kWebSocket) {
        on_ws_bytes(c, bytes);
      }  // closing: input is discarded
    }
  }

  /// Moves queued frames to the I/O thread's own list (under mu, only swaps and moves).
  void refill(Client& c) {
    std::lock_guard<std::mutex> lock(mu);
    if (c.sending.empty()) {
      c.send_offset = 0;
      c.sending.swap(c.out);
      c.sending_left = c.out_bytes;
      c.out_bytes = 0;
      if (c.sending.empty()) {  // the backlog is written: now the newest of each conflated subscription
        for (auto& [sub, frame] : c.newest) {
          c.sending_left += frame.size();
          c.sending.push_back(std::move(frame));
        }
        stats.messages_sent += c.newest.size();
        c.newest.clear();
      }
    }
    c.sending_bytes = c.sending_left;
  }

  bool has_output(Client& c) {
    if (!c.sending.empty()) return true;
    std::lock_guard<std::mutex> lock(mu);
    return !c.out.empty() || !c.newest.empty();
  }

  void flush(Client& c) {
    for (;;) {
      refill(c);
      if (c.sending.empty()) return;
      iovec iov[kIovPerSend];
      int count = 0;
      for (auto it = c.sending.begin(); it != c.sending.end() && count < kIovPerSend; ++it, ++count) {
        const std::size_t skip = count == 0 ? c.send_offset : 0;
        iov[count].iov_base = const_cast<char*>(it->data() + skip);
        iov[count].iov_len = it->size() - skip;
      }
      msghdr msg{};
      msg.msg_iov = iov;
      msg.msg_iovlen = static_cast<std::size_t>(count);
      const ssize_t n = ::sendmsg(c.fd, &msg, MSG_NOSIGNAL);
      if (n < 0) {
        if (errno == EINTR) continue;
        if (errno != EAGAIN && errno != EWOULDBLOCK) c.dead = true;
        return;
      }
      auto left = static_cast<std::size_t>(n);
      c.sending_left -= left;
      if (c.state == Client::State::kClosing) c.close_deadline = Clock::now() + kCloseTimeout;  // progress
      while (left > 0) {
        const std::size_t rest = c.sending.front().size() - c.send_offset;
        if (left < rest) {
          c.send_offset += left;
          break;
        }
        left -= rest;
        c.sending.pop_front();
        c.send_offset = 0;
      }
    }
  }

  void accept_clients() {
    for (;;) {
      const int fd = ::accept4(listen_fd, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (fd < 0) {
        if (errno == EINTR) continue;
        if (errno != EAGAIN && errno != EWOULDBLOCK) warn(std::string("accept: ") + std::strerror(errno));
        return;
      }
      const int one = 1;
      ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
      if (clients.size() >= options.max_clients) {
        const std::string busy = http::response(503, "text/plain; charset=utf-8", "503 too many clients\n");
        [[maybe_unused]] const auto n = ::send(fd, busy.data(), busy.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
        ::close(fd);
        warn("refused a connection: " + std::to_string(options.max_clients) + " clients already");
        continue;
      }
      auto c = std::make_unique<Client>();
      c->id = next_client_id++;
      c->fd = fd;
      std::lock_guard<std::mutex> lock(mu);
      ++stats.clients_connected;
      clients.emplace(c->id, std::move(c));
    }
  }

  void remove_client(std::map<std::uint32_t, std::unique_ptr<Client>>::iterator it) {
    Client& c = *it->second;
    ::close(c.fd);
    std::lock_guard<std::mutex> lock(mu);
    total_subscriptions.fetch_sub(c.subscriptions.size());
    if (c.was_websocket) --stats.clients_now;
    clients.erase(it);
  }

  void run() {
    std::vector<pollfd> fds;
    std::vector<Client*> polled;
    while (running.load()) {
      fds.clear();
      polled.clear();
      fds.push_back({listen_fd, POLLIN, 0});
      fds.push_back({wake_fd, POLLIN, 0});
      bool closing = false;
      for (auto& [id, c] : clients) {
        short events = c->peer_eof ? 0 : POLLIN;
        if (has_output(*c)) events |= POLLOUT;
        closing = closing || c->state == Client::State::kClosing;
        fds.push_back({c->fd, events, 0});
        polled.push_back(c.get());
      }
      const int ready = ::poll(fds.data(), fds.size(), closing ? 50 : -1);
      if (ready < 0 && errno != EINTR) {
        spdlog::error("live: poll failed: {}", std::strerror(errno));
        break;
      }
      if (fds[1].revents & POLLIN) {
        std::uint64_t count = 0;
        [[maybe_unused]] const auto n = ::read(wake_fd, &count, sizeof count);
        wake_pending.store(false);
      }
      if (!running.load()) break;
      for (std::size_t i = 0; i < polled.size(); ++i)
        if (fds[i + 2].revents & (POLLIN | POLLHUP | POLLERR)) read_client(*polled[i]);
      if (fds[0].revents & POLLIN) accept_clients();
      const auto now = Clock::now();
      for (auto it = clients.begin(); it != clients.end();) {
        Client& c = *it->second;
        if (!c.dead) flush(c);
        if (!c.dead && c.state == Client::State::kClosing) {
          if (!c.shut && !has_output(c)) {
            ::shutdown(c.fd, SHUT_WR);  // then wait for the peer's FIN so our last bytes are not reset
            c.shut = true;
            if (c.peer_eof) c.dead = true;
          }
          if (now >= c.close_deadline) c.dead = true;
        }
        if (c.dead) {
          auto next = std::next(it);
          remove_client(it);
          it = next;
        } else {
          ++it;
        }
      }
    }
    // Stopping: a best-effort going-away close to every WebSocket client, then close everything.
    const std::string bye = ws::encode_frame(ws::Opcode::kClose, ws::close_payload(ws::kCloseGoingAway, "server stopping"));
    while (!clients.empty()) {
      Client& c = *clients.begin()->second;
      if (c.state == Client::State::kWebSocket && c.sending.empty())
        [[maybe_unused]] const auto n = ::send(c.fd, bye.data(), bye.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
      remove_client(clients.begin());
    }
  }
};

FoxgloveServer::FoxgloveServer() : impl_(std::make_unique<Impl>()) {}

FoxgloveServer::~FoxgloveServer() { stop(); }

bool FoxgloveServer::start(const ServerOptions& options, std::string* error) {
  Impl& s = *impl_;
  const std::string where = options.address + ":" + std::to_string(options.port);
  const auto fail = [&](const std::string& why) {
    if (error) *error = "cannot serve on " + where + ": " + why;
    if (s.listen_fd >= 0) ::close(s.listen_fd);
    if (s.wake_fd >= 0) ::close(s.wake_fd);
    s.listen_fd = s.wake_fd = -1;
    return false;
  };
  if (s.thread.joinable()) return fail("the server is running already");
  s.options = options;
  s.static_root.clear();
  if (!options.static_dir.empty()) {
    char resolved[PATH_MAX];
    if (!::realpath(options.static_dir.c_str(), resolved)) return fail("static folder " + options.static_dir + ": " + std::strerror(errno));
    s.static_root = resolved;
  }
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(options.port);
  if (::inet_pton(AF_INET, options.address.c_str(), &addr.sin_addr) != 1) return fail("not an IPv4 address");
  s.listen_fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (s.listen_fd < 0) return fail(std::string("socket: ") + std::strerror(errno));
  const int one = 1;
  ::setsockopt(s.listen_fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (::bind(s.listen_fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0)
    return fail(std::string("bind: ") + std::strerror(errno));
  if (::listen(s.listen_fd, 64) != 0) return fail(std::string("listen: ") + std::strerror(errno));
  set_nonblocking(s.listen_fd);
  socklen_t len = sizeof addr;
  ::getsockname(s.listen_fd, reinterpret_cast<sockaddr*>(&addr), &len);
  s.bound_port = ntohs(addr.sin_port);
  s.wake_fd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (s.wake_fd < 0) return fail(std::string("eventfd: ") + std::strerror(errno));
  s.session_id = std::to_string(std::chrono::system_clock::now().time_since_epoch().count());
  s.wake_pending.store(false);
  s.running.store(true);
  s.thread = std::thread([&s] { s.run(); });
  return true;
}

void FoxgloveServer::stop() {
  Impl& s = *impl_;
  if (!s.thread.joinable()) return;
  s.running.store(false);
  s.wake_pending.store(false);
  s.wake();
  s.thread.join();
  ::close(s.listen_fd);
  ::close(s.wake_fd);
  s.listen_fd = s.wake_fd = -1;
}

std::uint16_t FoxgloveServer::port() const { return impl_->bound_port; }

void FoxgloveServer::advertise(const std::vector<Channel>& channels) {
  Impl& s = *impl_;
  std::map<std::uint32_t, Channel> next;
  for (const Channel& c : channels) next[c.id] = c;
  std::lock_guard<std::mutex> lock(s.mu);
  std::vector<std::uint32_t> removed;  // gone or changed: unadvertised (a changed one is advertised again)
  for (const auto& [id, old] : s.channels) {
    const auto it = next.find(id);
    if (it == next.end() || !same_channel(old, it->second)) removed.push_back(id);
  }
  std::vector<const Channel*> added;
  for (const auto& [id, channel] : next) {
    const auto it = s.channels.find(id);
    if (it == s.channels.end() || !same_channel(it->second, channel)) added.push_back(&channel);
  }
  if (removed.empty() && added.empty()) return;
  std::string unadvertise = "{\"op\":\"unadvertise\",\"channelIds\":[";
  for (std::size_t i = 0; i < removed.size(); ++i) unadvertise += (i ? "," : "") + std::to_string(removed[i]);
  unadvertise = text_frame(unadvertise + "]}");
  const std::string advertise = added.empty() ? std::string() : text_frame(Impl::advertise_json(added));
  for (auto& [client_id, c] : s.clients) {
    if (c->state != Impl::Client::State::kWebSocket) continue;
    for (const std::uint32_t id : removed) {
      const auto sub = c->by_channel.find(id);
      if (sub != c->by_channel.end()) s.unsubscribe_locked(*c, sub->second);
    }
    if (!removed.empty()) s.queue_locked(*c, unadvertise);
    if (!added.empty()) s.queue_locked(*c, advertise);
  }
  s.channels = std::move(next);  // after the loop: `added` points into next
  s.wake();
}

void FoxgloveServer::on_client_message(ClientMessageHandler handler) {
  std::lock_guard<std::mutex> lock(impl_->mu);
  impl_->handler = handler ? std::make_shared<const ClientMessageHandler>(std::move(handler)) : nullptr;
}

void FoxgloveServer::publish(std::uint32_t channel_id, std::uint64_t log_time_ns, std::string_view payload) {
  Impl& s = *impl_;
  if (s.total_subscriptions.load(std::memory_order_relaxed) == 0) return;
  // One frame for all; only the 4-byte subscription id differs per client.
  const std::size_t body = kMessageDataHeader + payload.size();
  const std::size_t header = ws::header_size(body);
  std::string frame(header + body, '\0');
  ws::write_header(frame.data(), ws::Opcode::kBinary, body);
  frame[header] = static_cast<char>(kServerMessageData);
  for (int i = 0; i < 8; ++i) frame[header + 5 + i] = static_cast<char>(log_time_ns >> (8 * i));
  std::memcpy(frame.data() + header + kMessageDataHeader, payload.data(), payload.size());
  bool queued = false;
  {
    std::lock_guard<std::mutex> lock(s.mu);
    for (auto& [id, c] : s.clients) {
      const auto it = c->by_channel.find(channel_id);
      if (it == c->by_channel.end()) continue;
      std::string copy = frame;
      put_le32(copy.data() + header + 1, it->second);
      s.queue_message_locked(*c, it->second, std::move(copy));
      queued = true;
    }
  }
  if (queued) s.wake();
}

bool FoxgloveServer::has_subscribers(std::uint32_t channel_id) const {
  const Impl& s = *impl_;
  if (s.total_subscriptions.load(std::memory_order_relaxed) == 0) return false;
  std::lock_guard<std::mutex> lock(s.mu);
  for (const auto& [id, c] : s.clients)
    if (c->by_channel.count(channel_id)) return true;
  return false;
}

void FoxgloveServer::send_status(std::uint32_t client_id, int level, const std::string& message) {
  Impl& s = *impl_;
  {
    std::lock_guard<std::mutex> lock(s.mu);
    for (auto& [id, c] : s.clients)
      if ((client_id == 0 || id == client_id) && c->state == Impl::Client::State::kWebSocket)
        s.queue_locked(*c, text_frame(status_json(level, message)));
  }
  s.wake();
}

ServerStats FoxgloveServer::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->stats;
}

void FoxgloveServer::set_metadata(const std::map<std::string, std::string>& metadata) {
  Impl& s = *impl_;
  {
    std::lock_guard<std::mutex> lock(s.mu);
    s.metadata = metadata;
    const std::string info = text_frame(s.server_info_locked());
    for (auto& [id, c] : s.clients)
      if (c->state == Impl::Client::State::kWebSocket) s.queue_locked(*c, info);
  }
  s.wake();
}

}  // namespace auv::live
