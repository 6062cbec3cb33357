#pragma once
/// A ThrusterDevice over a ByteLink speaking the thruster board protocol (auv/bridge/board_protocol.hpp,
/// docs/thruster-board-protocol.md): send() writes one SETPOINT, poll() reads the TELEMETRY answers
/// into DeviceFeedback (rpm, current, alive, fault code; no output_us: a board does not echo widths).
/// Every refused frame is counted in DeviceCounters. No allocation or exceptions in send() or poll().
#include <cstdint>
#include <memory>
#include <string>

#include "auv/bridge/device.hpp"
#include "auv/bridge/link.hpp"
#include "auv/io/config_fields.hpp"

namespace auv::bridge {

/// Which board to talk to and when it counts as lost.
struct BoardDeviceConfig {
  int board_id = 1;         ///< the board's id (frames from another id are refused and counted)
  double timeout_s = 0.1;   ///< alive while a valid reply came within this (s); 10 periods at 100 Hz
};

/// The field list of a board device's configuration.
template <class V>
void visit_fields(V& v, BoardDeviceConfig& c) {
  v.field(io::Field{"board_id", "", io::within(0, 255), "the board's id byte in every frame"}, c.board_id);
  v.field(io::Field{"timeout_s", "s", io::positive(io::kMaxTimeoutS),
                    "the board counts as lost when no valid reply came for this long"},
          c.timeout_s);
}

/// A board device over `link`. Throws std::invalid_argument for a board_id outside 0..255, a
/// timeout that is not a finite positive number, or no link.
std::unique_ptr<ThrusterDevice> make_board_device(const BoardDeviceConfig& c, std::unique_ptr<ByteLink> link);

}  // namespace auv::bridge
