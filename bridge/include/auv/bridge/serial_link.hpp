#pragma once
/// A ByteLink over a termios serial port (a USB-serial adapter, a UART, or a pseudo-terminal in
/// tests): raw 8N1, no flow control, O_NONBLOCK with poll() for the read timeout. When the port
/// vanishes or errors (EIO, ENXIO, POLLHUP: what a USB unplug or a closed pty gives), read() reports
/// the link down (-1), the port is closed, and later calls reopen the same path by themselves, at
/// most every kReopenIntervalNs. The only part of auv_bridge_core that does I/O.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "auv/bridge/link.hpp"
#include "auv/io/config_fields.hpp"

namespace auv::bridge {

/// Baud rates a serial link accepts (termios has a speed constant for each).
inline constexpr std::array<int, 10> kSerialBauds = {9600,   19200,  38400,  57600,  115200,
                                                     230400, 460800, 500000, 576000, 921600};

/// Shortest time between two attempts to reopen a lost port (ns).
inline constexpr std::int64_t kReopenIntervalNs = 200'000'000;

/// Where the serial device is and how fast it talks.
struct SerialLinkConfig {
  std::string port = "/dev/ttyACM0";  ///< device path (a stable /dev/serial/by-id/… link is best)
  int baud = 115200;                  ///< one of kSerialBauds
};

/// The field list of a serial link's configuration.
template <class V>
void visit_fields(V& v, SerialLinkConfig& c) {
  v.field(io::Field{"port", "", io::any_number(), "serial device path (e.g. /dev/serial/by-id/…)"}, c.port);
  v.field(io::Field{"baud", "baud", io::within(kSerialBauds.front(), kSerialBauds.back()),
                    "bit rate: 9600, 19200, 38400, 57600, 115200, 230400, 460800, 500000, 576000 or 921600"},
          c.baud);
}

/// Why a configuration cannot make a link ("" when it can): an empty port, a baud not in kSerialBauds.
std::string serial_config_problem(const SerialLinkConfig& c);

/// Rules between fields (the baud must be one of kSerialBauds); throws io::ConfigError naming
/// file and key (key is the section's path, e.g. "device.serial").
void validate(const SerialLinkConfig& c, const std::string& file, const std::string& key);

/// Opens the port (a missing port is not an error: the link starts down and keeps trying, so the
/// bridge may start before the board is plugged in). Throws std::invalid_argument for a
/// configuration serial_config_problem() refuses.
std::unique_ptr<ByteLink> make_serial_link(const SerialLinkConfig& c);

}  // namespace auv::bridge
