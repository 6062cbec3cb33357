#pragma once
/// Typed writers (ISO C++: dds::pub::DataWriter<T>).
#include <chrono>
#include <thread>

#include "auv/dds/pubsub.hpp"
#include "auv/dds/topic.hpp"

namespace auv::dds {

/// Publishes samples of T on one topic.
template <class T>
class DataWriter : public Entity {
 public:
  /// Creates the writer with qos (see qos_profiles.hpp) in the default partition; throws std::runtime_error on failure.
  DataWriter(const DomainParticipant& participant, const Topic<T>& topic, const Qos& qos,
             const Listener* listener = nullptr)
      : DataWriter(participant.handle(), topic, qos, listener) {}
  /// Creates the writer in publisher's partitions.
  DataWriter(const Publisher& publisher, const Topic<T>& topic, const Qos& qos, const Listener* listener = nullptr)
      : DataWriter(publisher.handle(), topic, qos, listener) {}

  /// Publishes one sample (also asserts MANUAL_BY_PARTICIPANT liveliness); DDS_RETCODE_OK or an error.
  [[nodiscard]] dds_return_t write(const T& sample) noexcept { return dds_write(handle(), &sample); }
  /// Publishes one sample; throws std::runtime_error on failure (for setup and tests, not a control loop).
  void write_or_throw(const T& sample) { check(write(sample), "dds_write"); }
  /// Disposes the sample's instance (key fields of sample).
  [[nodiscard]] dds_return_t dispose(const T& sample) noexcept { return dds_dispose(handle(), &sample); }
  /// Asserts this writer's liveliness without writing (MANUAL_* kinds).
  [[nodiscard]] dds_return_t assert_liveliness() noexcept { return dds_assert_liveliness(handle()); }

  /// Deadline misses offered by this writer (reading resets total_count_change).
  dds_offered_deadline_missed_status_t offered_deadline_missed_status() const {
    dds_offered_deadline_missed_status_t s{};
    check(dds_get_offered_deadline_missed_status(handle(), &s), "dds_get_offered_deadline_missed_status");
    return s;
  }
  /// Readers matched now and in total.
  dds_publication_matched_status_t publication_matched_status() const {
    dds_publication_matched_status_t s{};
    check(dds_get_publication_matched_status(handle(), &s), "dds_get_publication_matched_status");
    return s;
  }
  /// Times this writer failed to assert liveliness in its lease.
  dds_liveliness_lost_status_t liveliness_lost_status() const {
    dds_liveliness_lost_status_t s{};
    check(dds_get_liveliness_lost_status(handle(), &s), "dds_get_liveliness_lost_status");
    return s;
  }
  /// Readers whose requested QoS this writer could not satisfy.
  dds_offered_incompatible_qos_status_t offered_incompatible_qos_status() const {
    dds_offered_incompatible_qos_status_t s{};
    check(dds_get_offered_incompatible_qos_status(handle(), &s), "dds_get_offered_incompatible_qos_status");
    return s;
  }
  /// Polls until at least count readers match or timeout passes; true when matched.
  /// A matched writer does not imply the reader matched it yet (see dds-notes): for delivery, wait on both ends.
  bool wait_for_readers(std::uint32_t count, std::chrono::nanoseconds timeout) const {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (publication_matched_status().current_count < count) {
      if (std::chrono::steady_clock::now() >= until) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return true;
  }

 private:
  DataWriter(dds_entity_t parent, const Topic<T>& topic, const Qos& qos, const Listener* listener)
      : Entity(check(dds_create_writer(parent, topic.handle(), qos.get(), listener ? listener->get() : nullptr),
                     "dds_create_writer")) {
    if (listener) keep_alive(listener->state());
  }
};

/// Short alias.
template <class T>
using Writer = DataWriter<T>;

}  // namespace auv::dds
