// FoxgloveServer in-process over raw sockets: the handshake, the Foxglove ops, the exact bytes of
// MessageData, errors answered with a status, fragmented client messages, HTTP, a slow client and
// stop() with clients connected.
#include <catch2/catch.hpp>

#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <thread>

#include "auv/live/foxglove_server.hpp"
#include "raw_client.hpp"

using namespace auv::live;
namespace json = auv::io::json;
using auv::live::test::RawClient;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

namespace {

std::vector<Channel> test_channels() {
  Channel a;
  a.id = 1;
  a.topic = "auv_VehicleState";
  a.schema_name = "auv_msgs::VehicleState";
  a.schema = R"({"type":"object","properties":{"t":{"type":"number"}},"required":["t"]})";
  Channel b = a;
  b.id = 2;
  b.topic = "auv_ControllerStatus";
  b.schema_name = "auv_msgs::ControllerStatus";
  return {a, b};
}

/// Waits (bounded) for a condition on the server's side.
template <class Pred>
bool wait_for(Pred pred, std::chrono::milliseconds timeout = 5s) {
  const auto deadline = Clock::now() + timeout;
  while (!pred()) {
    if (Clock::now() > deadline) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

struct Fixture {
  FoxgloveServer server;
  ServerOptions options;
  explicit Fixture(bool client_publish = false, std::size_t max_queue = 4u << 20, std::size_t max_clients = 16) {
    options.port = 0;
    options.name = "test-server";
    options.static_dir = AUV_TEST_LIVE_WWW;
    options.max_queue_bytes = max_queue;
    options.max_clients = max_clients;
    server.advertise(test_channels());
    if (client_publish) server.on_client_message([](const ClientMessage&) {});
    std::string error;
    REQUIRE(server.start(options, &error));
    REQUIRE(server.port() != 0);
  }
};

/// A client that did the handshake and read serverInfo and advertise.
void open_session(RawClient& c, std::uint16_t port) {
  REQUIRE(c.connect(port));
  const std::string head = c.upgrade();
  REQUIRE(head.rfind("HTTP/1.1 101", 0) == 0);
  REQUIRE(c.read_op("serverInfo"));
  REQUIRE(c.read_op("advertise"));
}

std::string message_data(std::uint32_t sub, std::uint64_t t, std::string_view payload) {
  std::string out(1, '\x01');
  for (int i = 0; i < 4; ++i) out += static_cast<char>(sub >> (8 * i));
  for (int i = 0; i < 8; ++i) out += static_cast<char>(t >> (8 * i));
  return out + std::string(payload);
}

std::optional<json::Value> status_after(RawClient& c, const std::string& text) {
  c.send_text(text);
  return c.read_op("status");
}

}  // namespace

TEST_CASE("handshake, serverInfo, advertise, subscribe and exact MessageData bytes", "[live][server]") {
  Fixture f(true);
  f.server.set_metadata({{"auv.faults", "thruster 3 lost"}});
  RawClient c;
  REQUIRE(c.connect(f.server.port()));
  const std::string head = c.upgrade();
  CHECK(head.rfind("HTTP/1.1 101 Switching Protocols\r\n", 0) == 0);
  CHECK(head.find("Sec-WebSocket-Accept: s3pPLMBiTxaQ9kYGzzhZRbK+xOo=\r\n") != std::string::npos);
  CHECK(head.find("Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n") != std::string::npos);

  const auto info = c.read_op("serverInfo");
  REQUIRE(info);
  CHECK(info->get("name")->string == "test-server");
  REQUIRE(info->get("capabilities")->array.size() == 1);
  CHECK(info->get("capabilities")->array[0].string == "clientPublish");
  CHECK(info->get("supportedEncodings")->array.at(0).string == "json");
  CHECK(info->get("metadata")->get("auv.faults")->string == "thruster 3 lost");
  CHECK(info->get("sessionId")->type == json::Value::Type::kString);

  const auto adv = c.read_op("advertise");
  REQUIRE(adv);
  const auto& chans = adv->get("channels")->array;
  REQUIRE(chans.size() == 2);
  CHECK(chans[0].get("id")->number == 1);
  CHECK(chans[0].get("topic")->string == "auv_VehicleState");
  CHECK(chans[0].get("encoding")->string == "json");
  CHECK(chans[0].get("schemaName")->string == "auv_msgs::VehicleState");
  CHECK(chans[0].get("schemaEncoding")->string == "jsonschema");
  CHECK(chans[0].get("schema")->string == test_channels()[0].schema);
  CHECK(f.server.stats().clients_now == 1);

  CHECK_FALSE(f.server.has_subscribers(1));
  f.server.publish(1, 5, "{\"t\":0}");  // nobody subscribed: nothing is sent
  c.send_text(R"({"op":"subscribe","subscriptions":[{"id":7,"channelId":1}]})");
  REQUIRE(wait_for([&] { return f.server.has_subscribers(1); }));
  CHECK_FALSE(f.server.has_subscribers(2));
  f.server.publish(2, 6, "{\"t\":1}");  // not subscribed
  f.server.publish(1, 0x0102030405060708ull, "{\"t\":2.5}");
  auto m = c.read_message();
  REQUIRE(m);
  CHECK(m->opcode == ws::Opcode::kBinary);
  CHECK(m->payload == message_data(7, 0x0102030405060708ull, "{\"t\":2.5}"));
  // A payload over 64 KiB (64-bit frame length) arrives whole.
  const std::string big(70000, 'x');
  f.server.publish(1, 9, big);
  m = c.read_message();
  REQUIRE(m);
  CHECK(m->payload == message_data(7, 9, big));
  CHECK(f.server.stats().messages_sent == 2);

  // Metadata changes reach connected clients as a new serverInfo with the same session.
  f.server.set_metadata({{"auv.faults", "none"}});
  const auto info2 = c.read_op("serverInfo");
  REQUIRE(info2);
  CHECK(info2->get("metadata")->get("auv.faults")->string == "none");
  CHECK(info2->get("sessionId")->string == info->get("sessionId")->string);

  c.send_text(R"({"op":"unsubscribe","subscriptionIds":[7]})");
  REQUIRE(wait_for([&] { return !f.server.has_subscribers(1); }));
  CHECK(f.server.stats().protocol_errors == 0);
}

TEST_CASE("bad requests get an error status and the connection stays", "[live][server]") {
  Fixture f;
  RawClient c;
  open_session(c, f.server.port());
  const std::pair<const char*, const char*> cases[] = {
      {"{not json", "invalid JSON"},
      {R"({"no":"op"})", "op"},
      {R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":99}]})", "unknown channel 99"},
      {R"({"op":"subscribe","subscriptions":[{"id":"1","channelId":1}]})", "integer id"},
      {R"({"op":"subscribe"})", "array"},
      {R"({"op":"unsubscribe","subscriptionIds":[42]})", "unknown subscription 42"},
      {R"({"op":"advertise","channels":[{"id":1,"topic":"t","encoding":"json","schemaName":"s"}]})", "clientPublish"},
      {R"({"op":"getParameters","parameterNames":[]})", "unsupported op"},
  };
  std::uint64_t errors = 0;
  for (const auto& [request, expected] : cases) {
    INFO(request);
    const auto status = status_after(c, request);
    REQUIRE(status);
    CHECK(status->get("level")->number == 2);
    CHECK(status->get("message")->string.find(expected) != std::string::npos);
    ++errors;
    CHECK(f.server.stats().protocol_errors == errors);
  }
  c.send_text(R"({"op":"subscribe","subscriptions":[{"id":3,"channelId":2}]})");
  REQUIRE(wait_for([&] { return f.server.has_subscribers(2); }));
  auto status = status_after(c, R"({"op":"subscribe","subscriptions":[{"id":3,"channelId":1}]})");
  REQUIRE(status);
  CHECK(status->get("message")->string.find("in use") != std::string::npos);
  status = status_after(c, R"({"op":"subscribe","subscriptions":[{"id":4,"channelId":2}]})");
  REQUIRE(status);
  CHECK(status->get("message")->string.find("already subscribed") != std::string::npos);
  // Binary without the capability: no client channel exists.
  c.send_frame(ws::Opcode::kBinary, std::string("\x01\x05\x00\x00\x00{}", 7));
  status = c.read_op("status");
  REQUIRE(status);
  CHECK(status->get("message")->string.find("unknown client channel 5") != std::string::npos);
  // Still served.
  f.server.publish(2, 1, "{}");
  const auto m = c.read_message();
  REQUIRE(m);
  CHECK(m->payload == message_data(3, 1, "{}"));
  // send_status reaches the client.
  f.server.send_status(0, 1, "stack degraded");
  status = c.read_op("status");
  REQUIRE(status);
  CHECK(status->get("level")->number == 1);
  CHECK(status->get("message")->string == "stack degraded");
}

TEST_CASE("client publish: advertise, binary MessageData, unadvertise", "[live][server]") {
  Fixture f;
  std::mutex mu;
  std::condition_variable cv;
  std::vector<ClientMessage> got;
  f.server.on_client_message([&](const ClientMessage& m) {
    std::lock_guard<std::mutex> lock(mu);
    got.push_back(m);
    cv.notify_all();
  });
  RawClient c;
  open_session(c, f.server.port());
  c.send_text(R"({"op":"advertise","channels":[{"id":3,"topic":"/cmd","encoding":"json","schemaName":"Cmd"}]})");
  c.send_frame(ws::Opcode::kBinary, std::string("\x01\x03\x00\x00\x00{\"depth\":2}", 16));
  {
    std::unique_lock<std::mutex> lock(mu);
    REQUIRE(cv.wait_for(lock, 5s, [&] { return !got.empty(); }));
    CHECK(got[0].topic == "/cmd");
    CHECK(got[0].encoding == "json");
    CHECK(got[0].payload == "{\"depth\":2}");
    CHECK(got[0].client_id != 0);
  }
  CHECK(f.server.stats().client_messages == 1);
  auto status = status_after(c, R"({"op":"advertise","channels":[{"id":3,"topic":"/x","encoding":"json","schemaName":"X"}]})");
  REQUIRE(status);
  CHECK(status->get("message")->string.find("advertised already") != std::string::npos);
  c.send_text(R"({"op":"unadvertise","channelIds":[3]})");
  c.send_frame(ws::Opcode::kBinary, std::string("\x01\x03\x00\x00\x00{}", 7));
  status = c.read_op("status");
  REQUIRE(status);
  CHECK(status->get("message")->string.find("unknown client channel 3") != std::string::npos);
  CHECK(f.server.stats().client_messages == 1);
}

TEST_CASE("fragmented text messages with control frames between the fragments", "[live][server]") {
  Fixture f;
  RawClient c;
  open_session(c, f.server.port());
  // The reference implementations fragment; here in three pieces with a ping in the middle.
  c.send_frame(ws::Opcode::kText, R"({"op":"subscribe",)", false);
  c.send_frame(ws::Opcode::kPing, "hello");
  c.send_frame(ws::Opcode::kContinuation, R"("subscriptions":[{"id":11,)", false);
  c.send_frame(ws::Opcode::kContinuation, R"("channelId":2}]})", true);
  auto m = c.read_message();
  REQUIRE(m);
  CHECK(m->opcode == ws::Opcode::kPong);
  CHECK(m->payload == "hello");
  REQUIRE(wait_for([&] { return f.server.has_subscribers(2); }));
  f.server.publish(2, 42, "{\"a\":1}");
  m = c.read_message();
  REQUIRE(m);
  CHECK(m->payload == message_data(11, 42, "{\"a\":1}"));
  CHECK(f.server.stats().protocol_errors == 0);
}

TEST_CASE("framing violations close the connection with 1002 or 1009", "[live][server]") {
  Fixture f;
  const auto close_code = [&](const std::string& bytes) -> int {
    RawClient c;
    open_session(c, f.server.port());
    c.send_all(bytes);
    for (;;) {
      auto m = c.read_message();
      if (!m) return -1;
      if (m->opcode == ws::Opcode::kClose && m->payload.size() >= 2)
        return static_cast<std::uint8_t>(m->payload[0]) << 8 | static_cast<std::uint8_t>(m->payload[1]);
    }
  };
  CHECK(close_code(ws::encode_frame(ws::Opcode::kText, "{}")) == 1002);  // unmasked
  // Over 1 MiB: refused from the header, before the payload is sent.
  CHECK(close_code(ws::encode_frame(ws::Opcode::kBinary, std::string((1u << 20) + 1, 'x'), true, test::kClientMask)
                       .substr(0, 14)) == 1009);
  CHECK(close_code(ws::encode_frame(ws::Opcode::kText, "{\"op\":\"\xff\"}", true, test::kClientMask)) == 1007);
  CHECK(f.server.stats().protocol_errors == 3);
  // A clean close is echoed.
  RawClient c;
  open_session(c, f.server.port());
  c.send_frame(ws::Opcode::kClose, ws::close_payload(1000, "bye"));
  const auto m = c.read_message();
  REQUIRE(m);
  CHECK(m->opcode == ws::Opcode::kClose);
  CHECK(m->payload == std::string("\x03\xe8", 2));
  c.close();
  CHECK(wait_for([&] { return f.server.stats().clients_now == 0; }));
}

TEST_CASE("handshakes without a key or version 13 are refused", "[live][server]") {
  Fixture f;
  const auto answer = [&](const std::string& request) {
    RawClient c;
    REQUIRE(c.connect(f.server.port()));
    c.send_all(request);
    return c.read_until_close();
  };
  const std::string base = "GET / HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n";
  CHECK(answer(base + "Sec-WebSocket-Version: 13\r\n\r\n").rfind("HTTP/1.1 400", 0) == 0);
  CHECK(answer(base + "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 8\r\n\r\n")
            .rfind("HTTP/1.1 400", 0) == 0);
  CHECK(answer(base + "Sec-WebSocket-Key: short\r\nSec-WebSocket-Version: 13\r\n\r\n").rfind("HTTP/1.1 400", 0) == 0);
  // No subprotocol offered: accepted, and none is claimed.
  RawClient plain;
  REQUIRE(plain.connect(f.server.port()));
  const std::string ok = plain.upgrade("");
  CHECK(ok.rfind("HTTP/1.1 101", 0) == 0);
  CHECK(ok.find("Sec-WebSocket-Protocol") == std::string::npos);
  CHECK(f.server.stats().protocol_errors == 3);
}

TEST_CASE("HTTP serves the static folder and nothing outside it", "[live][server][http]") {
  Fixture f;
  const auto get = [&](const std::string& request) {
    RawClient c;
    REQUIRE(c.connect(f.server.port()));
    c.send_all(request);
    return c.read_until_close();
  };
  const std::string index = get("GET / HTTP/1.1\r\nHost: x\r\n\r\n");
  CHECK(index.rfind("HTTP/1.1 200 OK\r\n", 0) == 0);
  CHECK(index.find("Content-Type: text/html; charset=utf-8\r\n") != std::string::npos);
  CHECK(index.find("Connection: close\r\n") != std::string::npos);
  CHECK(index.find("auv-live static test page") != std::string::npos);
  const std::string json = get("GET /data.json HTTP/1.1\r\n\r\n");
  CHECK(json.find("Content-Type: application/json\r\n") != std::string::npos);
  CHECK(json.find("Content-Length: 12\r\n") != std::string::npos);
  CHECK(json.substr(json.size() - 12) == "{\"ok\":true}\n");
  const std::string head = get("HEAD /data.json HTTP/1.1\r\n\r\n");
  CHECK(head.find("Content-Length: 12\r\n") != std::string::npos);
  CHECK(head.find("{\"ok\"") == std::string::npos);
  CHECK(get("GET /missing.js HTTP/1.1\r\n\r\n").rfind("HTTP/1.1 404", 0) == 0);
  CHECK(get("GET /../CMakeLists.txt HTTP/1.1\r\n\r\n").rfind("HTTP/1.1 403", 0) == 0);
  CHECK(get("GET /%2e%2e/CMakeLists.txt HTTP/1.1\r\n\r\n").rfind("HTTP/1.1 403", 0) == 0);
  CHECK(get("POST / HTTP/1.1\r\n\r\n").rfind("HTTP/1.1 405", 0) == 0);
  CHECK(get("garbage\r\n\r\n").rfind("HTTP/1.1 400", 0) == 0);
  CHECK(get("GET / HTTP/1.1\r\nX: " + std::string(17000, 'a') + "\r\n\r\n").rfind("HTTP/1.1 431", 0) == 0);
  CHECK(f.server.stats().http_requests == 7);
}

TEST_CASE("a client that shuts its side after the request still gets the whole response", "[live][server][http]") {
  // A file far larger than the socket buffers: the server sees the client's FIN long before it
  // has written the response.
  char dir_template[] = "/tmp/live_tests_XXXXXX";
  REQUIRE(::mkdtemp(dir_template));
  const std::string dir = dir_template;
  std::string big(8u << 20, '\0');
  for (std::size_t i = 0; i < big.size(); ++i) big[i] = static_cast<char>('a' + i % 26);
  std::ofstream(dir + "/big.bin", std::ios::binary) << big;
  FoxgloveServer server;
  ServerOptions options;
  options.port = 0;
  options.static_dir = dir;
  std::string error;
  REQUIRE(server.start(options, &error));
  RawClient c;
  REQUIRE(c.connect(server.port(), 65536));
  c.send_all("GET /big.bin HTTP/1.1\r\n\r\n");
  ::shutdown(c.fd(), SHUT_WR);
  REQUIRE(wait_for([&] { return server.stats().http_requests == 1; }));
  const std::string r = c.read_until_close(20s);
  const std::size_t body = r.find("\r\n\r\n");
  REQUIRE(body != std::string::npos);
  CHECK(r.size() - body - 4 == big.size());
  CHECK(r.compare(body + 4, std::string::npos, big) == 0);
  server.stop();
  std::remove((dir + "/big.bin").c_str());
  ::rmdir(dir.c_str());
}

TEST_CASE("runtime advertise sends the differences", "[live][server]") {
  Fixture f;
  RawClient c;
  open_session(c, f.server.port());
  c.send_text(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1}]})");
  REQUIRE(wait_for([&] { return f.server.has_subscribers(1); }));
  auto channels = test_channels();
  channels.erase(channels.begin());  // channel 1 goes
  Channel extra = channels[0];
  extra.id = 5;
  extra.topic = "auv_Faults";
  channels.push_back(extra);
  f.server.advertise(channels);
  const auto un = c.read_op("unadvertise");
  REQUIRE(un);
  REQUIRE(un->get("channelIds")->array.size() == 1);
  CHECK(un->get("channelIds")->array[0].number == 1);
  const auto adv = c.read_op("advertise");
  REQUIRE(adv);
  REQUIRE(adv->get("channels")->array.size() == 1);
  CHECK(adv->get("channels")->array[0].get("topic")->string == "auv_Faults");
  CHECK_FALSE(f.server.has_subscribers(1));  // its subscription went with it
  // A new client sees the new set.
  RawClient d;
  REQUIRE(d.connect(f.server.port()));
  REQUIRE(d.upgrade().rfind("HTTP/1.1 101", 0) == 0);
  REQUIRE(d.read_op("serverInfo"));
  const auto all = d.read_op("advertise");
  REQUIRE(all);
  CHECK(all->get("channels")->array.size() == 2);
}

TEST_CASE("connections beyond max_clients are refused", "[live][server]") {
  Fixture f(false, 4u << 20, 1);
  RawClient a;
  open_session(a, f.server.port());
  RawClient b;
  REQUIRE(b.connect(f.server.port()));
  CHECK(b.read_until_close().rfind("HTTP/1.1 503", 0) == 0);
  CHECK(f.server.stats().clients_connected == 1);
}

TEST_CASE("a slow client costs publish() nothing and gets the newest message", "[live][server][slow]") {
  Fixture f(false, 64u << 10);
  RawClient slow;
  REQUIRE(slow.connect(f.server.port(), 4096));
  REQUIRE(slow.upgrade().rfind("HTTP/1.1 101", 0) == 0);
  REQUIRE(slow.read_op("serverInfo"));
  REQUIRE(slow.read_op("advertise"));
  slow.send_text(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1},{"id":2,"channelId":2}]})");
  REQUIRE(wait_for([&] { return f.server.has_subscribers(1) && f.server.has_subscribers(2); }));
  // It never reads while 100k messages (~20 MB) are published.
  constexpr int kMessages = 100000;
  const std::string pad(180, 'p');
  auto worst = Clock::duration::zero();
  const auto start = Clock::now();
  for (int i = 0; i < kMessages; ++i) {
    const std::string payload = "{\"seq\":" + std::to_string(i) + ",\"pad\":\"" + pad + "\"}";
    const auto t0 = Clock::now();
    f.server.publish(1 + static_cast<std::uint32_t>(i % 2), static_cast<std::uint64_t>(i), payload);
    worst = std::max(worst, Clock::now() - t0);
  }
  const auto total = Clock::now() - start;
  const auto stats = f.server.stats();
  const double total_ms = std::chrono::duration<double, std::milli>(total).count();
  const double worst_us = std::chrono::duration<double, std::micro>(worst).count();
  INFO("publish total " << total_ms << " ms, worst call " << worst_us << " us");
  CHECK(total < 5s);
  CHECK(worst < 50ms);  // a loaded 2-core VM may deschedule us; never a wait for the socket
  CHECK(stats.messages_dropped > 0);
  // Now it reads, with a full-size buffer: the megabytes the kernel holds for it drain through a
  // 4 KB window slowly on a loaded machine (once 20 s were not enough). The loop ends on the newest
  // message of each subscription; each read still fails after 5 s without one, and the overall
  // guard only stops a server that would never send the newest.
  const int big = 1 << 20;
  REQUIRE(::setsockopt(slow.fd(), SOL_SOCKET, SO_RCVBUF, &big, sizeof big) == 0);
  std::uint64_t last_time[3] = {0, 0, 0};
  std::size_t drained = 0;
  const auto drain_start = Clock::now();
  const auto guard = drain_start + 180s;
  while ((last_time[1] != kMessages - 2 || last_time[2] != kMessages - 1) && Clock::now() < guard) {
    auto m = slow.read_message(5s);
    REQUIRE(m);
    if (m->opcode != ws::Opcode::kBinary) continue;
    REQUIRE(m->payload.size() > 13);
    const std::uint32_t sub = static_cast<std::uint8_t>(m->payload[1]);
    std::uint64_t t = 0;
    for (int i = 7; i >= 0; --i) t = t << 8 | static_cast<std::uint8_t>(m->payload[5 + i]);
    REQUIRE((sub == 1 || sub == 2));
    if (last_time[sub] != 0) CHECK(t > last_time[sub]);  // in order, never an older one after a newer
    last_time[sub] = t;
    ++drained;
    CHECK(m->payload.find("\"seq\":" + std::to_string(t) + ",") != std::string::npos);
  }
  INFO("drained " << drained << " messages in "
                  << std::chrono::duration<double>(Clock::now() - drain_start).count() << " s");
  CHECK(last_time[1] == kMessages - 2);
  CHECK(last_time[2] == kMessages - 1);
  const auto after = f.server.stats();  // each message either went to the socket or was replaced
  CHECK(after.messages_sent + after.messages_dropped == kMessages);
}

TEST_CASE("stop() with connected clients returns promptly", "[live][server]") {
  auto f = std::make_unique<Fixture>();
  RawClient a, b, never_upgraded;
  open_session(a, f->server.port());
  REQUIRE(b.connect(f->server.port(), 4096));
  REQUIRE(b.upgrade().rfind("HTTP/1.1 101", 0) == 0);
  b.send_text(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1}]})");
  REQUIRE(wait_for([&] { return f->server.has_subscribers(1); }));
  for (int i = 0; i < 2000; ++i) f->server.publish(1, 1, std::string(1000, 'x'));  // b's queue is full
  REQUIRE(never_upgraded.connect(f->server.port()));
  REQUIRE(wait_for([&] { return f->server.stats().clients_connected == 3; }));
  const auto t0 = Clock::now();
  f->server.stop();
  CHECK(Clock::now() - t0 < 500ms);
  CHECK(f->server.stats().clients_now == 0);
  // Every connection is closed (EOF after whatever was in flight).
  CHECK(never_upgraded.read_until_close(2s).empty());
  f->server.stop();  // twice is harmless
  f.reset();
}

TEST_CASE("start() names the address and reason when it cannot bind", "[live][server]") {
  Fixture f;
  FoxgloveServer second;
  ServerOptions options;
  options.port = f.server.port();
  std::string error;
  CHECK_FALSE(second.start(options, &error));
  CHECK(error.find("127.0.0.1:" + std::to_string(f.server.port())) != std::string::npos);
  CHECK(error.find("bind") != std::string::npos);
  options.address = "not-an-address";
  CHECK_FALSE(second.start(options, &error));
  CHECK(error.find("IPv4") != std::string::npos);
}

// The cost of publish() for the report (hidden: `live_tests "[bench]"`): 0, 1 and 4 subscribed
// clients that read everything on their own threads; a 200-byte payload.
TEST_CASE("publish() cost per call", "[.][bench]") {
  for (const int n_clients : {0, 1, 4}) {
    Fixture f;
    std::vector<std::unique_ptr<RawClient>> clients;
    for (int i = 0; i < n_clients; ++i) {
      clients.push_back(std::make_unique<RawClient>());
      open_session(*clients.back(), f.server.port());
      clients.back()->send_text(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1}]})");
    }
    REQUIRE(wait_for([&] { return n_clients == 0 || f.server.stats().clients_now == static_cast<std::uint64_t>(n_clients); }));
    REQUIRE(wait_for([&] { return (n_clients > 0) == f.server.has_subscribers(1); }));
    std::atomic<bool> reading{true};
    std::vector<std::thread> readers;
    for (auto& c : clients)
      readers.emplace_back([&reading, fd = c->fd()] {
        char buf[65536];
        while (reading.load())
          if (::recv(fd, buf, sizeof buf, 0) <= 0) break;
      });
    constexpr int kCalls = 200000;
    const std::string payload(200, 'x');
    const auto t0 = Clock::now();
    for (int i = 0; i < kCalls; ++i) f.server.publish(1, static_cast<std::uint64_t>(i), payload);
    const double ns = std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / kCalls;
    const auto st = f.server.stats();
    std::printf("publish() with %d subscribed client(s): %.0f ns per call (sent %llu, dropped %llu)\n", n_clients, ns,
                static_cast<unsigned long long>(st.messages_sent), static_cast<unsigned long long>(st.messages_dropped));
    reading.store(false);
    f.server.stop();  // closes the sockets: the readers return
    for (auto& t : readers) t.join();
    CHECK(ns > 0);
  }
}
