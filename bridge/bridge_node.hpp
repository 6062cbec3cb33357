#pragma once
/// The auv-bridge process's node: it takes the plant emulator's place on the same topics
/// (ThrusterCommand in, ThrusterStatus out, with the plant's QoS profiles), runs the lifecycle
/// (auv/bridge/lifecycle.hpp) at the send rate on CLOCK_MONOTONIC and drives one ThrusterDevice.
/// Arm and disarm come only as BridgeRequest samples. It publishes only what a device knows:
/// never an applied thrust or an effectiveness (those are the emulator's ground truth).
#include <cstdint>
#include <memory>
#include <optional>

#include "auv/bridge/bridge_config.hpp"
#include "auv/bridge/device.hpp"
#include "auv/bridge/lifecycle.hpp"
#include "auv/dds/dds.hpp"
#include "auv/io/config.hpp"
#include "auv/node/runtime.hpp"

namespace auv::bridge {

/// Process options beyond the two configurations.
struct BridgeOptions {
  int expect_readers = 0;           ///< ThrusterStatus readers (the monitor) to wait for before configuring
  double startup_timeout_s = 30.0;  ///< bound on that wait (s)
  std::optional<double> duration_s; ///< stop after this long (s); empty: until a stop signal
};

/// Counters the bridge reports at the end.
struct BridgeReport {
  std::uint64_t periods = 0;             ///< send periods run
  std::uint64_t sends_failed = 0;        ///< device writes refused (link down)
  std::uint64_t commands_rejected = 0;   ///< commands refused by the conversion (malformed, non-finite)
  std::uint64_t requests_accepted = 0;   ///< arm/disarm requests acted on (or already in effect)
  std::uint64_t requests_refused = 0;    ///< requests for another vehicle, too old, or refused by the lifecycle
  std::uint64_t overruns = 0;            ///< periods that started late by more than one period
};

/// The bridge's node.
class BridgeNode {
 public:
  /// Creates the topics, readers and writers and opens the device (throws std::runtime_error).
  BridgeNode(const io::RunConfig& config, const BridgeConfig& bridge, dds::DomainParticipant& participant,
             const BridgeOptions& options);
  /// Runs until a stop signal (or the duration); returns the exit status.
  int run();
  /// What happened.
  const BridgeReport& report() const { return report_; }

 private:
  bool wait_for_readers();
  void take_requests(std::int64_t now_ns);
  void take_commands(std::int64_t now_ns);
  void take_states();
  void log(const std::optional<Transition>& t);
  void publish_status();  ///< ThrusterStatus from the device's feedback and device_alive_

  io::RunConfig config_;
  BridgeConfig bridge_;
  BridgeOptions options_;
  dds::DomainParticipant& participant_;
  dds::StackProfiles qos_;
  dds::Topic<auv_msgs_ThrusterCommand> command_topic_;
  dds::Topic<auv_msgs_ThrusterStatus> status_topic_;
  dds::Topic<auv_msgs_VehicleState> state_topic_;
  dds::Topic<auv_msgs_BridgeRequest> request_topic_;
  dds::DataWriter<auv_msgs_ThrusterStatus> status_writer_;
  dds::DataReader<auv_msgs_ThrusterCommand> command_reader_;
  /// VehicleState, for its time only: ThrusterStatus.sim_time is the navigation source's clock, so
  /// the recorder lines the bridge's samples up with the states (the controller judges states).
  dds::DataReader<auv_msgs_VehicleState> state_reader_;
  /// Created once the device is configured, so no request can meet an unconfigured bridge.
  std::optional<dds::DataReader<auv_msgs_BridgeRequest>> request_reader_;
  std::unique_ptr<ThrusterDevice> device_;
  Lifecycle lifecycle_;
  double sim_time_ = 0.0;  ///< the newest VehicleState's time (s): 0 before any
  std::uint64_t status_seq_ = 0;
  bool device_alive_ = false;  // the device's alive() verdict the lifecycle last stepped on
  BridgeReport report_;
  node::RateLimiter reject_log_;
  node::RateLimiter request_log_;
};

}  // namespace auv::bridge
