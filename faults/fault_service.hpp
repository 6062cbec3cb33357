#pragma once
/// The fault injector's DDS side: one FaultCommand writer that publishes a validated timeline and then
/// holds it (TRANSIENT_LOCAL data lives with the writer) for late-joining plants, monitors and controllers.
#include <chrono>
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "auv/core/faults.hpp"
#include "auv/dds/dds.hpp"

namespace auv::faults {

/// Publishes one fault timeline on auv_FaultCommand and keeps it available until stopped.
class FaultService {
 public:
  /// Joins domain and creates the writer (dds::fault_command_qos, no auto-dispose); throws std::runtime_error.
  FaultService(int domain, std::int32_t vehicle_id, const std::vector<std::string>& partitions = {});

  /// Reads the topic's transient-local history for window (wall time; ends early on a stop request) and
  /// returns the event ids other injectors hold for this vehicle (empty when none). Call before publish.
  std::set<std::int32_t> scan_held_event_ids(std::chrono::nanoseconds window);

  /// True when a plant (or bridge) matched: a participant with a reader of this topic that also
  /// writes auv_VehicleState. A monitor or an auv-tap alone does not count.
  bool plant_matched() const;

  /// Polls (bounded; ends early on a stop request) until plant_matched(); true when it did.
  bool wait_for_plant(std::chrono::nanoseconds timeout);

  /// Polls (bounded) until at least count readers matched; logs the outcome; true when they did.
  bool wait_for_readers(std::uint32_t count, std::chrono::nanoseconds timeout);

  /// Converts every event first (nothing is written if one is refused), then writes them with event_id
  /// first_event_id.. in order and timeline_size = events.size(). Throws std::runtime_error.
  void publish(const std::vector<FaultEvent>& events, std::int32_t first_event_id = 1);

  /// Keeps the writer (and so the timeline) alive until SIGINT/SIGTERM or, if set, exit_after of wall time;
  /// logs readers as they match and unmatch.
  void hold(std::optional<std::chrono::nanoseconds> exit_after);

  /// Readers matched now, observers (auv-live, auv-tap) not counted.
  std::uint32_t matched_readers() const;

 private:
  std::int32_t vehicle_id_;
  dds::DomainParticipant participant_;
  dds::PubSub pubsub_;  // every writer and reader below lives in its partitions
  dds::Topic<auv_msgs_FaultCommand> topic_;
  dds::DataWriter<auv_msgs_FaultCommand> writer_;
};

}  // namespace auv::faults
