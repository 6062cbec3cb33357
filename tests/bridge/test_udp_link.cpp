// The UDP link on loopback (ephemeral ports): a datagram each way, udpin learning its remote,
// foreign senders dropped, the read timeout, and the config's refusals (file, key, reason).
#include <chrono>
#include <string>

#include <catch2/catch.hpp>

#include "auv/bridge/udp_link.hpp"
#include "auv/io/config.hpp"

using auv::bridge::UdpLink;
using auv::bridge::UdpLinkConfig;
using Catch::Matchers::Contains;

namespace {

std::string port_of(const UdpLink& l) { return "127.0.0.1:" + std::to_string(l.local().port); }

/// The ConfigError a UDP config raises (file "bridge.yaml", section "device.link.udp").
auv::io::ConfigError udp_error(const std::string& local, const std::string& remote) {
  try {
    auv::bridge::validate(UdpLinkConfig{local, remote}, "bridge.yaml", "device.link.udp");
  } catch (const auv::io::ConfigError& e) {
    return e;
  }
  FAIL("no ConfigError for local '" << local << "', remote '" << remote << "'");
  return auv::io::ConfigError("", "", "");
}

}  // namespace

TEST_CASE("UDP link: datagrams both ways, udpin learns its remote from the first sender", "[bridge][udp]") {
  UdpLink in(UdpLinkConfig{"127.0.0.1:0", ""});  // udpin: no remote yet
  REQUIRE(in.local().port != 0);
  CHECK_FALSE(in.remote());
  const std::uint8_t hello[3] = {1, 2, 3};
  CHECK_FALSE(in.write(hello, 3));  // nowhere to send yet
  CHECK(in.udp_counters().no_remote == 1);

  UdpLink out(UdpLinkConfig{"127.0.0.1:0", port_of(in)});
  CHECK(out.datagrams());
  CHECK(out.up());
  REQUIRE(out.write(hello, 3));
  std::uint8_t buf[64] = {};
  REQUIRE(in.read(buf, sizeof buf, 2000000000) == 3);
  CHECK((buf[0] == 1 && buf[1] == 2 && buf[2] == 3));
  REQUIRE(in.remote());
  CHECK(in.remote()->port == out.local().port);

  const std::uint8_t reply[5] = {9, 8, 7, 6, 5};
  REQUIRE(in.write(reply, 5));
  REQUIRE(out.read(buf, sizeof buf, 2000000000) == 5);
  CHECK(buf[4] == 5);
  CHECK(out.counters().bytes_out == 3);
  CHECK(out.counters().bytes_in == 5);
  CHECK(in.udp_counters().datagrams_in == 1);
  CHECK(in.describe() == "udp " + port_of(in) + " -> " + port_of(out));

  SECTION("a second sender is foreign: dropped and counted") {
    UdpLink other(UdpLinkConfig{"127.0.0.1:0", port_of(in)});
    REQUIRE(other.write(hello, 3));
    REQUIRE(out.write(reply, 2));  // behind the foreign one: still delivered
    long n = 0;  // the foreign datagram is skipped inside read(); ours may follow it a moment later
    for (int i = 0; i < 100 && n == 0; ++i) n = in.read(buf, sizeof buf, 20000000);
    CHECK(n == 2);
    CHECK(in.udp_counters().foreign == 1);
    CHECK(in.remote()->port == out.local().port);
  }
  SECTION("a datagram larger than the buffer is cut and counted") {
    const std::uint8_t big[40] = {};
    REQUIRE(out.write(big, sizeof big));
    CHECK(in.read(buf, 16, 2000000000) == 16);
    CHECK(in.udp_counters().truncated == 1);
  }
}

TEST_CASE("UDP link: read waits at most its timeout, and not at all with 0", "[bridge][udp]") {
  UdpLink l(UdpLinkConfig{"127.0.0.1:0", ""});
  std::uint8_t buf[16];
  const auto t0 = std::chrono::steady_clock::now();
  CHECK(l.read(buf, sizeof buf, 30000000) == 0);  // 30 ms, nothing arrives
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  CHECK(waited >= 0.029);
  CHECK(waited < 1.0);
  CHECK(l.read(buf, sizeof buf, 0) == 0);
  CHECK(l.udp_counters().read_errors == 0);
}

TEST_CASE("UDP link: a port already bound is refused when opening, naming the address", "[bridge][udp]") {
  UdpLink first(UdpLinkConfig{"127.0.0.1:0", ""});
  try {
    UdpLink second(UdpLinkConfig{port_of(first), ""});
    FAIL("bound twice");
  } catch (const std::runtime_error& e) {
    CHECK_THAT(e.what(), Contains(port_of(first)) && Contains("bind"));
  }
}

TEST_CASE("UDP link config: bad addresses and ports are refused with file, key and reason", "[bridge][udp]") {
  CHECK_NOTHROW(auv::bridge::validate(UdpLinkConfig{"0.0.0.0:14550", ""}, "f", "k"));
  CHECK_NOTHROW(auv::bridge::validate(UdpLinkConfig{"127.0.0.1:0", "192.168.2.1:14550"}, "f", "k"));
  CHECK_NOTHROW(auv::bridge::validate(UdpLinkConfig{}, "f", "k"));  // the defaults are valid

  auto e = udp_error("localhost:14550", "");
  CHECK(e.file() == "bridge.yaml");
  CHECK(e.key() == "device.link.udp.local");
  CHECK_THAT(e.reason(), Contains("IPv4") && Contains("'localhost'"));
  CHECK_THAT(udp_error("127.0.0.1", "").reason(), Contains("ip:port"));
  CHECK_THAT(udp_error("127.0.0.1:65536", "").reason(), Contains("0..65535") && Contains("'65536'"));
  CHECK_THAT(udp_error("127.0.0.1:-1", "").reason(), Contains("port"));
  CHECK_THAT(udp_error("127.0.0.1:14x", "").reason(), Contains("port"));
  CHECK_THAT(udp_error("1.2.3:14550", "").reason(), Contains("IPv4"));
  CHECK_THAT(udp_error("", "").reason(), Contains("ip:port"));

  e = udp_error("127.0.0.1:0", "127.0.0.1:0");
  CHECK(e.key() == "device.link.udp.remote");
  CHECK_THAT(e.reason(), Contains("port 0"));
  CHECK_THAT(udp_error("127.0.0.1:0", "0.0.0.0:14550").reason(), Contains("0.0.0.0"));
  CHECK(udp_error("127.0.0.1:0", "256.1.1.1:5").key() == "device.link.udp.remote");
}
