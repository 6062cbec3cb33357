#include "auv/bridge/udp_link.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "auv/io/config.hpp"

namespace auv::bridge {

namespace {

sockaddr_in to_sockaddr(const Endpoint& e) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(e.ip);
  a.sin_port = htons(e.port);
  return a;
}

Endpoint from_sockaddr(const sockaddr_in& a) { return {ntohl(a.sin_addr.s_addr), ntohs(a.sin_port)}; }

bool same(const Endpoint& a, const Endpoint& b) { return a.ip == b.ip && a.port == b.port; }

std::string system_error(const char* what, const std::string& where) {
  return std::string("udp ") + where + ": " + what + ": " + std::strerror(errno);
}

}  // namespace

EndpointParse parse_endpoint(const std::string& text) {
  const std::size_t colon = text.rfind(':');
  if (colon == std::string::npos) return {std::nullopt, "expected ip:port (e.g. 127.0.0.1:14550), got '" + text + "'"};
  const std::string host = text.substr(0, colon), port = text.substr(colon + 1);
  in_addr addr{};
  if (host.empty() || inet_pton(AF_INET, host.c_str(), &addr) != 1)
    return {std::nullopt, "expected an IPv4 address as a.b.c.d before ':', got '" + host + "'"};
  const bool digits = !port.empty() && port.size() <= 5 && port.find_first_not_of("0123456789") == std::string::npos;
  const long p = digits ? std::stol(port) : -1;
  if (p < 0 || p > 65535) return {std::nullopt, "expected a port 0..65535 after ':', got '" + port + "'"};
  return {Endpoint{ntohl(addr.s_addr), static_cast<std::uint16_t>(p)}, ""};
}

std::string to_string(const Endpoint& e) {
  const in_addr addr{htonl(e.ip)};
  char buf[INET_ADDRSTRLEN] = {};
  inet_ntop(AF_INET, &addr, buf, sizeof buf);
  return std::string(buf) + ":" + std::to_string(e.port);
}

void validate(const UdpLinkConfig& c, const std::string& file, const std::string& key) {
  const EndpointParse local = parse_endpoint(c.local);
  if (!local.endpoint) throw io::ConfigError(file, key + ".local", local.error);
  if (c.remote.empty()) return;
  const EndpointParse remote = parse_endpoint(c.remote);
  if (!remote.endpoint) throw io::ConfigError(file, key + ".remote", remote.error);
  if (remote.endpoint->port == 0) throw io::ConfigError(file, key + ".remote", "port 0 cannot be sent to");
  if (remote.endpoint->ip == 0)
    throw io::ConfigError(file, key + ".remote", "0.0.0.0 cannot be sent to (leave remote empty to learn it)");
}

UdpLink::UdpLink(const UdpLinkConfig& config) {
  const EndpointParse local = parse_endpoint(config.local);
  if (!local.endpoint) throw std::runtime_error("udp local " + config.local + ": " + local.error);
  if (!config.remote.empty()) {
    const EndpointParse remote = parse_endpoint(config.remote);
    if (!remote.endpoint) throw std::runtime_error("udp remote " + config.remote + ": " + remote.error);
    remote_ = remote.endpoint;
  }
  learn_remote_ = !remote_;
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(system_error("socket", config.local));
  const sockaddr_in a = to_sockaddr(*local.endpoint);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    const std::string why = system_error("bind", config.local);
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error(why);
  }
  sockaddr_in bound{};
  socklen_t len = sizeof bound;
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &len) != 0) {
    const std::string why = system_error("getsockname", config.local);
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error(why);
  }
  local_ = from_sockaddr(bound);
}

UdpLink::~UdpLink() {
  if (fd_ >= 0) ::close(fd_);
}

long UdpLink::read(std::uint8_t* buf, std::size_t cap, std::int64_t timeout_ns) noexcept {
  if (fd_ < 0) return -1;
  for (;;) {
    if (timeout_ns > 0) {
      pollfd p{fd_, POLLIN, 0};
      const timespec ts{static_cast<time_t>(timeout_ns / 1000000000), static_cast<long>(timeout_ns % 1000000000)};
      const int r = ::ppoll(&p, 1, &ts, nullptr);
      if (r < 0) {
        if (errno != EINTR) ++udp_.read_errors;
        return 0;
      }
      if (r == 0) return 0;
      timeout_ns = 0;  // a foreign datagram below does not restart the wait
    }
    sockaddr_in from{};
    socklen_t len = sizeof from;
    // MSG_TRUNC: the datagram's real length, so a datagram larger than cap is counted.
    const ssize_t n = ::recvfrom(fd_, buf, cap, MSG_TRUNC, reinterpret_cast<sockaddr*>(&from), &len);
    if (n < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) ++udp_.read_errors;
      return 0;
    }
    const Endpoint sender = from_sockaddr(from);
    if (!remote_ && learn_remote_) remote_ = sender;
    if (!same(*remote_, sender)) {
      ++udp_.foreign;
      continue;  // look for the next datagram without waiting again
    }
    std::size_t got = static_cast<std::size_t>(n);
    if (got > cap) {
      ++udp_.truncated;
      got = cap;
    }
    counters_.bytes_in += got;
    ++udp_.datagrams_in;
    return static_cast<long>(got);
  }
}

bool UdpLink::write(const std::uint8_t* data, std::size_t n) noexcept {
  if (fd_ < 0) return false;
  if (!remote_) {
    ++udp_.no_remote;
    return false;
  }
  const sockaddr_in to = to_sockaddr(*remote_);
  ssize_t sent = -1;
  do {
    sent = ::sendto(fd_, data, n, MSG_NOSIGNAL, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  } while (sent < 0 && errno == EINTR);
  if (sent != static_cast<ssize_t>(n)) {
    ++counters_.write_errors;  // refused (e.g. EAGAIN with a full send buffer, ENETUNREACH) or short
    return false;
  }
  counters_.bytes_out += n;
  ++udp_.datagrams_out;
  return true;
}

std::string UdpLink::describe() const {
  return "udp " + to_string(local_) + " -> " + (remote_ ? to_string(*remote_) : std::string("(first sender)"));
}

std::unique_ptr<ByteLink> make_udp_link(const UdpLinkConfig& config) { return std::make_unique<UdpLink>(config); }

}  // namespace auv::bridge
