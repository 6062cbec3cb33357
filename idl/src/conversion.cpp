// The only translation unit that knows both auv_msgs_* (IDL) and auv::* (core) types. Every field
// is copied and validated through its one description in msg_fields.hpp; this file adds only the
// rules that span fields (a fault event as a whole) and the conveniences the nodes call.
#include "auv/dds/conversion.hpp"

#include "auv/dds/core_samples.hpp"
#include "auv/dds/msg_fields.hpp"

namespace auv::dds {

std::string alarm_names(std::uint32_t alarms) {
  std::string s;
  for (int i = 0; i < kAlarmCount; ++i)
    if (alarms & (1u << i)) s += (s.empty() ? "" : ",") + std::string(kAlarmNames[i]);
  return s;
}

// ---- enums (IDL and core share their order: msg_fields.hpp checks it) ----------------------------

auv_msgs_ControllerMode to_msg(ControllerMode mode) { return static_cast<auv_msgs_ControllerMode>(mode); }
auv_msgs_ControlStatus to_msg(ControlStatus status) { return static_cast<auv_msgs_ControlStatus>(status); }
auv_msgs_FaultKind to_msg(FaultKind kind) { return static_cast<auv_msgs_FaultKind>(kind); }

// ---- table-driven ------------------------------------------------------------------------------

std::optional<StateSample> from_msg(const auv_msgs_VehicleState& m, std::string* reason) { return decode(m, reason); }
std::optional<CommandSample> from_msg(const auv_msgs_ThrusterCommand& m, std::string* reason) {
  return decode(m, reason);
}
std::optional<ThrusterStatusSample> from_msg(const auv_msgs_ThrusterStatus& m, std::string* reason) {
  return decode(m, reason);
}
std::optional<ControllerStatusSample> from_msg(const auv_msgs_ControllerStatus& m, std::string* reason) {
  return decode(m, reason);
}
std::optional<HealthSample> from_msg(const auv_msgs_HealthStatus& m, std::string* reason) { return decode(m, reason); }
std::optional<BridgeRequestSample> from_msg(const auv_msgs_BridgeRequest& m, std::string* reason) {
  return decode(m, reason);
}

auv_msgs_VehicleState to_msg(const StateSample& s) { return encode<auv_msgs_VehicleState>(s); }
auv_msgs_ThrusterCommand to_msg(const CommandSample& s) { return encode<auv_msgs_ThrusterCommand>(s); }
auv_msgs_ThrusterStatus to_msg(const ThrusterStatusSample& s) { return encode<auv_msgs_ThrusterStatus>(s); }
auv_msgs_ControllerStatus to_msg(const ControllerStatusSample& s) { return encode<auv_msgs_ControllerStatus>(s); }
auv_msgs_HealthStatus to_msg(const HealthSample& s) { return encode<auv_msgs_HealthStatus>(s); }
auv_msgs_BridgeRequest to_msg(const BridgeRequestSample& s) { return encode<auv_msgs_BridgeRequest>(s); }

// ---- FaultCommand: the fields, then the event as a whole ------------------------------------------

std::optional<FaultSample> from_msg(const auv_msgs_FaultCommand& m, std::string* reason) {
  auto s = decode(m, reason);
  const char* why = nullptr;
  if (s && !fault_event_is_valid(s->event, &why)) {
    if (reason) *reason = std::string("FaultCommand: ") + (why ? why : "invalid event");
    return std::nullopt;
  }
  return s;
}

std::optional<auv_msgs_FaultCommand> to_msg(const FaultSample& s, std::string* reason) {
  const char* why = nullptr;
  if (!fault_event_is_valid(s.event, &why)) {
    if (reason) *reason = std::string("FaultEvent: ") + (why ? why : "invalid event");
    return std::nullopt;
  }
  return encode<auv_msgs_FaultCommand>(s);
}

// ---- the nodes' conveniences ------------------------------------------------------------------------

auv_msgs_VehicleState to_msg(const VehicleState& state, std::int32_t vehicle_id, std::uint64_t seq,
                             std::int64_t stamp_ns, std::uint32_t source_id) {
  return to_msg(state_sample(state, vehicle_id, seq, stamp_ns, source_id));
}

auv_msgs_ThrusterCommand to_command_msg(const ControlOutput& out, ControllerMode mode, std::int32_t vehicle_id,
                                        std::uint64_t seq, std::uint64_t state_seq, std::int64_t stamp_ns) {
  return to_msg(command_sample(out, mode, vehicle_id, seq, state_seq, stamp_ns));
}

auv_msgs_ControllerStatus to_status_msg(const ControlOutput& out, const ControllerTiming& timing,
                                        std::int32_t vehicle_id, std::uint64_t seq, double sim_time) {
  return to_msg(controller_status_sample(out, timing, vehicle_id, seq, sim_time));
}

}  // namespace auv::dds
