#pragma once
/// A byte link to a device: a serial port (termios) or a UDP socket. The devices (MAVLink, the
/// thruster board) speak through this one small interface, so a test can put a pseudo-terminal
/// or a loopback socket behind them. No allocation in read or write.
#include <cstddef>
#include <cstdint>
#include <string>

namespace auv::bridge {

/// What a link can say about itself.
struct LinkCounters {
  std::uint64_t bytes_in = 0;     ///< bytes read
  std::uint64_t bytes_out = 0;    ///< bytes written
  std::uint64_t write_errors = 0; ///< writes refused or cut short
  std::uint64_t reopens = 0;      ///< times the link was lost and opened again
};

/// A link to one device.
class ByteLink {
 public:
  virtual ~ByteLink() = default;
  /// Reads what has arrived, waiting at most timeout_ns (0: do not wait). Returns the bytes read
  /// (0: none), or -1 when the link is down (unplugged, closed): the caller reports it and keeps
  /// calling, and the link reopens itself when it can. A datagram link returns one datagram.
  virtual long read(std::uint8_t* buf, std::size_t cap, std::int64_t timeout_ns) = 0;
  /// Writes n bytes (one datagram on a datagram link); false when the link is down or the write
  /// was refused or short (counted).
  virtual bool write(const std::uint8_t* data, std::size_t n) = 0;
  /// True when each read() returns whole datagrams (UDP), false for a byte stream (serial).
  virtual bool datagrams() const = 0;
  /// True while the link is open (a serial port plugged in, a socket bound).
  virtual bool up() const = 0;
  /// Counters so far.
  virtual const LinkCounters& counters() const = 0;
  /// For logs: "serial /dev/ttyACM0 @ 115200", "udp 127.0.0.1:14550".
  virtual std::string describe() const = 0;
};

}  // namespace auv::bridge
