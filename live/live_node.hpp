#pragma once
/// auv-live's node: the stack's topics, read as an observer (best effort, never counted as a peer,
/// never slowing a writer), served over the Foxglove WebSocket protocol on the channels and schemas
/// of the run's recording, with the built-in dashboard; and the shipped faults injected on a
/// viewer's request (channel auv_FaultRequest), answered with a status.
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "auv/core/faults.hpp"
#include "auv/dds/dds.hpp"
#include "auv/io/config.hpp"
#include "auv/live/foxglove_server.hpp"
#include "auv/node/runtime.hpp"

namespace auv::live {

/// The client channel a viewer publishes fault requests on ({"fault": "<name>"}).
inline constexpr const char* kFaultRequestTopic = "auv_FaultRequest";

/// One shipped fault a viewer may inject: a scenario's timeline, shifted to start now.
struct FaultMenuEntry {
  std::string name;                 ///< the scenario's name (fault1, dead, …)
  std::string description;          ///< what it does, for the button's confirmation
  std::vector<FaultEvent> events;   ///< its events, times as in the scenario
};

/// The shipped faults: every scenario in dir with faults, one entry per distinct timeline, by name.
/// Throws io::ConfigError for a scenario that does not validate.
std::vector<FaultMenuEntry> load_fault_menu(const std::string& dir);

/// events moved so that the first onset is at now_s (s), the others keeping their offsets.
std::vector<FaultEvent> shift_to(const std::vector<FaultEvent>& events, double now_s);

/// Where the node serves and what it offers.
struct LiveOptions {
  ServerOptions server;              ///< address, port, dashboard folder
  std::string mode = "lockstep";     ///< the stack's timing mode, told to viewers
  std::vector<FaultMenuEntry> faults;  ///< the shipped faults
  std::string port_file;             ///< write the bound port here once serving ("" : none)
};

/// The node. run() serves until a stop signal.
class LiveNode {
 public:
  /// Creates the readers and the fault writer; throws std::runtime_error on DDS failure.
  LiveNode(const io::RunConfig& config, dds::DomainParticipant& participant, LiveOptions options);
  /// Starts the server (false, logged, when it cannot bind) and forwards samples until a stop signal.
  bool run();

 private:
  /// Takes what each reader holds and publishes it to the subscribed viewers.
  void forward();
  /// Handles the fault requests queued by the server's I/O thread.
  void handle_requests();
  /// The viewers' metadata (serverInfo): vehicle, mode, limits, bands, alarm names, fault menu.
  std::map<std::string, std::string> metadata() const;

  io::RunConfig config_;
  LiveOptions options_;
  FoxgloveServer server_;
  dds::Topic<auv_msgs_VehicleState> state_topic_;
  dds::Topic<auv_msgs_ThrusterCommand> command_topic_;
  dds::Topic<auv_msgs_ThrusterStatus> thruster_topic_;
  dds::Topic<auv_msgs_ControllerStatus> controller_topic_;
  dds::Topic<auv_msgs_FaultCommand> fault_topic_;
  dds::Topic<auv_msgs_HealthStatus> health_topic_;
  dds::PubSub pubsub_;  // the vehicle's partitions (stack.own_partition): it reads and injects there
  dds::DataReader<auv_msgs_VehicleState> state_reader_;
  dds::DataReader<auv_msgs_ThrusterCommand> command_reader_;
  dds::DataReader<auv_msgs_ThrusterStatus> thruster_reader_;
  dds::DataReader<auv_msgs_ControllerStatus> controller_reader_;
  dds::DataReader<auv_msgs_FaultCommand> fault_reader_;
  dds::DataReader<auv_msgs_HealthStatus> health_reader_;
  dds::DataWriter<auv_msgs_FaultCommand> fault_writer_;  // observer: never the plant's awaited fault service
  std::mutex requests_mutex_;
  std::deque<ClientMessage> requests_;   // from the I/O thread
  std::set<std::int32_t> held_event_ids_;  // FaultCommand event ids seen for this vehicle
  double last_sim_time_ = 0.0;           // newest VehicleState time (s)
  std::uint64_t rejected_ = 0;
  node::RateLimiter reject_log_;
  std::string buffer_;                    // JSON of one sample (reused)
};

}  // namespace auv::live
