#pragma once
/// The one place that knows both the IDL types (auv_msgs_*) and the core types (auv::*). Pure struct
/// conversion, no DDS calls. from_msg validates: non-finite numbers, thruster ids outside 0..8,
/// effectiveness outside [0, 1] and unknown enum values are rejected with a reason, never converted.
#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "auv/core/controller.hpp"
#include "auv/core/faults.hpp"
#include "auv/core/types.hpp"
#include "auv_msgs.h"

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
};
/// Number of HealthAlarm bits.
inline constexpr int kAlarmCount = 8;
/// The name of HealthAlarm bit i (1u << i), as logs and auv-tap show it.
inline constexpr const char* kAlarmNames[kAlarmCount] = {"controller-lost", "plant-lost", "faults-lost", "deadline",
                                                         "tracking",        "saturation", "rejected-data", "failsafe"};
/// "plant-lost,deadline" for the set bits of alarms; "" for none.
std::string alarm_names(std::uint32_t alarms);

/// A VehicleState sample: header plus the core state (state.t = sim_time).
struct StateSample {
  std::int32_t vehicle_id = 0;  ///< key
  std::uint64_t seq = 0;        ///< sample counter
  std::int64_t stamp_ns = 0;    ///< wall clock at publication
  VehicleState state;           ///< η, ν, t
};

/// A ThrusterCommand sample.
struct CommandSample {
  std::int32_t vehicle_id = 0;                 ///< key
  std::uint64_t seq = 0;                       ///< sample counter
  std::uint64_t state_seq = 0;                 ///< the state this answers
  Vec8 u = Vec8::Zero();                       ///< command (N)
  std::array<bool, kThrusters> saturated{};    ///< clipped thrusters
  ControllerMode mode = ControllerMode::kApism;  ///< law that produced it
  ControlStatus status = ControlStatus::kOk;   ///< kOk or why u is zero
};

/// A ThrusterStatus sample.
struct ThrusterStatusSample {
  std::int32_t vehicle_id = 0;               ///< key
  std::uint64_t seq = 0;                     ///< sample counter
  double sim_time = 0.0;                     ///< simulated time (s)
  Vec8 commanded = Vec8::Zero();             ///< N
  Vec8 applied = Vec8::Zero();               ///< N
  Vec8 effectiveness = Vec8::Ones();         ///< true e_i in [0, 1]
  bool failsafe = false;                     ///< plant applied zero thrust
};

/// A FaultCommand sample: instance key (vehicle_id, event_id) plus the core event.
struct FaultSample {
  std::int32_t vehicle_id = 0;  ///< key
  std::int32_t event_id = 0;    ///< key
  std::int32_t timeline_size = 0;  ///< events in its timeline (an ad hoc event is a timeline of one)
  FaultEvent event;             ///< the event
};

/// Timing and rejection counters of the control loop (plain numbers, no DDS).
struct ControllerTiming {
  std::int64_t compute_time_ns = 0;     ///< last step's compute time
  std::int64_t period_mean_ns = 0;      ///< mean loop period
  std::int64_t period_max_ns = 0;       ///< longest loop period
  std::int64_t period_jitter_ns = 0;    ///< period standard deviation
  std::uint64_t deadline_misses = 0;    ///< state deadline misses seen
  std::uint64_t stale_rejected = 0;     ///< states rejected as stale/out of order
  std::uint64_t nonfinite_rejected = 0; ///< samples rejected by from_msg
  std::uint64_t loop_overruns = 0;      ///< loop periods the controller overran (not DDS deadline misses)
  bool zero_thrust_failsafe = false;    ///< controller is commanding zero thrust
};

/// A ControllerStatus sample.
struct ControllerStatusSample {
  std::int32_t vehicle_id = 0;  ///< key
  std::uint64_t seq = 0;        ///< sample counter
  double sim_time = 0.0;        ///< simulated time of the step (s)
  Vec6 eta_err = Vec6::Zero();  ///< η̃
  Vec6 nu_err = Vec6::Zero();   ///< ν̃
  Vec6 s = Vec6::Zero();        ///< sliding variable
  double beta_hat = 0.0;        ///< β̂
  Vec6 tau_model = Vec6::Zero();   ///< τ1
  Vec6 tau_pi = Vec6::Zero();      ///< τ2
  Vec6 tau_switch = Vec6::Zero();  ///< τ3
  Vec6 tau_nn = Vec6::Zero();      ///< τ4
  Vec6 tau_reach = Vec6::Zero();   ///< τ5
  ControllerTiming timing;         ///< loop timing
};

/// A HealthStatus sample.
struct HealthSample {
  std::int32_t vehicle_id = 0;         ///< key
  std::uint64_t seq = 0;               ///< sample counter
  std::int64_t stamp_ns = 0;           ///< wall clock at publication
  bool controller_alive = false;       ///< controller writers alive
  bool plant_alive = false;            ///< plant writers alive
  bool faults_alive = false;           ///< fault injector alive
  std::uint64_t deadline_misses = 0;   ///< total deadline misses seen by the monitor
  std::uint32_t alarms = 0;            ///< HealthAlarm bits
  std::string message;                 ///< human-readable, truncated to 128 chars on the wire
  std::optional<Vec8> effectiveness_estimate;  ///< Ê when the monitor has one
};

/// Most characters HealthStatus.message carries.
inline constexpr std::size_t kHealthMessageMax = 128;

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

/// core → VehicleState.
auv_msgs_VehicleState to_msg(const StateSample& sample);
/// core state plus header → VehicleState.
auv_msgs_VehicleState to_msg(const VehicleState& state, std::int32_t vehicle_id, std::uint64_t seq,
                             std::int64_t stamp_ns);
/// core → ThrusterCommand.
auv_msgs_ThrusterCommand to_msg(const CommandSample& sample);
/// A control step's output → ThrusterCommand answering state_seq (u, clipped flags, status).
auv_msgs_ThrusterCommand to_command_msg(const ControlOutput& out, ControllerMode mode, std::int32_t vehicle_id,
                                        std::uint64_t seq, std::uint64_t state_seq);
/// core → ThrusterStatus.
auv_msgs_ThrusterStatus to_msg(const ThrusterStatusSample& sample);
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
