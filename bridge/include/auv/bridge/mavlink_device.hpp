#pragma once
/// The bridge's side of an autopilot (ArduSub, older PX4) over MAVLink 2, as a ThrusterDevice on
/// any ByteLink (UDP datagrams or a serial byte stream).
///
/// Out: the pulse widths, every send(), as RC_CHANNELS_OVERRIDE (70; ArduSub passes channel n to
/// each output whose SERVOn_FUNCTION is RCINn) or SET_ACTUATOR_CONTROL_TARGET (139, group 0,
/// controls = pwm_to_normalised through the calibration), and our HEARTBEAT at 1 Hz from poll().
/// In: the autopilot's HEARTBEAT (none for timeout_s: the device is lost, alive() false) and
/// SERVO_OUTPUT_RAW (36: output_us per thruster, compared with what was commanded).
/// Refused and counted in DeviceCounters, never used: a bad checksum (bad_crc), a frame from
/// another system or component than the autopilot's (wrong_source), a repeated or old sequence
/// number (replayed; gaps go to lost), and frames the parser could not take whole (malformed:
/// signed, unknown incompat flags, cut short). Frames of ids this codec does not know (an
/// autopilot streams dozens) are skipped by the parser and not counted as errors.
/// send() and poll() neither allocate nor throw.
#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "auv/bridge/device.hpp"
#include "auv/bridge/link.hpp"
#include "auv/core/scenario.hpp"
#include "auv/core/thruster_curve.hpp"
#include "auv/io/config_fields.hpp"

namespace auv::bridge {

/// Which MAVLink message carries the set-points.
enum class MavlinkCommand {
  kRcOverride,      ///< RC_CHANNELS_OVERRIDE (70): a width (µs) per RC channel (ArduSub, RCINn passthrough)
  kActuatorTarget,  ///< SET_ACTUATOR_CONTROL_TARGET (139): normalised controls of group 0 (PX4 < 1.14)
};
/// Names as written in configs (the first is the default).
inline constexpr std::array<EnumName<MavlinkCommand>, 2> kMavlinkCommandNames{
    {{MavlinkCommand::kRcOverride, "rc_override"}, {MavlinkCommand::kActuatorTarget, "actuator_target"}}};
/// The name table of MavlinkCommand (enum_names overload, found by argument-dependent lookup).
constexpr const auto& enum_names(MavlinkCommand) { return kMavlinkCommandNames; }

inline constexpr std::int64_t kHeartbeatPeriodNs = 1000000000;  ///< our HEARTBEAT: 1 Hz (MAVLink's rule)
inline constexpr int kRcChannels = 18;                         ///< RC_CHANNELS_OVERRIDE chan1..18
inline constexpr int kActuatorControls = 8;                    ///< SET_ACTUATOR_CONTROL_TARGET controls[8]
inline constexpr int kServoOutputs = 32;                       ///< SERVO_OUTPUT_RAW: 16 per port, ports 0 and 1

/// MAVLink identities (common.xml MAV_COMPONENT, MAV_TYPE, MAV_AUTOPILOT, MAV_STATE).
inline constexpr int kCompIdOnboardComputer = 191;  ///< MAV_COMP_ID_ONBOARD_COMPUTER
inline constexpr int kCompIdAutopilot1 = 1;         ///< MAV_COMP_ID_AUTOPILOT1
inline constexpr std::uint8_t kMavTypeOnboardController = 18;  ///< MAV_TYPE_ONBOARD_CONTROLLER
inline constexpr std::uint8_t kMavAutopilotInvalid = 8;        ///< MAV_AUTOPILOT_INVALID: not an autopilot
inline constexpr std::uint8_t kMavStateActive = 4;             ///< MAV_STATE_ACTIVE

/// The default numbering: thruster i + 1 on channel (or output) i + 1.
constexpr std::array<int, kThrusters> identity_numbers() {
  std::array<int, kThrusters> a{};
  for (int i = 0; i < kThrusters; ++i) a[static_cast<std::size_t>(i)] = i + 1;
  return a;
}

/// The MAVLink device's settings (the protocol keys of a `device:` section with protocol mavlink).
struct MavlinkDeviceConfig {
  MavlinkCommand message = MavlinkCommand::kRcOverride;  ///< which message carries the set-points
  int sysid = 1;                                         ///< our system id (the vehicle's)
  int compid = kCompIdOnboardComputer;                   ///< our component id
  int target_sysid = 1;                                  ///< the autopilot's system id
  int target_compid = kCompIdAutopilot1;                 ///< the autopilot's component id
  double timeout_s = 3.0;             ///< no autopilot HEARTBEAT for this long: device lost (s)
  double output_tolerance_us = 5.0;   ///< SERVO_OUTPUT_RAW may differ from the command by this (µs)
  /// Per thruster: its RC channel (rc_override, 1..18) or control index (actuator_target, 1..8).
  std::array<int, kThrusters> channel = identity_numbers();
  /// Per thruster: its autopilot output number in SERVO_OUTPUT_RAW (1..32; 17..32 are port 1).
  std::array<int, kThrusters> servo = identity_numbers();
};

/// The field list of MavlinkDeviceConfig (keys, units, ranges); rules between fields are in validate().
template <class V>
void visit_fields(V& v, MavlinkDeviceConfig& c) {
  v.field(io::Field{"message", "", io::any_number(), "rc_override (ArduSub, RCINn passthrough) or actuator_target (PX4 < 1.14)"},
          c.message);
  v.field(io::Field{"sysid", "", io::within(1, 255), "our MAVLink system id"}, c.sysid);
  v.field(io::Field{"compid", "", io::within(1, 255), "our MAVLink component id (191: MAV_COMP_ID_ONBOARD_COMPUTER)"},
          c.compid);
  v.field(io::Field{"target_sysid", "", io::within(1, 255), "the autopilot's system id (SYSID_THISMAV)"}, c.target_sysid);
  v.field(io::Field{"target_compid", "", io::within(1, 255), "the autopilot's component id (1: MAV_COMP_ID_AUTOPILOT1)"},
          c.target_compid);
  v.field(io::Field{"timeout_s", "s", io::positive(io::kMaxTimeoutS), "no autopilot HEARTBEAT for this long: device lost"},
          c.timeout_s);
  v.field(io::Field{"output_tolerance_us", "µs", io::non_negative(1000), "SERVO_OUTPUT_RAW may differ from the command by this"},
          c.output_tolerance_us);
  v.field(io::Field{"channel", "", io::within(1, kRcChannels),
                    "per thruster: RC channel (rc_override, 1..18) or control index (actuator_target, 1..8)"},
          c.channel);
  v.field(io::Field{"servo", "", io::within(1, kServoOutputs), "per thruster: autopilot output number in SERVO_OUTPUT_RAW"},
          c.servo);
}

/// Rules of a MavlinkDeviceConfig (key: the section's YAML path, e.g. "device"): every field in
/// its range, whole numbers, channels and outputs each used once, actuator_target channels 1..8,
/// our (sysid, compid) not the autopilot's. Throws io::ConfigError naming file, key and reason.
void validate(const MavlinkDeviceConfig& c, const std::string& file, const std::string& key);

/// The MAVLink device on a link (the config must have passed validate()). The calibration gives
/// the normalised controls of actuator_target and the last guard on widths ([min_us, max_us];
/// a non-finite width is sent as neutral_us).
std::unique_ptr<ThrusterDevice> make_mavlink_device(const MavlinkDeviceConfig& config, const Calibration& calibration,
                                                    std::unique_ptr<ByteLink> link);

}  // namespace auv::bridge
