#pragma once
/// Publishers and subscribers (ISO C++: dds::pub::Publisher, dds::sub::Subscriber): the PARTITION a
/// process's writers and readers live in. A vehicle of a fleet keeps its samples in its own partition
/// (partitions_of() in qos_profiles.hpp), so over unicast no other vehicle's process receives them.
#include <string>
#include <vector>

#include "auv/dds/participant.hpp"

namespace auv::dds {

/// The parent of a process's writers, in the given partitions (empty: the default partition).
class Publisher : public Entity {
 public:
  /// Creates the publisher; throws std::runtime_error on failure.
  Publisher(const DomainParticipant& participant, const std::vector<std::string>& partitions);
};

/// The parent of a process's readers, in the given partitions (empty: the default partition).
class Subscriber : public Entity {
 public:
  /// Creates the subscriber; throws std::runtime_error on failure.
  Subscriber(const DomainParticipant& participant, const std::vector<std::string>& partitions);
};

/// A publisher and a subscriber in the same partitions: the parents a vehicle's node creates all its
/// writers and readers on (with partitions_of(config.stack)).
struct PubSub {
  /// Creates both; throws std::runtime_error on failure.
  PubSub(const DomainParticipant& participant, const std::vector<std::string>& partitions)
      : publisher(participant, partitions), subscriber(participant, partitions) {}
  Publisher publisher;    ///< the writers' parent
  Subscriber subscriber;  ///< the readers' parent
};

}  // namespace auv::dds
