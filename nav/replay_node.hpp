#pragma once
/// auv-nav replay: a navigation source that publishes a recorded track as VehicleState, each row
/// at its recorded simulated time, in real time, with this source's id and its own seq from 1.
/// A real navigation source (DVL/INS) takes the same place: see bridge/README.md.
#include <cstdint>
#include <vector>

#include "auv/dds/dds.hpp"
#include "auv/io/config.hpp"
#include "replay_file.hpp"

namespace auv::nav {

/// Options beyond the configuration.
struct ReplayOptions {
  int expect_readers = 2;           ///< state readers to wait for before the first row (controller, monitor)
  double startup_timeout_s = 30.0;  ///< bound on that wait (s)
};

/// The replaying node.
class ReplayNode {
 public:
  /// Creates the VehicleState writer with the stack's realtime state QoS (throws on DDS failure).
  ReplayNode(const io::RunConfig& config, dds::DomainParticipant& participant, std::vector<NavRow> track,
             const ReplayOptions& options);
  /// Publishes the whole track (or until a stop signal); returns the exit status.
  int run();

 private:
  io::RunConfig config_;
  ReplayOptions options_;
  std::vector<NavRow> track_;
  dds::StackProfiles qos_;
  dds::Topic<auv_msgs_VehicleState> topic_;
  dds::DataWriter<auv_msgs_VehicleState> writer_;
  std::uint64_t seq_ = 0;
};

}  // namespace auv::nav
