#pragma once
/// A copyable QoS builder that owns its dds_qos_t* (ISO C++: dds::core::policy composed with <<).
#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

namespace auv::dds {

/// QoS policies for a participant, topic, reader or writer; unset policies keep Cyclone's defaults.
class Qos {
 public:
  /// Empty QoS (every policy at its default).
  Qos();
  /// Deep copy (dds_copy_qos).
  Qos(const Qos& other);
  /// Deep copy.
  Qos& operator=(const Qos& other);
  /// Steals the policy set; the source becomes empty (its get() is nullptr = defaults).
  Qos(Qos&& other) noexcept;
  /// Steals the policy set.
  Qos& operator=(Qos&& other) noexcept;
  ~Qos();

  /// RELIABLE; a writer blocks at most max_blocking when its resource limits are full.
  Qos& reliable(std::chrono::nanoseconds max_blocking = std::chrono::milliseconds(100));
  /// BEST_EFFORT.
  Qos& best_effort();
  /// VOLATILE durability: late joiners get nothing.
  Qos& durability_volatile();
  /// TRANSIENT_LOCAL durability: the writer keeps its history for late joiners.
  Qos& transient_local();
  /// KEEP_LAST depth (per instance).
  Qos& keep_last(std::int32_t depth);
  /// KEEP_ALL (bounded by resource limits).
  Qos& keep_all();
  /// DEADLINE period (per instance).
  Qos& deadline(std::chrono::nanoseconds period);
  /// LIVELINESS kind (DDS_LIVELINESS_AUTOMATIC / _MANUAL_BY_PARTICIPANT / _MANUAL_BY_TOPIC) and lease.
  Qos& liveliness(dds_liveliness_kind_t kind, std::chrono::nanoseconds lease);
  /// LIFESPAN: samples older than this are dropped.
  Qos& lifespan(std::chrono::nanoseconds duration);
  /// WRITER_DATA_LIFECYCLE: whether deleting the writer disposes its instances (DDS default: true).
  Qos& autodispose(bool dispose_on_delete);
  /// RESOURCE_LIMITS (DDS_LENGTH_UNLIMITED = -1 for no limit).
  Qos& resource_limits(std::int32_t max_samples, std::int32_t max_instances, std::int32_t max_samples_per_instance);

  /// PARTITION (publisher, subscriber): the named partitions; empty = the default partition "".
  Qos& partitions(const std::vector<std::string>& names);

  /// USER_DATA: marks the entity as an observer (auv-tap, auv-live): see matched_peers().
  Qos& observer();

  /// The policy set for dds_create_* (nullptr after a move = defaults).
  const dds_qos_t* get() const noexcept { return qos_; }

 private:
  dds_qos_t* qos_ = nullptr;
};

}  // namespace auv::dds
