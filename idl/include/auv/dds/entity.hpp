#pragma once
/// Error checking and the move-only entity handle every auv::dds class derives from.
#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <memory>

namespace auv::dds {

/// Returns rc, or throws std::runtime_error("<what>: <dds_strretcode(rc)>") when rc < 0.
dds_return_t check(dds_return_t rc, const char* what);

/// Converts a std::chrono duration to a DDS duration; nanoseconds::max() (or more) means DDS_INFINITY.
dds_duration_t to_duration(std::chrono::nanoseconds d) noexcept;

/// Owns one dds_entity_t: dds_delete on destruction (deleting a child whose parent is gone is harmless).
/// Mirrors dds::core::Entity of the ISO C++ API; move-only because a DDS entity has one owner.
class Entity {
 public:
  /// An empty handle.
  Entity() noexcept = default;
  /// Takes ownership of h (must be > 0).
  explicit Entity(dds_entity_t h) noexcept : handle_(h) {}
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  /// Moves ownership; the source becomes empty.
  Entity(Entity&& other) noexcept;
  /// Deletes the current entity, then takes ownership of other's.
  Entity& operator=(Entity&& other) noexcept;
  /// dds_delete (and with it all children).
  virtual ~Entity();

  /// The raw handle for dds_* calls (0 when empty).
  dds_entity_t handle() const noexcept { return handle_; }
  /// True when the handle owns an entity.
  explicit operator bool() const noexcept { return handle_ > 0; }
  /// Deletes the entity now (idempotent).
  void close() noexcept;
  /// Enables the statuses (DDS_*_STATUS bits) that trigger this entity when attached to a WaitSet.
  void set_status_mask(std::uint32_t mask);
  /// The status bits that changed since they were last read (dds_get_status_changes).
  std::uint32_t status_changes() const;

 protected:
  /// Keeps listener callback state alive until after dds_delete returns.
  void keep_alive(std::shared_ptr<const void> p) { keepalive_ = std::move(p); }

 private:
  dds_entity_t handle_ = 0;
  std::shared_ptr<const void> keepalive_;  // released after dds_delete: no callback can outlive it
};

/// The USER_DATA of an observer's readers and writers (Qos::observer()).
inline constexpr const char* kObserverUserData = "auv:observer";

/// The readers matched by writer (or writers matched by reader) that are not observers: a process
/// waiting for its peers counts only these, so a viewer that is already up (auv-live, auv-tap) never
/// stands in for a missing monitor, controller or fault service. Throws std::runtime_error.
std::uint32_t matched_peers(const Entity& endpoint, bool endpoint_is_writer);

}  // namespace auv::dds
