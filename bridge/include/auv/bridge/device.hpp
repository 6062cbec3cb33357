#pragma once
/// The one narrow interface between the bridge's node and a thruster device (an autopilot over
/// MAVLink, a thruster board over the plain serial protocol, a mock in tests), as ros2_control's
/// hardware interfaces are: the node hands it pulse widths and reads back only what a device can
/// know. "No value" is an empty optional, never zero. Implementations do not allocate or throw
/// in send() or poll().
#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "auv/core/types.hpp"

namespace auv::bridge {

/// Per-thruster measurements a device may report; each is empty when the device does not report it.
struct ThrusterMeasurement {
  std::optional<double> output_us;  ///< pulse width the output really carries (µs), e.g. SERVO_OUTPUT_RAW
  std::optional<double> rpm;        ///< measured shaft speed (rev/min, signed with the thrust direction)
  std::optional<double> current_a;  ///< measured motor current (A)
  std::optional<bool> alive;        ///< the device says this thruster's ESC/driver answers
  std::uint32_t fault_code = 0;     ///< device fault code (0: none; the protocol defines the rest)
};

/// What came back from the device, as of the last poll().
struct DeviceFeedback {
  std::array<ThrusterMeasurement, kThrusters> thrusters{};  ///< index i is thruster i + 1
  std::optional<std::int64_t> last_heard_ns;  ///< monotonic time of the last valid frame from the device (empty: never)
};

/// Protocol-level counters: every refused frame is counted here, never silently dropped.
struct DeviceCounters {
  std::uint64_t frames_sent = 0;       ///< frames written
  std::uint64_t frames_received = 0;   ///< valid frames accepted
  std::uint64_t bad_crc = 0;           ///< corrupted frames (checksum wrong)
  std::uint64_t wrong_source = 0;      ///< valid frames from a system/board id that is not ours
  std::uint64_t replayed = 0;          ///< frames refused by sequence (repeat, old, jump)
  std::uint64_t lost = 0;              ///< frames missing in the sequence (gaps)
  std::uint64_t malformed = 0;         ///< frames that could not be decoded (length, unknown type)
  std::uint64_t output_mismatches = 0; ///< reported outputs differing from what was commanded (beyond tolerance)
  std::uint64_t link_down = 0;         ///< times the link went down (unplugged, closed)
};

/// A thruster device.
class ThrusterDevice {
 public:
  virtual ~ThrusterDevice() = default;
  /// Sends one set of pulse widths (µs, index i is thruster i + 1; the device's neutral for
  /// zero thrust) at monotonic time now_ns. False when the link is down or refused the write.
  virtual bool send(const std::array<double, kThrusters>& pwm_us, std::int64_t now_ns) = 0;
  /// Reads and decodes whatever has arrived (waiting at most timeout_ns), and does periodic
  /// duties due at now_ns (e.g. a 1 Hz HEARTBEAT).
  virtual void poll(std::int64_t now_ns, std::int64_t timeout_ns) = 0;
  /// What came back so far.
  virtual const DeviceFeedback& feedback() const = 0;
  /// Counters so far.
  virtual const DeviceCounters& counters() const = 0;
  /// True when the device was heard within its timeout at now_ns (and its link is up).
  virtual bool alive(std::int64_t now_ns) const = 0;
  /// For logs: "mavlink rc_override over udp 127.0.0.1:14550 (sysid 1)".
  virtual std::string describe() const = 0;
};

}  // namespace auv::bridge
