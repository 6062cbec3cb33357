#pragma once
/// A ByteLink over a UDP socket (IPv4), as a companion computer talks MAVLink to an autopilot or a
/// router (mavlink-router, MAVProxy, BlueOS). Each read() returns one datagram, each write() sends
/// one. Non-blocking socket; read() waits with ppoll(); every system call's failure is counted.
///
/// Two ways to find the other end:
///   - `remote` given: datagrams go there, and only datagrams from that address:port are taken
///     (others are counted as foreign and dropped);
///   - `remote` empty: like MAVProxy's `udpin`, the sender of the first datagram received becomes
///     the remote, and stays it (a second sender is foreign); until then write() sends nothing
///     and returns false. Restart the bridge to follow an autopilot that moved to another port.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "auv/bridge/link.hpp"
#include "auv/io/config_fields.hpp"

namespace auv::bridge {

/// An IPv4 address and port, in host byte order.
struct Endpoint {
  std::uint32_t ip = 0;    ///< address (host order; 0: any)
  std::uint16_t port = 0;  ///< port (0: any free port, when binding)
};

/// Where the UDP link binds and sends (the `udp:` section of a device's link).
struct UdpLinkConfig {
  std::string local = "0.0.0.0:14550";  ///< "ip:port" to bind (port 0: any free port)
  std::string remote;                   ///< "ip:port" to send to; empty: the first sender (udpin)
};

/// The field list of UdpLinkConfig (keys, meaning); the addresses' syntax is checked by validate().
template <class V>
void visit_fields(V& v, UdpLinkConfig& c) {
  v.field(io::Field{"local", "ip:port", io::any_number(), "IPv4 address and port to bind (port 0: any free port)"},
          c.local);
  v.field(io::Field{"remote", "ip:port", io::any_number(),
                    "IPv4 address and port to send to; empty: the sender of the first datagram (like MAVProxy's udpin)"},
          c.remote);
}

/// Parses "a.b.c.d:port" (dotted IPv4, port 0..65535); on failure the reason, e.g.
/// "expected an IPv4 address as a.b.c.d before ':', got 'localhost'".
struct EndpointParse {
  std::optional<Endpoint> endpoint;  ///< set when the text is valid
  std::string error;                 ///< why not, otherwise
};
EndpointParse parse_endpoint(const std::string& text);

/// "a.b.c.d:port".
std::string to_string(const Endpoint& e);

/// Checks both addresses (key is the section's YAML path, e.g. "device.link.udp"): `local` a valid
/// endpoint, `remote` empty or a valid endpoint with a port other than 0 and an address other than
/// 0.0.0.0. Throws io::ConfigError naming file, key and reason.
void validate(const UdpLinkConfig& c, const std::string& file, const std::string& key);

/// What a UDP link counts beyond LinkCounters.
struct UdpLinkCounters {
  std::uint64_t datagrams_in = 0;   ///< datagrams returned by read()
  std::uint64_t datagrams_out = 0;  ///< datagrams sent whole
  std::uint64_t read_errors = 0;    ///< ppoll()/recvfrom() failures (other than "nothing there" and EINTR)
  std::uint64_t truncated = 0;      ///< datagrams longer than the caller's buffer (the rest is lost)
  std::uint64_t foreign = 0;        ///< datagrams from an address that is not the remote (dropped)
  std::uint64_t no_remote = 0;      ///< writes refused because no datagram has taught the remote yet
};

/// The UDP link. Opening (socket, bind) happens in the constructor, which throws
/// std::runtime_error naming the address and the system's reason; read() and write() never throw
/// or allocate.
class UdpLink final : public ByteLink {
 public:
  /// Opens and binds; the config must have passed validate().
  explicit UdpLink(const UdpLinkConfig& config);
  ~UdpLink() override;
  UdpLink(const UdpLink&) = delete;
  UdpLink& operator=(const UdpLink&) = delete;

  long read(std::uint8_t* buf, std::size_t cap, std::int64_t timeout_ns) noexcept override;
  bool write(const std::uint8_t* data, std::size_t n) noexcept override;
  bool datagrams() const override { return true; }
  bool up() const override { return fd_ >= 0; }
  const LinkCounters& counters() const override { return counters_; }
  std::string describe() const override;

  /// The bound address (the port the system chose when the config said 0).
  Endpoint local() const { return local_; }
  /// The remote: configured, learned from the first datagram, or empty (not yet).
  std::optional<Endpoint> remote() const { return remote_; }
  /// UDP-specific counters.
  const UdpLinkCounters& udp_counters() const { return udp_; }

 private:
  int fd_ = -1;
  Endpoint local_;
  std::optional<Endpoint> remote_;
  bool learn_remote_ = false;  ///< remote not configured: take the first sender's
  LinkCounters counters_;
  UdpLinkCounters udp_;
};

/// A UDP link for a device (validate() the config first). Throws std::runtime_error when the
/// socket cannot be opened or bound.
std::unique_ptr<ByteLink> make_udp_link(const UdpLinkConfig& config);

}  // namespace auv::bridge
