#pragma once
/// Requested-deadline misses per instance of a keyed topic: a vehicle's own, where a fleet shares the
/// topic. A reader's DDS status counts every instance, so when another vehicle stops (or starts
/// later), its silence would count as this vehicle's misses and raise its deadline alarm.
#include <dds/dds.h>

#include <cstdint>
#include <memory>
#include <mutex>
#include <unordered_map>

#include "auv/dds/listener.hpp"

namespace auv::dds {

/// Counts a reader's requested-deadline misses per instance. Create the reader with listener():
/// Cyclone reports each instance's miss on its own callback with that instance's handle. A vehicle
/// learns its instance from a sample it took as its own (dds_sample_info_t::instance_handle).
class InstanceDeadlines {
 public:
  InstanceDeadlines() : state_(std::make_shared<State>()) {
    listener_.on_requested_deadline_missed([s = state_](dds_entity_t, const dds_requested_deadline_missed_status_t& st) {
      if (st.last_instance_handle == 0) return;
      const std::lock_guard<std::mutex> lock(s->mutex);
      s->misses[st.last_instance_handle] += st.total_count_change;
    });
  }
  /// The listener to create the reader with (it shares this counter's state).
  const Listener* listener() const noexcept { return &listener_; }
  /// Misses of instance so far (0 for an instance never missed, and for handle 0: none known yet).
  std::uint64_t misses(dds_instance_handle_t instance) const {
    const std::lock_guard<std::mutex> lock(state_->mutex);
    const auto it = state_->misses.find(instance);
    return it == state_->misses.end() ? 0 : it->second;
  }

  /// One vehicle's instance over time: a key's instance can be freed (its writers gone, its samples
  /// taken) and come back under a new handle, and the vehicle's count must not go back with it.
  struct Own {
    dds_instance_handle_t handle = 0;  ///< the current one (0: none taken yet)
    std::uint64_t earlier = 0;         ///< misses of the vehicle's earlier handles
  };
  /// A sample of the vehicle was taken with this instance handle.
  void note(Own& own, dds_instance_handle_t instance) const {
    if (instance == own.handle) return;
    if (own.handle != 0) own.earlier += misses(own.handle);
    own.handle = instance;
  }
  /// The vehicle's misses so far, over all its handles.
  std::uint64_t misses(const Own& own) const { return own.earlier + misses(own.handle); }

 private:
  struct State {
    mutable std::mutex mutex;
    std::unordered_map<dds_instance_handle_t, std::uint64_t> misses;
  };
  std::shared_ptr<State> state_;
  Listener listener_;
};

}  // namespace auv::dds
