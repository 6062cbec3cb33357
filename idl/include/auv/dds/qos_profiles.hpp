#pragma once
/// The QoS of every topic of the stack, in one place, with topic names. Readers and writers of a
/// topic use the same profile, which is always compatible with itself.
#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "auv/dds/msg_fields.hpp"
#include "auv/dds/qos.hpp"
#include "auv/io/config.hpp"

namespace auv::dds {

/// Topic names (one per IDL type, from its description).
inline constexpr const char* kVehicleStateTopic = MsgDesc<auv_msgs_VehicleState>::kTopic;
inline constexpr const char* kThrusterCommandTopic = MsgDesc<auv_msgs_ThrusterCommand>::kTopic;
inline constexpr const char* kThrusterStatusTopic = MsgDesc<auv_msgs_ThrusterStatus>::kTopic;
inline constexpr const char* kFaultCommandTopic = MsgDesc<auv_msgs_FaultCommand>::kTopic;
inline constexpr const char* kControllerStatusTopic = MsgDesc<auv_msgs_ControllerStatus>::kTopic;
inline constexpr const char* kHealthStatusTopic = MsgDesc<auv_msgs_HealthStatus>::kTopic;
inline constexpr const char* kBridgeRequestTopic = MsgDesc<auv_msgs_BridgeRequest>::kTopic;

/// The DDS partitions a vehicle's processes publish and subscribe in: {"vehicle-<vehicle_id>"} with
/// stack.own_partition (a fleet), else none (the default partition, which DDS Security grants cover).
std::vector<std::string> partitions_of(const io::StackParams& stack);

// No deadline default here: the deadline is stack.deadline_periods control periods of the configuration
// (io::StackParams), built once per process by StackProfiles.
/// Controller liveliness lease: a hung control loop is seen lost within about this time.
inline constexpr std::chrono::milliseconds kControllerLease{200};
/// Plant (state writer) liveliness lease, AUTOMATIC: catches a dead plant process before the participant lease.
inline constexpr std::chrono::milliseconds kPlantLease{500};

/// A duration in seconds as nanoseconds (configuration values are in seconds).
std::chrono::nanoseconds from_seconds(double s);

/// The periodic topics' deadline for a control rate (Hz) and a number of periods (rounded up).
std::chrono::nanoseconds periodic_deadline(double rate_hz, double periods);

/// periods × period, the deadline the periodic topics use.
std::chrono::nanoseconds deadline_for(std::chrono::nanoseconds period, int periods);

/// What the four periodic topics share: VOLATILE, KEEP_LAST 1, and RELIABLE — or BEST_EFFORT when best_effort
/// (ROS 2's sensor-data profile) — (the profiles below add deadline and lease).
Qos periodic_qos(bool best_effort = false);

/// Whether VehicleState and ThrusterCommand are best-effort: stack.control_qos sensor_data, in a realtime run only.
/// Lockstep is always reliable: the plant waits for the answer to every state, so a lost best-effort sample would
/// stall it until stack.lockstep_timeout_s. Realtime best-effort: a lost sample is skipped, never repaired late —
/// the next period's sample is fresher than any repair, and the watchdogs judge freshness.
bool control_best_effort(io::ControlQos control_qos, bool lockstep);

/// VehicleState: KEEP_LAST 1 — a writer never blocks and a reliable repair only ever resends the newest state (no
/// stale backlog); RELIABLE (lockstep needs every state answered) or best_effort; VOLATILE, deadline, AUTOMATIC lease.
Qos vehicle_state_qos(std::chrono::nanoseconds deadline, std::chrono::nanoseconds lease = kPlantLease,
                      bool best_effort = false);

/// ThrusterCommand: as the state (keep-last 1, deadline, reliable or best_effort) plus MANUAL_BY_PARTICIPANT liveliness
/// so a controller whose loop hangs (process alive, Cyclone threads still running) is seen lost after `lease`.
Qos thruster_command_qos(std::chrono::nanoseconds deadline, std::chrono::nanoseconds lease = kControllerLease,
                         bool best_effort = false);

/// ThrusterStatus: plant telemetry for the monitor (and the active controller); reliable keep-last 1 with a deadline
/// in both modes: the recorder keeps every sample, and a repair only delays telemetry, never a command.
Qos thruster_status_qos(std::chrono::nanoseconds deadline);

/// ControllerStatus: controller telemetry; keep-last 1 and MANUAL_BY_PARTICIPANT like the command, so the monitor
/// sees a hung controller loop on this topic too (one write on either topic asserts the whole participant).
Qos controller_status_qos(std::chrono::nanoseconds deadline, std::chrono::nanoseconds lease = kControllerLease);

/// The periodic topics' profiles of one stack, built from the three numbers every process reads
/// from the same configuration — so every reader and writer of a topic agree on deadline and lease.
struct StackProfiles {
  /// control_rate_hz and deadline_periods set the deadline; controller_lease_s the controller's lease;
  /// control_best_effort makes state and command best-effort (see control_best_effort()).
  StackProfiles(double control_rate_hz, double deadline_periods, double controller_lease_s,
                bool control_best_effort = false);
  /// A run's profiles: its configuration's rate, deadline, lease and control QoS, in lockstep or realtime;
  /// lockstep also sets recorder_backpressure to stack.lockstep_timeout_s.
  StackProfiles(const io::RunConfig& config, bool lockstep);
  Qos state;              ///< vehicle_state_qos
  Qos command;            ///< thruster_command_qos
  Qos thruster_status;    ///< thruster_status_qos
  Qos controller_status;  ///< controller_status_qos
  /// Lockstep: how long a recorded topic's writer may block on a recorder that is behind (see
  /// recorded_writer_qos); realtime: empty, a writer never blocks.
  std::optional<std::chrono::nanoseconds> recorder_backpressure;
};

/// Realtime writer history kept for the recorder, in samples: 10 s at 100 Hz, 1 s at 1 kHz. A reliable
/// keep-last writer holds that many samples all run, acknowledged or not (Cyclone 0.10.2), at about
/// 4.4 kB each for ThrusterStatus: 4096 took the plant and the controller from 10 to 28 MB.
inline constexpr std::int32_t kRecorderDepth = 1024;
/// Lockstep: unacknowledged samples a recorded writer holds before a write blocks (freed once acknowledged).
inline constexpr std::int32_t kRecorderMaxUnacked = 4096;

/// A periodic-topic writer profile for a topic the monitor records (the same policies otherwise).
/// Realtime (no backpressure): KEEP_LAST kRecorderDepth, so a write never blocks the loop and a
/// recorder behind by up to that many samples still gets them repaired. Lockstep (backpressure =
/// the longest a write may block): KEEP_ALL, at most kRecorderMaxUnacked unacknowledged samples, then
/// the write blocks until the recorder acknowledges — a starved recorder slows a lockstep run down
/// instead of losing the oldest samples silently (it lost 174 of 200 001 commands beside two other
/// stacks on two cores with keep-last).
Qos recorded_writer_qos(Qos profile, std::optional<std::chrono::nanoseconds> backpressure);

/// The monitor's (recorder's) reader profile on a periodic topic: KEEP_ALL, every sample kept.
/// History is not part of request/offer matching, so it matches the writer's profile.
Qos recorder_reader_qos(Qos profile);

/// FaultCommand: RELIABLE + TRANSIENT_LOCAL + KEEP_LAST 1 per (vehicle_id, event_id) instance, so a late-joining
/// plant receives the whole current fault set, one sample per event.
Qos fault_command_qos();

/// HealthStatus: RELIABLE + TRANSIENT_LOCAL + KEEP_LAST 1 so a (re)started controller gets the latest verdict at once.
Qos health_status_qos();

/// BridgeRequest: RELIABLE + VOLATILE + KEEP_LAST 8: an arm request reaches a running bridge, and a
/// bridge that starts later never sees (and never arms from) an old one.
Qos bridge_request_qos();

}  // namespace auv::dds
