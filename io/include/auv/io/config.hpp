#pragma once
/// Loading, validating and writing run configurations (YAML). Errors name the file, the key and
/// the reason; nothing is simulated or published from a configuration that did not validate.
#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "auv/core/scenario.hpp"

namespace auv::io {

/// A configuration that does not validate: "FILE: KEY: REASON".
class ConfigError : public std::runtime_error {
 public:
  /// Builds the message from its three parts.
  ConfigError(std::string file, std::string key, std::string reason);
  /// The file the error is in.
  const std::string& file() const { return file_; }
  /// The dotted key path (e.g. "controller.k1[3]").
  const std::string& key() const { return key_; }
  /// Why the value was refused.
  const std::string& reason() const { return reason_; }

 private:
  std::string file_, key_, reason_;
};

/// How VehicleState and ThrusterCommand are delivered in a realtime stack (lockstep is always reliable).
enum class ControlQos {
  kSensorData,  ///< ROS 2 sensor-data style: best-effort, keep-last 1, volatile; a lost sample is simply skipped
  kReliable,    ///< reliable keep-last 1: a lost sample holds the next ones back until it is repaired
};
/// Control QoS names as written in configs.
inline constexpr std::array<EnumName<ControlQos>, 2> kControlQosNames{
    {{ControlQos::kSensorData, "sensor_data"}, {ControlQos::kReliable, "reliable"}}};
/// The name table of ControlQos (enum_names overload, found by argument-dependent lookup).
constexpr const auto& enum_names(ControlQos) { return kControlQosNames; }

/// How a process's control thread is scheduled (`stack.realtime.policy`).
enum class RealtimePolicy {
  kOther,  ///< SCHED_OTHER: the kernel's normal time sharing
  kFifo,   ///< SCHED_FIFO at stack.realtime.priority: the control thread, and DDS's receive thread (dds_receive)
};
/// Realtime policy names as written in configs.
inline constexpr std::array<EnumName<RealtimePolicy>, 2> kRealtimePolicyNames{
    {{RealtimePolicy::kOther, "other"}, {RealtimePolicy::kFifo, "fifo"}}};
/// The name table of RealtimePolicy (enum_names overload, found by argument-dependent lookup).
constexpr const auto& enum_names(RealtimePolicy) { return kRealtimePolicyNames; }

/// Where a lockstep plant and controller run (`stack.lockstep_cpu`).
enum class LockstepCpu {
  kShared,  ///< every thread of both on one CPU, picked by the DDS domain (node::share_lockstep_cpu)
  kAny,     ///< wherever the kernel puts them
};
/// Lockstep CPU names as written in configs.
inline constexpr std::array<EnumName<LockstepCpu>, 2> kLockstepCpuNames{
    {{LockstepCpu::kShared, "shared"}, {LockstepCpu::kAny, "any"}}};
/// The name table of LockstepCpu (enum_names overload, found by argument-dependent lookup).
constexpr const auto& enum_names(LockstepCpu) { return kLockstepCpuNames; }

/// Highest SCHED_FIFO priority on Linux (sched_get_priority_max(SCHED_FIFO)).
inline constexpr int kMaxRealtimePriority = 99;
/// Highest CPU index accepted for stack.realtime.cpu (CPU_SETSIZE − 1 in glibc).
inline constexpr int kMaxCpuIndex = 1023;

/// The control thread's scheduling (`stack.realtime:`); missing permissions fall back with one warning.
struct RealtimeParams {
  RealtimePolicy policy = RealtimePolicy::kOther;  ///< scheduling policy of the control thread
  int priority = 0;           ///< SCHED_FIFO priority 1..99 (fifo); 0 with other
  bool lock_memory = false;   ///< mlockall(MCL_CURRENT | MCL_FUTURE): no page fault in a step
  int cpu = -1;               ///< pin the control thread to this CPU; -1: any
  /// With fifo: DDS's receive thread, which hands the thread its samples, at the same priority (one receive thread).
  bool dds_receive = true;
};

/// The rule joining stack.realtime's fields (each field's range is in config_fields.hpp): fifo needs
/// a priority 1..99, other takes none. Throws ConfigError naming `file` and the key.
inline void validate(const RealtimeParams& r, const std::string& file) {
  if (r.policy == RealtimePolicy::kFifo && r.priority < 1)
    throw ConfigError(file, "stack.realtime.priority", "must be 1.." + std::to_string(kMaxRealtimePriority) +
                                                           " with policy fifo (got " + std::to_string(r.priority) + ")");
  if (r.policy == RealtimePolicy::kOther && r.priority != 0)
    throw ConfigError(file, "stack.realtime.priority",
                      "must be 0 with policy other (got " + std::to_string(r.priority) + "): set policy: fifo");
}

/// Settings of the multi-process stack (the `stack:` section); unused offline.
struct StackParams {
  int vehicle_id = 1;                  ///< key of every topic instance this vehicle publishes
  /// A fleet: this vehicle's processes publish and subscribe in DDS partition "vehicle-<vehicle_id>"
  /// (dds::partitions_of), so no other vehicle's process receives its samples; false: the default partition.
  bool own_partition = false;
  int state_source_id = 1;             ///< id of the one navigation source whose VehicleState the controller uses
  double state_rate_hz = 100.0;        ///< VehicleState publication rate (Hz)
  /// Plant failsafe: zero thrust when commands are older (s). From data (bench/command_timeout.sh, docs/reliability.md):
  /// twice the largest command age a quiet 10-minute realtime run showed (49 ms).
  double command_timeout_s = 0.1;
  double state_max_age_s = 0.1;        ///< controller rejects state older than this (wall s, realtime)
  int missing_state_periods = 10;      ///< controller commands zero thrust after this many periods without state
  /// Controller: a state writer whose clock is more than this off ours (s) raises the clock-skew
  /// alarm, and its states are then judged by their delay beyond the least one seen. Far above a
  /// link's one-way latency (µs–ms), far below state_max_age_s's purpose.
  double clock_skew_tolerance_s = 0.02;
  double liveliness_lease_s = 0.2;     ///< controller's manual liveliness lease (s)
  double deadline_periods = 5.0;       ///< state/command topic deadline, in controller periods
  double lockstep_timeout_s = 2.0;     ///< plant's bounded wait for the answering command (s)
  /// Lockstep: the plant and the controller take turns, so one CPU for both costs no parallelism and spares
  /// every hand-off between them a wake-up across CPUs (bench/README.md, "One CPU for the lockstep pair").
  LockstepCpu lockstep_cpu = LockstepCpu::kShared;
  double alarm_position_error_m = 0.1;     ///< monitor: tracking alarm when ‖η̃₁..₃‖ exceeds this (m)
  double alarm_saturation_fraction = 0.5;  ///< monitor: alarm when this share of a 1 s window saturates
  double health_rate_hz = 10.0;        ///< HealthStatus publication rate (Hz)
  ControlQos control_qos = ControlQos::kSensorData;  ///< realtime VehicleState/ThrusterCommand delivery
  RealtimeParams realtime;             ///< a realtime control thread: policy, priority, memory, CPU (not lockstep)
};

/// A complete run configuration: the scenario and the stack settings.
struct RunConfig {
  ScenarioConfig scenario;  ///< model, plant, controller, reference, faults, metrics
  StackParams stack;        ///< process settings
  std::string source;       ///< where it was loaded from ("fault1 (built-in)", a path…)
};

/// Directory that holds the shipped scenarios (deploy/scenarios), overridable with AUV_SCENARIO_DIR.
std::string scenario_directory();

/// The scenario names there (each FILE.yaml's stem), sorted; empty when the directory cannot be read.
std::vector<std::string> scenario_names();

/// A scenario name ("fault1") or a path ("my.yaml") → the YAML file to load.
std::string resolve_scenario_path(const std::string& name_or_path);

/// Loads a file: defaults (the paper's setup), overlaid by every key in the file; then validates.
/// Throws ConfigError.
RunConfig load_run_config(const std::string& name_or_path);

/// Loads from YAML text (tests); `file` names it in errors.
RunConfig load_run_config_from_string(const std::string& yaml, const std::string& file);

/// Reads the one YAML document of a file. Refuses, as ConfigError: a directory, a file that cannot
/// be read, a syntax error, an empty file (or only comments) and a second document.
YAML::Node load_yaml_file(const std::string& path);

/// The same for YAML text; `file` names it in errors.
YAML::Node load_yaml_string(const std::string& yaml, const std::string& file);

/// Semantic checks on a whole configuration; throws ConfigError naming the key.
void validate(const RunConfig& config, const std::string& file);

/// Where what the controller is told of its thrusters (thrusters.lag_s, thrusters.dead_band_n) differs from the
/// thrusters the plant emulates (plant.thruster_response, when enabled) while something uses it (fdi.enabled, and
/// for the lag controller.lag_compensation.enabled): one sentence each, naming both keys and both values. Not
/// errors: an untold lag is an experiment (fault1-lag). Without emulation the told values may describe real thrusters.
std::vector<std::string> thruster_knowledge_notes(const ScenarioConfig& c);
/// Logs each of thruster_knowledge_notes(c) as a warning (auv-sim run and check, auv-controller).
void warn_thruster_knowledge(const ScenarioConfig& c);

/// The complete resolved configuration as YAML (loadable again with load_run_config).
std::string to_yaml(const RunConfig& config);

/// The copy of the thruster calibration a run folder holds beside config.yaml.
inline constexpr const char* kRunCalibrationFile = "calibration.yaml";

/// One file of a run folder's configuration.
struct RunConfigFile {
  std::string name;  ///< file name in the run folder (config.yaml, calibration.yaml)
  std::string text;  ///< its content
};
/// The files write_run_config writes: config.yaml (to_yaml, naming calibration.yaml when the plant
/// emulates thrusters) and that calibration's text. Throws std::runtime_error when it cannot be read.
std::vector<RunConfigFile> run_config_files(const RunConfig& config);

/// Writes DIR/config.yaml (to_yaml) and, when plant.thruster_response names a calibration, copies
/// that file to DIR/calibration.yaml, which config.yaml then names: the run folder re-runs on its
/// own, wherever it is moved. Throws std::runtime_error when a file cannot be written.
void write_run_config(const std::string& dir, const RunConfig& config);

/// True when every key of the field lists has the same value in a and b (`source` is not a key).
bool equal(const RunConfig& a, const RunConfig& b);

/// The first key (e.g. "controller.k1[2]", "faults.size") whose value differs; empty when equal.
std::string first_difference(const RunConfig& a, const RunConfig& b);

/// docs/configuration.md: every key with its unit, default and allowed values, from the field lists.
std::string configuration_reference_markdown();

/// Parses one fault event from a YAML map (shared by configs and the fault service's timelines).
FaultEvent parse_fault_event(const YAML::Node& node, const std::string& file, const std::string& key);

/// Parses a fault kind name; throws ConfigError.
FaultKind parse_fault_kind(const std::string& name, const std::string& file, const std::string& key);

}  // namespace auv::io
