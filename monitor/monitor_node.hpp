#pragma once
/// The health monitor: listens to every topic, judges liveliness and alarms, publishes
/// HealthStatus, and at the end writes the run folder (timeseries, metrics, raw topics).
#include <string>

#include "auv/dds/dds.hpp"
#include "auv/io/config.hpp"
#include "auv/node/runtime.hpp"
#include "health_evaluator.hpp"
#include "recorder.hpp"

namespace auv::monitor {

/// The monitor process's node.
class MonitorNode {
 public:
  /// Creates the readers (their QoS matching the writers of a lockstep or realtime stack) and the health writer;
  /// throws std::runtime_error on DDS setup failure.
  MonitorNode(const io::RunConfig& config, dds::DomainParticipant& participant, std::string out_dir, bool lockstep);
  /// Runs until a stop signal, then writes the run folder; returns the exit status.
  int run();

 private:
  void drain();
  /// dds::take_valid over reader: valid samples of this vehicle go to on_sample, refused ones are counted.
  template <class Msg, class F>
  void take_mine(dds::DataReader<Msg>& reader, F&& on_sample);
  void publish_health();
  int write_run_folder();

  io::RunConfig config_;
  std::string out_dir_;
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
  Recorder recorder_;
  HealthEvaluator evaluator_;
  std::uint64_t rejected_ = 0;
  node::RateLimiter reject_log_;  // the refused-sample warning, at most once a second
  std::uint64_t health_seq_ = 0;
  std::uint32_t last_alarms_ = 0;
  bool seen_controller_ = false, seen_plant_ = false;
};

}  // namespace auv::monitor
