#pragma once
/// The bridge's configuration file (bridge/config/*.yaml): which calibration, how stale a command
/// may be, the send rate, and the device (protocol, link, protocol keys). Validated like every
/// configuration of the project: file, key, reason (io::ConfigError), unknown keys refused.
///
///   calibration: t200.yaml          # relative to this file
///   command_timeout_s: 0.1
///   rate_hz: 50
///   device:
///     protocol: mock                # mock | mavlink | board
///     silent_after_s: 5             # …the protocol's own keys
///     link: {udp: {...}}            # mavlink, board: {udp: {...}} or {serial: {...}}
#include <array>
#include <memory>
#include <string>

#include <yaml-cpp/yaml.h>

#include "auv/bridge/device.hpp"
#include "auv/core/thruster_curve.hpp"
#include "auv/io/config.hpp"
#include "auv/io/config_fields.hpp"

namespace auv::bridge {

/// The bridge's own keys (the device section is read by its protocol).
struct BridgeParams {
  std::string calibration;  ///< calibration file, relative to the bridge config's folder
  double command_timeout_s = io::StackParams{}.command_timeout_s;  ///< commands older than this are stale (s)
  double rate_hz = 50.0;    ///< pulse widths sent to the device per second (Hz)
};

/// The field list of BridgeParams.
template <class V>
void visit_fields(V& v, BridgeParams& p) {
  v.field(io::Field{"calibration", "", io::any_number(), "thruster calibration file, relative to this file", true},
          p.calibration);
  v.field(io::Field{"command_timeout_s", "s", io::positive(io::kMaxTimeoutS),
                    "failsafe: neutral when the newest command is older"},
          p.command_timeout_s);
  v.field(io::Field{"rate_hz", "Hz", io::within(1, 1000), "pulse widths sent to the device per second"}, p.rate_hz);
}

/// A whole, validated bridge configuration.
struct BridgeConfig {
  BridgeParams params;        ///< the top-level keys
  Calibration calibration;    ///< loaded from params.calibration
  std::string protocol;       ///< device.protocol
  YAML::Node device;          ///< the device section, already validated by its protocol
  std::string source;         ///< the file it came from
};

/// Loads and validates a bridge config, including its calibration and its device section (no
/// device is opened). Throws io::ConfigError.
BridgeConfig load_bridge_config(const std::string& path);
/// The same from YAML text; `file` names it in errors and its folder anchors the calibration path.
BridgeConfig load_bridge_config_from_string(const std::string& yaml, const std::string& file);

/// The protocols the device factory knows ("mock", …), for help texts and errors.
std::string device_protocols();
/// Checks a device section for its protocol (throws io::ConfigError naming file and key).
void check_device(const YAML::Node& device, const std::string& protocol, const Calibration& calibration,
                  const std::string& file);
/// Opens the configured device (throws std::runtime_error when it cannot be opened).
std::unique_ptr<ThrusterDevice> make_device(const BridgeConfig& config);

}  // namespace auv::bridge
