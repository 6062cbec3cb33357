#pragma once
/// The plant emulator: the true plant of the core behind the DDS topics, standing in for the
/// thruster hardware. It owns simulated time.
#include <array>
#include <cstdint>
#include <map>
#include <set>

#include <optional>

#include "auv/core/plant.hpp"
#include "auv/core/sensor_noise.hpp"
#include "auv/dds/dds.hpp"
#include "auv/io/config.hpp"
#include "auv/node/runtime.hpp"

namespace auv::plant {

/// How simulated time advances.
enum class TimingMode {
  kLockstep,  ///< publish state, wait for the command answering it, integrate one control period
  kRealtime,  ///< integrate against the wall clock at the plant rate, holding the latest command
};

/// Process options beyond the configuration.
struct PlantOptions {
  TimingMode mode = TimingMode::kLockstep;  ///< timing mode
  int expect_readers = 2;                   ///< state readers to wait for before starting (controller, monitor)
  bool expect_faults = false;               ///< wait for a whole fault timeline before starting
  double startup_timeout_s = 30.0;          ///< bound on those waits (s)
  int max_lockstep_timeouts = 3;            ///< consecutive missing commands before giving up (lockstep)
};

/// Age of the newest command at each realtime plant step (after the first command), in 1 ms bins:
/// the data that chooses stack.command_timeout_s (the shortest timeout no healthy run trips).
class CommandAgeStats {
 public:
  static constexpr int kBins = 2000;  ///< 0 to 2 s in 1 ms bins; older ages count in the last bin
  /// Counts one step's command age (ns).
  void add(std::int64_t age_ns);
  /// Steps counted.
  std::uint64_t count() const { return n_; }
  /// The q-quantile (0..1) of the ages, as the upper edge of its bin (s); 0 before any.
  double quantile_s(double q) const;
  /// The largest age counted (s).
  double max_s() const { return static_cast<double>(max_ns_) * 1e-9; }

 private:
  std::array<std::uint64_t, kBins> bins_{};
  std::uint64_t n_ = 0;
  std::int64_t max_ns_ = 0;
};

/// Counters the plant reports at the end.
struct PlantReport {
  std::uint64_t steps = 0;               ///< plant steps integrated
  std::uint64_t states_published = 0;    ///< VehicleState samples
  std::uint64_t commands_applied = 0;    ///< commands received and applied
  std::uint64_t commands_rejected = 0;   ///< non-finite or malformed commands refused
  std::uint64_t failsafe_periods = 0;    ///< control periods (or state periods) at zero thrust
  std::uint64_t failsafe_trips = 0;      ///< realtime: times the failsafe engaged after commands had arrived
  CommandAgeStats command_age;           ///< realtime: the newest command's age at each step
  std::uint64_t lockstep_timeouts = 0;   ///< bounded waits that expired
  std::uint64_t overruns = 0;            ///< realtime states published late by more than one plant step
  std::uint64_t wakeups = 0;             ///< realtime: times the loop woke (a state due, a command, the failsafe)
  int faults_known = 0;                  ///< fault events held
};

/// The plant process's node: topics in, topics out, the core plant in between.
class PlantNode {
 public:
  /// Creates the topics, readers and writers (throws std::runtime_error on DDS setup failure).
  PlantNode(const io::RunConfig& config, dds::DomainParticipant& participant, const PlantOptions& options);
  /// Runs to the scenario's end (or a stop signal); returns the process exit status.
  int run();
  /// What happened.
  const PlantReport& report() const { return report_; }

 private:
  bool wait_for_peers();
  void poll_faults();
  /// Takes every command sample; calls on_command for each valid one of this vehicle.
  template <class F>
  void take_commands(F&& on_command);
  void publish_state();
  void publish_thruster_status(double sim_time, const Vec8& commanded, bool failsafe);
  int run_lockstep();
  int run_realtime();
  void flush();

  io::RunConfig config_;
  PlantOptions options_;
  dds::DomainParticipant& participant_;
  dds::StackProfiles qos_;  // the periodic topics' QoS, from this configuration
  dds::PubSub pubsub_;  // this vehicle's partitions (stack.own_partition): every reader and writer below lives in them
  dds::Topic<auv_msgs_VehicleState> state_topic_;
  dds::Topic<auv_msgs_ThrusterCommand> command_topic_;
  dds::Topic<auv_msgs_ThrusterStatus> status_topic_;
  dds::Topic<auv_msgs_FaultCommand> fault_topic_;
  dds::DataWriter<auv_msgs_VehicleState> state_writer_;
  dds::DataWriter<auv_msgs_ThrusterStatus> status_writer_;
  dds::DataReader<auv_msgs_ThrusterCommand> command_reader_;
  dds::DataReader<auv_msgs_FaultCommand> fault_reader_;
  dds::WaitSet waitset_;
  PlantSimulator plant_;
  SensorNoise noise_;                            // what the published state adds to the truth (plant.sensor_noise)
  std::optional<VehicleState> published_truth_;  // the truth of the last state published
  std::map<int, FaultEvent> faults_;  // by event_id: the timeline is rebuilt in id order
  /// Per fault writer (injector): the event ids it sent and the size of its timeline. The timeline
  /// is complete when every writer's is: an ad hoc injector's one event does not stand for a
  /// scenario's whole timeline.
  struct WriterTimeline {
    std::set<int> event_ids;
    int size = 0;
  };
  std::map<dds_instance_handle_t, WriterTimeline> fault_writers_;
  /// True once an injector's timeline of the configuration's size is here and none is missing an event.
  bool timeline_complete() const;
  /// Events held of the timelines announced (for the log).
  int timeline_events_expected() const;
  std::uint64_t state_seq_ = 0;
  std::uint64_t status_seq_ = 0;
  PlantReport report_;
  node::RateLimiter reject_log_;
};

}  // namespace auv::plant
