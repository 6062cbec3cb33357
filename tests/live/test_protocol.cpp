// The server's protocol pieces without sockets: SHA-1, base64, the handshake key, WebSocket frames,
// the JSON reader and the HTTP path rules.
#include <catch2/catch.hpp>

#include <cstring>

#include "http.hpp"
#include "auv/io/json.hpp"
#include "sha1.hpp"
#include "websocket.hpp"

using namespace auv::live;
namespace json = auv::io::json;

namespace {

std::string hex(const std::array<std::uint8_t, 20>& digest) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (const auto b : digest) out += {kHex[b >> 4], kHex[b & 15]};
  return out;
}

/// Decodes every message the bytes hold (the server side: frames must be masked).
std::vector<ws::Message> decode_all(ws::Decoder& d, std::string_view bytes, ws::Decoder::Result* last = nullptr) {
  d.feed(bytes);
  std::vector<ws::Message> out;
  ws::Message m;
  ws::Decoder::Result r;
  while ((r = d.next(&m)) == ws::Decoder::Result::kMessage) out.push_back(m);
  if (last) *last = r;
  return out;
}

const std::uint8_t kMask[4] = {0x37, 0xfa, 0x21, 0x3d};

}  // namespace

TEST_CASE("SHA-1 matches the FIPS 180 examples", "[live][sha1]") {
  CHECK(hex(sha1("abc")) == "a9993e364706816aba3e25717850c26c9cd0d89d");
  CHECK(hex(sha1("")) == "da39a3ee5e6b4b0d3255bfef95601890afd80709");
  CHECK(hex(sha1("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq")) ==
        "84983e441c3bd26ebaae4aa1f95129e5e54670f1");
  // Lengths around the padding boundary (55, 56, 64 bytes): one or two tail blocks.
  CHECK(hex(sha1(std::string(55, 'a'))) == "c1c8bbdc22796e28c0e15163d20899b65621d65a");
  CHECK(hex(sha1(std::string(56, 'a'))) == "c2db330f6083854c99d4b5bfb6e8f29f201be699");
  CHECK(hex(sha1(std::string(64, 'a'))) == "0098ba824b5c16427bd7a1122a5a442a25ec644d");
  CHECK(hex(sha1(std::string(1000000, 'a'))) == "34aa973cd4c4daa4f61eeb2bdbad27316534016f");
}

TEST_CASE("base64 follows RFC 4648's vectors both ways", "[live][base64]") {
  const std::pair<const char*, const char*> vectors[] = {{"", ""},         {"f", "Zg=="},         {"fo", "Zm8="},
                                                         {"foo", "Zm9v"},  {"foob", "Zm9vYg=="},  {"fooba", "Zm9vYmE="},
                                                         {"foobar", "Zm9vYmFy"}};
  for (const auto& [plain, encoded] : vectors) {
    CHECK(base64_encode(plain) == encoded);
    CHECK(base64_decode(encoded) == std::optional<std::string>(plain));
  }
  CHECK(base64_encode(std::string("\xff\xfe\x00", 3)) == "//4A");
  CHECK_FALSE(base64_decode("Zm9"));      // length
  CHECK_FALSE(base64_decode("Zm=v"));     // padding inside
  CHECK_FALSE(base64_decode("Zm9v!A=="));  // alphabet
  CHECK_FALSE(base64_decode("Zg==Zg=="));  // padding before the end
}

TEST_CASE("the handshake accept key is RFC 6455's example", "[live][ws]") {
  // RFC 6455 §1.3 (and Python's hashlib + base64 agree); "s3pPLMBiTxaQ9kGZmOZzAEMVJGE=" is a misquote.
  CHECK(ws::accept_key("dGhlIHNhbXBsZSBub25jZQ==") == "s3pPLMBiTxaQ9kYGzzhZRbK+xOo=");
}

TEST_CASE("frames encode with 7, 16 and 64-bit lengths and decode back", "[live][ws]") {
  for (const std::size_t size : {std::size_t{0}, std::size_t{125}, std::size_t{126}, std::size_t{65535},
                                 std::size_t{65536}, std::size_t{200000}}) {
    std::string payload(size, '\0');
    for (std::size_t i = 0; i < size; ++i) payload[i] = static_cast<char>(i * 7);
    const std::string plain = ws::encode_frame(ws::Opcode::kBinary, payload);
    const std::size_t header = size < 126 ? 2 : size < 65536 ? 4 : 10;
    REQUIRE(plain.size() == header + size);
    CHECK(static_cast<std::uint8_t>(plain[0]) == 0x82);
    CHECK((static_cast<std::uint8_t>(plain[1]) & 0x7f) == (size < 126 ? size : size < 65536 ? 126u : 127u));
    CHECK(plain.compare(header, size, payload) == 0);
    // A masked (client) frame: 4 more bytes, payload XORed; the server decoder unmasks it.
    const std::string masked = ws::encode_frame(ws::Opcode::kBinary, payload, true, kMask);
    REQUIRE(masked.size() == header + 4 + size);
    CHECK((static_cast<std::uint8_t>(masked[1]) & 0x80) != 0);
    if (size > 0) CHECK(static_cast<std::uint8_t>(masked[header + 4]) == (static_cast<std::uint8_t>(payload[0]) ^ kMask[0]));
    ws::Decoder server(1u << 20, true);
    // Fed one byte at a time for the small ones: every partial header/payload position.
    std::vector<ws::Message> got;
    if (size <= 200) {
      for (const char c : masked) {
        auto part = decode_all(server, std::string_view(&c, 1));
        got.insert(got.end(), part.begin(), part.end());
      }
    } else {
      got = decode_all(server, masked);
    }
    REQUIRE(got.size() == 1);
    CHECK(got[0].opcode == ws::Opcode::kBinary);
    CHECK(got[0].payload == payload);
    ws::Decoder client(1u << 20, false);
    got = decode_all(client, plain);
    REQUIRE(got.size() == 1);
    CHECK(got[0].payload == payload);
  }
}

TEST_CASE("fragments are reassembled, with control frames between them", "[live][ws]") {
  std::string bytes = ws::encode_frame(ws::Opcode::kText, "{\"op\":", false, kMask);
  bytes += ws::encode_frame(ws::Opcode::kPing, "p1", true, kMask);
  bytes += ws::encode_frame(ws::Opcode::kContinuation, "\"subscribe\"", false, kMask);
  bytes += ws::encode_frame(ws::Opcode::kPong, "", true, kMask);
  bytes += ws::encode_frame(ws::Opcode::kContinuation, "}", true, kMask);
  bytes += ws::encode_frame(ws::Opcode::kBinary, "b", true, kMask);
  ws::Decoder d(1u << 20, true);
  ws::Decoder::Result last;
  const auto got = decode_all(d, bytes, &last);
  CHECK(last == ws::Decoder::Result::kNeedMore);
  REQUIRE(got.size() == 4);
  CHECK(got[0].opcode == ws::Opcode::kPing);
  CHECK(got[0].payload == "p1");
  CHECK(got[1].opcode == ws::Opcode::kPong);
  CHECK(got[2].opcode == ws::Opcode::kText);
  CHECK(got[2].payload == "{\"op\":\"subscribe\"}");
  CHECK(got[3].opcode == ws::Opcode::kBinary);
  CHECK(got[3].payload == "b");
}

TEST_CASE("framing errors are refused with the close code to send", "[live][ws]") {
  const auto error_of = [](const std::string& bytes, std::size_t max = 1u << 20) {
    ws::Decoder d(max, true);
    ws::Decoder::Result last;
    decode_all(d, bytes, &last);
    return last == ws::Decoder::Result::kError ? d.error_code() : 0;
  };
  CHECK(error_of(ws::encode_frame(ws::Opcode::kText, "x")) == ws::kCloseProtocolError);  // unmasked
  CHECK(error_of(ws::encode_frame(ws::Opcode::kContinuation, "x", true, kMask)) == ws::kCloseProtocolError);
  CHECK(error_of(ws::encode_frame(ws::Opcode::kText, "a", false, kMask) + ws::encode_frame(ws::Opcode::kText, "b", true, kMask)) ==
        ws::kCloseProtocolError);  // a new message inside a fragmented one
  CHECK(error_of(ws::encode_frame(ws::Opcode::kPing, "x", false, kMask)) == ws::kCloseProtocolError);  // fragmented control
  CHECK(error_of(ws::encode_frame(ws::Opcode::kPing, std::string(126, 'x'), true, kMask)) == ws::kCloseProtocolError);
  std::string reserved = ws::encode_frame(ws::Opcode::kText, "x", true, kMask);
  reserved[0] = static_cast<char>(reserved[0] | 0x40);
  CHECK(error_of(reserved) == ws::kCloseProtocolError);
  std::string unknown = ws::encode_frame(ws::Opcode::kText, "x", true, kMask);
  unknown[0] = static_cast<char>(0x83);
  CHECK(error_of(unknown) == ws::kCloseProtocolError);
  // Too big: refused from the header alone (the payload never arrives) and across fragments.
  CHECK(error_of(ws::encode_frame(ws::Opcode::kBinary, std::string(1001, 'x'), true, kMask).substr(0, 8), 1000) ==
        ws::kCloseTooBig);
  CHECK(error_of(ws::encode_frame(ws::Opcode::kBinary, std::string(600, 'x'), false, kMask) +
                     ws::encode_frame(ws::Opcode::kContinuation, std::string(600, 'x'), true, kMask),
                 1000) == ws::kCloseTooBig);
  CHECK(error_of(ws::encode_frame(ws::Opcode::kBinary, std::string(1000, 'x'), true, kMask), 1000) == 0);
  // Text must be UTF-8 (§8.1), checked on the whole message: a character split across fragments is fine.
  CHECK(error_of(ws::encode_frame(ws::Opcode::kText, "caf\xc3", false, kMask) +
                 ws::encode_frame(ws::Opcode::kContinuation, "\xa9", true, kMask)) == 0);
  CHECK(error_of(ws::encode_frame(ws::Opcode::kText, "caf\xc3", true, kMask)) == ws::kCloseInvalidData);
  CHECK(error_of(ws::encode_frame(ws::Opcode::kBinary, "caf\xc3", true, kMask)) == 0);  // binary: any bytes
}

TEST_CASE("UTF-8 validation", "[live][ws]") {
  CHECK(ws::valid_utf8(""));
  CHECK(ws::valid_utf8("plain ascii"));
  CHECK(ws::valid_utf8("\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80 \xf4\x8f\xbf\xbf"));  // é € 😀 U+10FFFF
  for (const char* bad : {"\x80", "\xc3", "\xc0\xaf", "\xe0\x80\xaf", "\xed\xa0\x80", "\xf4\x90\x80\x80",
                          "\xf8\x88\x80\x80\x80", "\xc3\x28", "\xff"}) {
    INFO(bad);
    CHECK_FALSE(ws::valid_utf8(bad));
  }
}

TEST_CASE("the JSON reader takes valid texts", "[live][json]") {
  std::string error;
  const auto v = json::parse(R"( {"op":"subscribe","subscriptions":[{"id":1,"channelId":4294967295}],
      "s":"a\"b\\c\/d\b\f\n\r\t\u00e9\ud83d\ude00","n":-1.5e3,"t":true,"f":false,"z":null,"e":[],"o":{}} )",
                             &error);
  REQUIRE(v);
  CHECK(error.empty());
  CHECK(v->get("op")->string == "subscribe");
  const json::Value& sub = v->get("subscriptions")->array.at(0);
  std::uint32_t id = 0, channel = 0;
  CHECK(sub.get("id")->as_u32(&id));
  CHECK(sub.get("channelId")->as_u32(&channel));
  CHECK(id == 1);
  CHECK(channel == 4294967295u);
  CHECK(v->get("s")->string == "a\"b\\c/d\b\f\n\r\t\xc3\xa9\xf0\x9f\x98\x80");
  CHECK(v->get("n")->number == -1500.0);
  CHECK(v->get("t")->boolean);
  CHECK(v->get("f")->type == json::Value::Type::kBool);
  CHECK(v->get("z")->type == json::Value::Type::kNull);
  CHECK(v->get("e")->array.empty());
  CHECK(v->get("o")->type == json::Value::Type::kObject);
  CHECK(v->get("missing") == nullptr);
  CHECK(json::parse("0", &error)->number == 0.0);
  CHECK(json::parse("\"\"", &error)->string.empty());
  std::uint32_t out = 0;
  CHECK_FALSE(json::parse("1.5", &error)->as_u32(&out));
  CHECK_FALSE(json::parse("-1", &error)->as_u32(&out));
  CHECK_FALSE(json::parse("4294967296", &error)->as_u32(&out));
}

TEST_CASE("the JSON reader refuses invalid texts", "[live][json]") {
  for (const char* bad : {"", " ", "{", "[1,]", "{\"a\":1,}", "{\"a\" 1}", "{a:1}", "01", "1.", ".5", "-", "1e", "+1",
                          "tru", "nul", "\"abc", "\"a\\x\"", "\"\\u12\"", "\"\\ud800\"", "\"\\udc00\"",
                          "\"\\ud800\\u0041\"", "\"tab\there\"", "1 2", "[1] x", "{\"a\":1}}", "1e999", "NaN",
                          "'a'"}) {
    std::string error;
    INFO(bad);
    CHECK_FALSE(json::parse(bad, &error));
    CHECK_FALSE(error.empty());
  }
}

TEST_CASE("the JSON reader limits depth and size", "[live][json]") {
  std::string error;
  const auto nested = [](int depth) { return std::string(depth, '[') + std::string(depth, ']'); };
  CHECK(json::parse(nested(32), &error));
  CHECK_FALSE(json::parse(nested(33), &error));
  CHECK(error.find("nesting") != std::string::npos);
  CHECK_FALSE(json::parse(std::string(100000, '['), &error));  // no stack overflow
  CHECK_FALSE(json::parse("\"" + std::string(100, 'x') + "\"", &error, json::Limits{32, 50}));
  CHECK(error.find("longer") != std::string::npos);
  CHECK(json::parse(nested(3), &error, json::Limits{3, 100}));
  CHECK_FALSE(json::parse(nested(4), &error, json::Limits{3, 100}));
}

TEST_CASE("quote escapes what JSON requires", "[live][json]") {
  CHECK(json::quote("a\"b\\c\n\x01\xc3\xa9") == "\"a\\\"b\\\\c\\n\\u0001\xc3\xa9\"");
  // Not UTF-8: each stray byte becomes U+FFFD, so the text frame carrying it stays valid.
  CHECK(json::quote("a\xff\xc3(\xe2\x82") == "\"a\\ufffd\\ufffd(\\ufffd\\ufffd\"");
  CHECK(ws::valid_utf8(json::quote("\xed\xa0\x80 \xc0\xaf ok \xf0\x9f\x98\x80")));
  std::string error;
  const std::string tricky = std::string("x\"\\\b\f\n\r\t\x1f y", 12);
  const auto back = json::parse(json::quote(tricky), &error);
  REQUIRE(back);
  CHECK(back->string == tricky);
}

TEST_CASE("HTTP paths stay inside the static folder", "[live][http]") {
  CHECK(http::resolve_path("/").relative == "index.html");
  CHECK(http::resolve_path("/?x=1").relative == "index.html");
  CHECK(http::resolve_path("/app.js").relative == "app.js");
  CHECK(http::resolve_path("/a/./b//c.css#frag").relative == "a/b/c.css");
  CHECK(http::resolve_path("/sub/").relative == "sub/index.html");
  CHECK(http::resolve_path("/my%20file.json").relative == "my file.json");
  CHECK(http::resolve_path("/a..b").relative == "a..b");
  for (const char* escape : {"/../etc/passwd", "/a/../../x", "/..", "/%2e%2e/x", "/%2E%2E%2fx", "/a/%2e%2e",
                             "/a%00.html", "/a\\..\\b", "/a%5c..%5cb"}) {
    INFO(escape);
    CHECK(http::resolve_path(escape).status == 403);
  }
  CHECK(http::resolve_path("index.html").status == 400);
  CHECK(http::resolve_path("/%zz").status == 400);
  CHECK(http::resolve_path("/%2").status == 400);
}

TEST_CASE("HTTP content types, heads and responses", "[live][http]") {
  CHECK(http::content_type("index.html") == "text/html; charset=utf-8");
  CHECK(http::content_type("a/app.JS") == "text/javascript; charset=utf-8");
  CHECK(http::content_type("s.css") == "text/css; charset=utf-8");
  CHECK(http::content_type("i.png") == "image/png");
  CHECK(http::content_type("i.svg") == "image/svg+xml");
  CHECK(http::content_type("d.json") == "application/json");
  CHECK(http::content_type("x.bin") == "application/octet-stream");
  const auto req = http::parse_request(
      "GET /x HTTP/1.1\r\nHost: h\r\nUpgrade: WebSocket\r\nConnection: keep-alive, Upgrade\r\n"
      "Sec-WebSocket-Protocol:  a, foxglove.websocket.v1 \r\n\r\n");
  REQUIRE(req);
  CHECK(req->method == "GET");
  CHECK(req->target == "/x");
  CHECK(req->header("host") == "h");
  CHECK(req->header_has_token("upgrade", "websocket"));
  CHECK(req->header_has_token("connection", "upgrade"));
  CHECK(req->header_has_token("sec-websocket-protocol", "foxglove.websocket.v1"));
  CHECK_FALSE(req->header_has_token("sec-websocket-protocol", "foxglove"));
  CHECK_FALSE(http::parse_request("GET /x\r\n\r\n"));
  CHECK_FALSE(http::parse_request("GET /x HTTP/1.1\r\nNoColon\r\n\r\n"));
  CHECK_FALSE(http::parse_request("GET /x FTP/1.0\r\n\r\n"));
  const std::string r = http::response(404, "text/plain", "gone", false);
  CHECK(r == "HTTP/1.1 404 Not Found\r\nContent-Type: text/plain\r\nContent-Length: 4\r\nConnection: close\r\n\r\ngone");
  CHECK(http::response(200, "text/plain", "body", true).find("body") == std::string::npos);
  CHECK(http::response(200, "text/plain", "body", true).find("Content-Length: 4") != std::string::npos);
}

TEST_CASE("random and mutated input never breaks the decoder or the JSON reader", "[live][ws][json]") {
  // Fixed seed: the same inputs every run; run under the sanitizers this finds out-of-bounds reads.
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  const auto next = [&] {
    state ^= state << 13, state ^= state >> 7, state ^= state << 17;
    return state;
  };
  const std::string valid_json = R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":2}],"s":"\u00e9\n","x":[1.5e3,true,null]})";
  int parsed = 0, refused = 0;
  for (int round = 0; round < 20000; ++round) {
    std::string text = valid_json;
    const int edits = 1 + static_cast<int>(next() % 4);
    for (int e = 0; e < edits; ++e) text[next() % text.size()] = static_cast<char>(next() & 0xFF);
    std::string error;
    const auto v = json::parse(text, &error);
    (v ? parsed : refused)++;
    CHECK(v.has_value() == error.empty());
  }
  CHECK(parsed > 0);
  CHECK(refused > 0);
  int messages = 0, errors = 0;
  for (int round = 0; round < 2000; ++round) {
    std::string bytes = ws::encode_frame(ws::Opcode::kText, "{\"op\":\"x\"}", false, kMask) +
                        ws::encode_frame(ws::Opcode::kPing, "p", true, kMask) +
                        ws::encode_frame(ws::Opcode::kContinuation, std::string(300, 'y'), true, kMask);
    bytes[next() % bytes.size()] = static_cast<char>(next() & 0xFF);
    ws::Decoder d(1000, true);
    ws::Decoder::Result last;
    std::size_t pos = 0;
    while (pos < bytes.size()) {  // fed in random pieces
      const std::size_t n = std::min<std::size_t>(1 + next() % 40, bytes.size() - pos);
      messages += static_cast<int>(decode_all(d, std::string_view(bytes).substr(pos, n), &last).size());
      pos += n;
      if (last == ws::Decoder::Result::kError) break;
    }
    if (last == ws::Decoder::Result::kError) {
      ++errors;
      CHECK((d.error_code() == ws::kCloseProtocolError || d.error_code() == ws::kCloseTooBig ||
             d.error_code() == ws::kCloseInvalidData));
    }
  }
  CHECK(messages > 0);
  CHECK(errors > 0);
}
