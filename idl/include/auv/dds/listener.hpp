#pragma once
/// Listener wrapper: std::function callbacks behind noexcept C trampolines (ISO C++: *Listener classes).
#include <dds/dds.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>

namespace auv::dds {

/// Callbacks for a reader, writer or participant. Configure every callback before passing the
/// listener to an entity constructor; the entity keeps the callback state alive as long as it lives.
/// Callbacks run on Cyclone's threads: keep them short. An exception thrown by a callback is
/// swallowed (it must never unwind into C) and counted in callback_errors().
class Listener {
 public:
  using ReaderFn = std::function<void(dds_entity_t reader)>;
  using DeadlineMissedFn = std::function<void(dds_entity_t reader, const dds_requested_deadline_missed_status_t&)>;
  using LivelinessChangedFn = std::function<void(dds_entity_t reader, const dds_liveliness_changed_status_t&)>;
  using IncompatibleQosFn = std::function<void(dds_entity_t reader, const dds_requested_incompatible_qos_status_t&)>;
  using SubscriptionMatchedFn = std::function<void(dds_entity_t reader, const dds_subscription_matched_status_t&)>;
  using OfferedDeadlineMissedFn = std::function<void(dds_entity_t writer, const dds_offered_deadline_missed_status_t&)>;
  using LivelinessLostFn = std::function<void(dds_entity_t writer, const dds_liveliness_lost_status_t&)>;
  using PublicationMatchedFn = std::function<void(dds_entity_t writer, const dds_publication_matched_status_t&)>;

  /// A listener with no callback set (every status inherits from the parent entity).
  Listener();
  Listener(const Listener&) = delete;
  Listener& operator=(const Listener&) = delete;
  /// Moves the listener; the source becomes unusable.
  Listener(Listener&&) noexcept;
  /// Moves the listener.
  Listener& operator=(Listener&&) noexcept;
  ~Listener();

  /// Reader: new data is available.
  Listener& on_data_available(ReaderFn fn);
  /// Reader: a deadline passed without a sample for an instance.
  Listener& on_requested_deadline_missed(DeadlineMissedFn fn);
  /// Reader: a matched writer became alive or not alive.
  Listener& on_liveliness_changed(LivelinessChangedFn fn);
  /// Reader: a writer offered QoS that cannot satisfy the reader's request.
  Listener& on_requested_incompatible_qos(IncompatibleQosFn fn);
  /// Reader: a writer matched or unmatched.
  Listener& on_subscription_matched(SubscriptionMatchedFn fn);
  /// Writer: it failed to write an instance within its deadline.
  Listener& on_offered_deadline_missed(OfferedDeadlineMissedFn fn);
  /// Writer: it failed to assert liveliness within its lease.
  Listener& on_liveliness_lost(LivelinessLostFn fn);
  /// Writer: a reader matched or unmatched.
  Listener& on_publication_matched(PublicationMatchedFn fn);

  /// The C listener for dds_create_* (copied by Cyclone at creation).
  const dds_listener_t* get() const noexcept { return listener_; }
  /// The callback state the entity must keep alive.
  std::shared_ptr<const void> state() const noexcept;
  /// Exceptions thrown (and swallowed) by callbacks so far.
  std::uint64_t callback_errors() const noexcept;

  struct Callbacks;  ///< implementation detail (defined in listener.cpp)

 private:
  std::shared_ptr<Callbacks> callbacks_;
  dds_listener_t* listener_ = nullptr;
};

}  // namespace auv::dds
