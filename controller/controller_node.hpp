#pragma once
/// The controller process's node: VehicleState in, ThrusterCommand and ControllerStatus out, the
/// core's APISM-FTC in between. It never knows whether a plant, a bridge or a replay answers.
#include <cstdint>
#include <optional>

#include "auv/core/controller.hpp"
#include "auv/core/effectiveness_estimator.hpp"
#include "auv/dds/conversion.hpp"
#include "auv/dds/dds.hpp"
#include "auv/io/config.hpp"
#include "auv/node/runtime.hpp"

namespace auv::controller {

/// How the loop is paced.
enum class TimingMode {
  kRealtime,  ///< own fixed-rate loop on CLOCK_MONOTONIC (absolute deadlines), freshest state
  kLockstep,  ///< exactly one command per state sample, for deterministic runs
};

/// What the loop decided about the state it had at a tick.
enum class StateVerdict {
  kFresh,    ///< a new, valid, recent sample: run the law
  kNone,     ///< nothing new this period
  kStale,    ///< too old (wall clock) or not newer than the last one used
  kInvalid,  ///< rejected by validation (non-finite…)
};

/// The controller's node.
class ControllerNode {
 public:
  /// Creates topics, readers, writers; throws std::runtime_error on DDS setup failure.
  ControllerNode(const io::RunConfig& config, dds::DomainParticipant& participant, TimingMode mode);
  /// Runs until a stop signal; returns the process exit status.
  int run();

 private:
  int run_lockstep();
  int run_realtime();
  /// Takes every available state sample; keeps the newest valid one in latest_.
  StateVerdict take_state(std::int64_t now_wall_ns, bool check_age);
  void control(const dds::StateSample& s, std::int64_t loop_start_ns);
  void command_zero(const char* why);
  /// Active allocation: folds new thruster telemetry into Ê (in lockstep, waits for the period
  /// that ended at `until_t`, so the run stays deterministic) and hands Ê to the law.
  void update_effectiveness(std::optional<double> until_t);
  void publish(const ControlOutput& out, std::uint64_t state_seq, double sim_time);

  io::RunConfig config_;
  TimingMode mode_;
  dds::DomainParticipant& participant_;
  dds::StackProfiles qos_;  // the periodic topics' QoS, from this configuration
  dds::Topic<auv_msgs_VehicleState> state_topic_;
  dds::Topic<auv_msgs_ThrusterCommand> command_topic_;
  dds::Topic<auv_msgs_ControllerStatus> status_topic_;
  dds::DataReader<auv_msgs_VehicleState> state_reader_;
  dds::DataWriter<auv_msgs_ThrusterCommand> command_writer_;
  dds::DataWriter<auv_msgs_ControllerStatus> status_writer_;
  dds::WaitSet waitset_;
  ApismController law_;
  std::optional<dds::Topic<auv_msgs_ThrusterStatus>> telemetry_topic_;    // active allocation only
  std::optional<dds::DataReader<auv_msgs_ThrusterStatus>> telemetry_reader_;
  EffectivenessEstimator estimator_;
  double last_telemetry_t_ = -1.0;
  double dt_;                            // nominal control period (s)
  std::optional<double> last_state_t_;   // simulated time of the last state used
  std::optional<dds::StateSample> latest_;   // newest valid sample not yet used
  std::uint64_t last_used_seq_ = 0;
  std::uint64_t command_seq_ = 0;
  std::uint64_t status_seq_ = 0;
  std::uint64_t steps_ = 0;
  int periods_without_state_ = 0;
  dds::ControllerTiming timing_;
  node::PeriodStats periods_;
  node::RateLimiter stale_log_, invalid_log_, telemetry_log_;
};

}  // namespace auv::controller
