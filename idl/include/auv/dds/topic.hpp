#pragma once
/// Typed topics (ISO C++: dds::topic::Topic<T>); TopicTraits<T> maps a generated type to its descriptor.
#include <string>

#include "auv/dds/participant.hpp"

namespace auv::dds {

/// Specialise per generated IDL type: static const dds_topic_descriptor_t* descriptor() noexcept.
template <class T>
struct TopicTraits;

/// A topic of type T in a participant.
template <class T>
class Topic : public Entity {
 public:
  /// Creates (or finds the local twin of) topic name with T's type; throws on failure.
  Topic(const DomainParticipant& participant, std::string name, const Qos* qos = nullptr)
      : Entity(create(participant, name, qos)), name_(std::move(name)) {}
  /// The topic name.
  const std::string& name() const noexcept { return name_; }

 private:
  static dds_entity_t create(const DomainParticipant& p, const std::string& name, const Qos* qos) {
    return check(dds_create_topic(p.handle(), TopicTraits<T>::descriptor(), name.c_str(),
                                  qos ? qos->get() : nullptr, nullptr),
                 "dds_create_topic");
  }
  std::string name_;
};

}  // namespace auv::dds
