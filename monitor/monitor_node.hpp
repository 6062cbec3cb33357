#pragma once
/// The health monitor: listens to every topic, judges liveliness and alarms, publishes
/// HealthStatus, records every topic into the run folder (run.mcap, and topics/*.csv on request)
/// as samples come, and at the end writes timeseries and metrics.
#include <optional>
#include <string>

#include "auv/dds/dds.hpp"
#include "auv/io/config.hpp"
#include "auv/node/runtime.hpp"
#include "health_evaluator.hpp"
#include "recorder.hpp"
#include "segment.hpp"

namespace auv::monitor {

/// The monitor process's node.
class MonitorNode {
 public:
  /// Creates the readers (their QoS matching the writers of a lockstep or realtime stack) and the health writer;
  /// throws std::runtime_error on DDS setup failure.
  /// csv_topics: also stream topics/*.csv (the recording's CSV export, as the run goes).
  MonitorNode(const io::RunConfig& config, dds::DomainParticipant& participant, std::string out_dir, bool lockstep,
              bool csv_topics = false);
  /// Claims its segment of the run folder, streams every topic into it until a stop signal, then
  /// writes the rest of the folder; returns the exit status.
  int run();

 private:
  void drain();
  /// Sleeps until deadline_ns (monotonic), publishing health at once whenever a writer's liveliness changes.
  void wait_until(std::int64_t deadline_ns);
  /// Appends the new samples to the recording (and topics files); a failed write is logged, never fatal.
  void stream();
  /// dds::take_valid over reader: valid samples of this vehicle go to on_sample, refused ones are counted.
  template <class Msg, class F>
  void take_mine(dds::DataReader<Msg>& reader, F&& on_sample);
  /// Publishes a HealthStatus when forced (the fixed rate) or when an alarm bit or a liveliness flag
  /// differs from the last one published; true when it published.
  bool publish_health(bool force);
  int write_run_folder();

  io::RunConfig config_;
  std::string out_dir_;
  bool csv_topics_ = false;
  dds::StackProfiles qos_;  // the periodic topics' QoS, from this configuration
  dds::Topic<auv_msgs_VehicleState> state_topic_;
  dds::Topic<auv_msgs_ThrusterCommand> command_topic_;
  dds::Topic<auv_msgs_ThrusterStatus> thruster_topic_;
  dds::Topic<auv_msgs_ControllerStatus> controller_topic_;
  dds::Topic<auv_msgs_FaultCommand> fault_topic_;
  dds::Topic<auv_msgs_HealthStatus> health_topic_;
  dds::DataReader<auv_msgs_VehicleState> state_reader_;
  dds::DataReader<auv_msgs_ThrusterCommand> command_reader_;
  dds::DataReader<auv_msgs_ThrusterStatus> thruster_reader_;
  dds::DataReader<auv_msgs_ControllerStatus> controller_reader_;
  dds::DataReader<auv_msgs_FaultCommand> fault_reader_;
  dds::DataWriter<auv_msgs_HealthStatus> health_writer_;
  dds::WaitSet liveliness_waitset_;  // wakes the loop on any reader's liveliness change
  RunSegment segment_;               // where this monitor records (chosen in run())
  Recorder recorder_;
  HealthEvaluator evaluator_;
  std::uint64_t rejected_ = 0;
  node::RateLimiter reject_log_;  // the refused-sample warning, at most once a second
  std::uint64_t health_seq_ = 0;
  std::uint32_t last_alarms_ = 0;
  std::optional<dds::HealthSample> last_health_;  // the last one published
  node::RateLimiter write_error_log_;
  bool stream_failed_ = false;  // some append failed: the topics are rewritten whole at the end
  bool seen_controller_ = false, seen_plant_ = false;
  bool qos_mismatch_reported_ = false;  // a writer this monitor cannot read was reported (once)
  /// Logs, once, a state or command writer whose QoS this monitor's readers refuse (the wrong --mode).
  void report_qos_mismatch();
};

}  // namespace auv::monitor
