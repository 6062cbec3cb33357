#pragma once
/// The domain participant (ISO C++: dds::domain::DomainParticipant).
#include "auv/dds/entity.hpp"
#include "auv/dds/listener.hpp"
#include "auv/dds/qos.hpp"

namespace auv::dds {

/// Joins a DDS domain. Cyclone reads its configuration (interfaces, discovery, lease) from the
/// CYCLONEDDS_URI environment variable; pass an explicit domain id so one XML with <Domain Id="any">
/// serves every domain. Deleting the participant deletes every topic, reader, writer and waitset in it.
class DomainParticipant : public Entity {
 public:
  /// Creates the participant on domain (0..232, or DDS_DOMAIN_DEFAULT); throws std::runtime_error on failure.
  explicit DomainParticipant(dds_domainid_t domain = DDS_DOMAIN_DEFAULT, const Qos* qos = nullptr,
                             const Listener* listener = nullptr);
  /// The domain id actually joined.
  dds_domainid_t domain_id() const;
  /// Asserts liveliness of every MANUAL_BY_PARTICIPANT writer of this participant (a write does too).
  [[nodiscard]] dds_return_t assert_liveliness() noexcept;
};

/// Short ISO-flavoured alias.
using Participant = DomainParticipant;

}  // namespace auv::dds
