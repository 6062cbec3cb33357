#pragma once
/// The controller process's node: VehicleState in, ThrusterCommand and ControllerStatus out, the
/// ControlLoop (law, pacing, watchdog, failsafe) in between; the node does the I/O only: readers,
/// writers, waitset, liveliness, logging, conversion. It never knows whether a plant, a bridge or
/// a replay answers.
#include <cstdint>
#include <optional>

#include "auv/core/effectiveness_estimator.hpp"
#include "auv/core/motion_fdi.hpp"
#include "auv/dds/conversion.hpp"
#include "auv/dds/dds.hpp"
#include "auv/dds/instance_deadline.hpp"
#include "auv/io/config.hpp"
#include "auv/node/runtime.hpp"
#include "control_loop.hpp"

namespace auv::controller {

/// The controller's node.
class ControllerNode {
 public:
  /// Creates topics, readers, writers; throws std::runtime_error on DDS setup failure.
  ControllerNode(const io::RunConfig& config, dds::DomainParticipant& participant, TimingMode mode);
  /// Runs until a stop signal; returns the process exit status.
  int run();
  /// The --timing-out figures (after run()).
  const TimingFigures& figures() const { return loop_.figures(); }

 private:
  int run_lockstep();
  int run_realtime();
  /// Takes every available state sample: refused ones are counted, the newest valid one of this
  /// vehicle is returned (keep-last 1: usually the only one).
  std::optional<StateInput> take_state();
  /// Both clocks now.
  static Instant now();
  /// Hands a step's result (for the offered state s) to DDS and the log; `start` is the monotonic
  /// time the step began.
  void handle(const LoopResult& r, const std::optional<StateInput>& s, std::int64_t start);
  /// Active allocation: folds new thruster telemetry into Ê (in lockstep, waits for the period
  /// that ended at `until_t`, so the run stays deterministic) and hands Ê to the loop.
  void update_effectiveness(std::optional<double> until_t);
  void publish(const LoopResult& r);

  io::RunConfig config_;
  TimingMode mode_;
  dds::DomainParticipant& participant_;
  dds::StackProfiles qos_;  // the periodic topics' QoS, from this configuration
  dds::PubSub pubsub_;  // this vehicle's partitions (stack.own_partition): every reader and writer below lives in them
  dds::Topic<auv_msgs_VehicleState> state_topic_;
  dds::Topic<auv_msgs_ThrusterCommand> command_topic_;
  dds::Topic<auv_msgs_ControllerStatus> status_topic_;
  // The state reader's deadline misses of this vehicle's instance (a fleet shares the topic).
  dds::InstanceDeadlines state_deadline_;
  dds::InstanceDeadlines::Own own_state_instance_;  // from the states taken as ours
  dds::DataReader<auv_msgs_VehicleState> state_reader_;
  dds::DataWriter<auv_msgs_ThrusterCommand> command_writer_;
  dds::DataWriter<auv_msgs_ControllerStatus> status_writer_;
  dds::WaitSet waitset_;
  ControlLoop loop_;
  std::optional<dds::Topic<auv_msgs_ThrusterStatus>> telemetry_topic_;    // active allocation only
  std::optional<dds::DataReader<auv_msgs_ThrusterStatus>> telemetry_reader_;
  EffectivenessEstimator estimator_;
  double last_telemetry_t_ = -1.0;
  std::optional<MotionFdi> motion_fdi_;  // active allocation with fdi.enabled: Ê from the motion, not telemetry
  std::uint64_t command_seq_ = 0;
  std::uint64_t status_seq_ = 0;
  std::int64_t compute_time_ns_ = 0;  // the last law step's, from its start to its output
  node::RateLimiter stale_log_, invalid_log_, telemetry_log_, source_log_;
};

}  // namespace auv::controller
