#pragma once
/// Conversion between the IDL types (auv_msgs_*) and the core samples, driven by their one description
/// (msg_fields.hpp). Pure struct conversion, no DDS calls. from_msg validates what the description says
/// (non-finite numbers, thruster ids outside 0..8, effectiveness outside [0, 1], unknown enum values,
/// unterminated strings) plus whole-event rules, and rejects with a reason, never converting.
#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "auv/dds/msg_fields.hpp"  // the sample structs and the one description of every IDL type

namespace auv::dds {

/// Bits of HealthStatus.alarms.
enum HealthAlarm : std::uint32_t {
  kAlarmControllerLost = 1u << 0,  ///< controller liveliness lost
  kAlarmPlantLost = 1u << 1,       ///< plant liveliness lost
  kAlarmFaultsLost = 1u << 2,      ///< fault injector liveliness lost
  kAlarmDeadlineMissed = 1u << 3,  ///< a periodic topic missed its deadline
  kAlarmTracking = 1u << 4,        ///< tracking error beyond its bound
  kAlarmSaturation = 1u << 5,      ///< thrusters saturated for too long
  kAlarmNonFinite = 1u << 6,       ///< non-finite data was rejected somewhere
  kAlarmFailsafe = 1u << 7,        ///< zero-thrust failsafe engaged
  kAlarmClockSkew = 1u << 8,       ///< the controller's and the state writer's clocks differ
  kAlarmUnreachable = 1u << 9,     ///< the thrusters left can no longer push along some axis: reference unreachable
  kAlarmThrusterFault = 1u << 10,  ///< the motion estimator (fdi.enabled) is learning a change or finds a weak thruster
};
/// Number of HealthAlarm bits.
inline constexpr int kAlarmCount = 11;
/// The name of HealthAlarm bit i (1u << i), as logs and auv-tap show it.
inline constexpr const char* kAlarmNames[kAlarmCount] = {"controller-lost", "plant-lost", "faults-lost", "deadline",
                                                         "tracking",        "saturation", "rejected-data", "failsafe",
                                                         "clock-skew",      "unreachable", "thruster-fault"};
/// "plant-lost,deadline" for the set bits of alarms; "" for none.
std::string alarm_names(std::uint32_t alarms);

/// VehicleState → core; nullopt (and *reason) on non-finite numbers.
std::optional<StateSample> from_msg(const auv_msgs_VehicleState& msg, std::string* reason = nullptr);
/// ThrusterCommand → core; rejects non-finite thrust and unknown mode/status.
std::optional<CommandSample> from_msg(const auv_msgs_ThrusterCommand& msg, std::string* reason = nullptr);
/// ThrusterStatus → core; rejects non-finite numbers and effectiveness outside [0, 1].
std::optional<ThrusterStatusSample> from_msg(const auv_msgs_ThrusterStatus& msg, std::string* reason = nullptr);
/// FaultCommand → core; rejects thruster ids outside 0..8, unknown kinds, and events fault_event_is_valid refuses.
std::optional<FaultSample> from_msg(const auv_msgs_FaultCommand& msg, std::string* reason = nullptr);
/// ControllerStatus → core; rejects non-finite numbers and negative timings.
std::optional<ControllerStatusSample> from_msg(const auv_msgs_ControllerStatus& msg, std::string* reason = nullptr);
/// HealthStatus → core; rejects an unterminated message and a valid Ê that is non-finite or outside [0, 1].
std::optional<HealthSample> from_msg(const auv_msgs_HealthStatus& msg, std::string* reason = nullptr);

/// BridgeRequest → core; rejects an unknown request kind and an unterminated requester.
std::optional<BridgeRequestSample> from_msg(const auv_msgs_BridgeRequest& msg, std::string* reason = nullptr);

/// core → VehicleState.
auv_msgs_VehicleState to_msg(const StateSample& sample);
/// core state plus header and the navigation source's id → VehicleState.
auv_msgs_VehicleState to_msg(const VehicleState& state, std::int32_t vehicle_id, std::uint64_t seq,
                             std::int64_t stamp_ns, std::uint32_t source_id);
/// core → ThrusterCommand.
auv_msgs_ThrusterCommand to_msg(const CommandSample& sample);
/// A control step's output → ThrusterCommand answering state_seq (u, clipped flags, status).
auv_msgs_ThrusterCommand to_command_msg(const ControlOutput& out, ControllerMode mode, std::int32_t vehicle_id,
                                        std::uint64_t seq, std::uint64_t state_seq, std::int64_t stamp_ns);
/// core → ThrusterStatus.
auv_msgs_ThrusterStatus to_msg(const ThrusterStatusSample& sample);
/// core → BridgeRequest.
auv_msgs_BridgeRequest to_msg(const BridgeRequestSample& sample);
/// core → FaultCommand; nullopt (and *reason) when fault_event_is_valid refuses the event.
std::optional<auv_msgs_FaultCommand> to_msg(const FaultSample& sample, std::string* reason = nullptr);
/// core → ControllerStatus.
auv_msgs_ControllerStatus to_msg(const ControllerStatusSample& sample);
/// A control step's output plus loop timing → ControllerStatus.
auv_msgs_ControllerStatus to_status_msg(const ControlOutput& out, const ControllerTiming& timing,
                                        std::int32_t vehicle_id, std::uint64_t seq, double sim_time);
/// core → HealthStatus (message truncated to kHealthMessageMax).
auv_msgs_HealthStatus to_msg(const HealthSample& sample);

/// core ↔ IDL enum mappings (the IDL ones are checked for range first in from_msg).
auv_msgs_ControllerMode to_msg(ControllerMode mode);
/// See above.
auv_msgs_ControlStatus to_msg(ControlStatus status);
/// See above.
auv_msgs_FaultKind to_msg(FaultKind kind);

}  // namespace auv::dds
