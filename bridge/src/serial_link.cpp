#include "auv/bridge/serial_link.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <ctime>
#include <stdexcept>

#include "auv/io/config.hpp"

namespace auv::bridge {
namespace {

/// The termios speed constant of a baud rate in kSerialBauds (same order).
constexpr std::array<speed_t, kSerialBauds.size()> kSpeeds = {B9600,   B19200,  B38400,  B57600,  B115200,
                                                              B230400, B460800, B500000, B576000, B921600};

std::optional<speed_t> speed_of(int baud) {
  for (std::size_t i = 0; i < kSerialBauds.size(); ++i)
    if (kSerialBauds[i] == baud) return kSpeeds[i];
  return std::nullopt;
}

std::int64_t monotonic_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

/// Errors after which the port is gone (unplugged, hung up, closed): close it and reopen later.
bool port_lost(int err) { return err == EIO || err == ENXIO || err == ENODEV || err == EBADF || err == EPIPE; }

class SerialLink final : public ByteLink {
 public:
  SerialLink(SerialLinkConfig c, speed_t speed) : config_(std::move(c)), speed_(speed) {
    describe_ = "serial " + config_.port + " @ " + std::to_string(config_.baud);
    open_port();
  }
  ~SerialLink() override { close_port(); }
  SerialLink(const SerialLink&) = delete;
  SerialLink& operator=(const SerialLink&) = delete;

  long read(std::uint8_t* buf, std::size_t cap, std::int64_t timeout_ns) override {
    if (!ensure_open()) return -1;
    pollfd p{fd_, POLLIN, 0};
    const std::int64_t wait = timeout_ns > 0 ? timeout_ns : 0;
    const timespec ts{static_cast<time_t>(wait / 1'000'000'000), static_cast<long>(wait % 1'000'000'000)};
    const int ready = ::ppoll(&p, 1, &ts, nullptr);
    if (ready < 0) return errno == EINTR ? 0 : lose();
    if (ready == 0) return 0;
    // A hung-up pty or an unplugged adapter: the port is gone, even with bytes still queued.
    if (p.revents & (POLLHUP | POLLERR | POLLNVAL)) return lose();
    const ssize_t n = ::read(fd_, buf, cap);
    if (n > 0) {
      counters_.bytes_in += static_cast<std::uint64_t>(n);
      return static_cast<long>(n);
    }
    if (n == 0 || errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return 0;
    return lose();
  }

  bool write(const std::uint8_t* data, std::size_t n) override {
    if (!ensure_open()) {
      ++counters_.write_errors;
      return false;
    }
    const ssize_t w = ::write(fd_, data, n);
    if (w == static_cast<ssize_t>(n)) {
      counters_.bytes_out += n;
      return true;
    }
    ++counters_.write_errors;
    if (w > 0) counters_.bytes_out += static_cast<std::uint64_t>(w);  // cut short: the board resynchronises
    if (w < 0 && port_lost(errno)) lose();
    return false;
  }

  bool datagrams() const override { return false; }
  bool up() const override { return fd_ >= 0; }
  const LinkCounters& counters() const override { return counters_; }
  std::string describe() const override { return describe_; }

 private:
  /// Opens and configures the port; false (port stays closed) when it cannot.
  bool open_port() {
    last_attempt_ns_ = monotonic_ns();
    const int fd = ::open(config_.port.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) return false;
    termios t{};
    if (::tcgetattr(fd, &t) != 0) {
      ::close(fd);
      return false;
    }
    ::cfmakeraw(&t);                   // no echo, no line editing, no character translation
    t.c_cflag &= ~(CSTOPB | PARENB | CRTSCTS);  // 8N1, no hardware flow control
    t.c_cflag |= CS8 | CLOCAL | CREAD;
    t.c_iflag &= ~(IXON | IXOFF | IXANY);        // no software flow control
    t.c_cc[VMIN] = 0;
    t.c_cc[VTIME] = 0;
    if (::cfsetispeed(&t, speed_) != 0 || ::cfsetospeed(&t, speed_) != 0 || ::tcsetattr(fd, TCSANOW, &t) != 0) {
      ::close(fd);
      return false;
    }
    ::tcflush(fd, TCIOFLUSH);  // what a previous user left queued is not ours
    fd_ = fd;
    was_open_ = true;
    return true;
  }

  void close_port() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

  /// True when the port is open, reopening it when it was lost and the last attempt is old enough.
  bool ensure_open() {
    if (fd_ >= 0) return true;
    if (monotonic_ns() - last_attempt_ns_ < kReopenIntervalNs) return false;
    const bool reopen = was_open_;  // a port that was never there is opened, not reopened
    if (!open_port()) return false;
    if (reopen) ++counters_.reopens;
    return true;
  }

  /// The port is gone: close it (the next calls reopen it) and report the link down.
  long lose() {
    close_port();
    last_attempt_ns_ = monotonic_ns();
    return -1;
  }

  SerialLinkConfig config_;
  speed_t speed_;
  std::string describe_;
  int fd_ = -1;
  bool was_open_ = false;  ///< opened at least once (so the next open is a reopen)
  std::int64_t last_attempt_ns_ = 0;
  LinkCounters counters_;
};

std::string baud_list() {
  std::string s;
  for (const int b : kSerialBauds) s += (s.empty() ? "" : ", ") + std::to_string(b);
  return s;
}

}  // namespace

std::string serial_config_problem(const SerialLinkConfig& c) {
  if (c.port.empty()) return "port: must name a serial device (e.g. /dev/ttyACM0)";
  if (!speed_of(c.baud)) return "baud: " + std::to_string(c.baud) + " is not supported (one of " + baud_list() + ")";
  return "";
}

void validate(const SerialLinkConfig& c, const std::string& file, const std::string& key) {
  if (c.port.empty()) throw io::ConfigError(file, key + ".port", "must name a serial device (e.g. /dev/ttyACM0)");
  if (!speed_of(c.baud))
    throw io::ConfigError(file, key + ".baud",
                          "must be one of " + baud_list() + ", got " + std::to_string(c.baud));
}

std::unique_ptr<ByteLink> make_serial_link(const SerialLinkConfig& c) {
  const std::string problem = serial_config_problem(c);
  if (!problem.empty()) throw std::invalid_argument("serial link " + c.port + ": " + problem);
  return std::make_unique<SerialLink>(c, *speed_of(c.baud));
}

}  // namespace auv::bridge
