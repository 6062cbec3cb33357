#pragma once
/// Typed readers (ISO C++: dds::sub::DataReader<T>), reading by loan.
#include <array>
#include <limits>
#include <chrono>
#include <optional>
#include <thread>
#include <type_traits>
#include <vector>

#include "auv/dds/pubsub.hpp"
#include "auv/dds/topic.hpp"

namespace auv::dds {

/// Receives samples of T. T must be trivially copyable (bounded strings and arrays only) so a
/// copy taken out of a loan never points into Cyclone's memory after dds_return_loan.
template <class T>
class DataReader : public Entity {
  static_assert(std::is_trivially_copyable_v<T>, "DataReader<T> copies samples out of loans: T must be bounded");

 public:
  /// Samples taken per loan in take_each (the loop repeats until the reader is empty).
  static constexpr std::size_t kBatch = 64;
  /// Most samples read_each/read_all return in one call.
  static constexpr std::size_t kReadMax = 256;

  /// Creates the reader with qos (see qos_profiles.hpp) in the default partition; throws std::runtime_error on failure.
  DataReader(const DomainParticipant& participant, const Topic<T>& topic, const Qos& qos,
             const Listener* listener = nullptr)
      : DataReader(participant.handle(), topic, qos, listener) {}
  /// Creates the reader in subscriber's partitions.
  DataReader(const Subscriber& subscriber, const Topic<T>& topic, const Qos& qos, const Listener* listener = nullptr)
      : DataReader(subscriber.handle(), topic, qos, listener) {}

  /// Takes every available sample by loan and calls fn(const T&, const dds_sample_info_t&) for each
  /// valid one (invalid_data samples, e.g. disposals, are skipped). The loan is always returned, even
  /// when fn throws. Returns the number of valid samples; allocation-free. Throws on a DDS error.
  template <class F>
  std::size_t take_each(F&& fn) {
    return take_each(std::forward<F>(fn), std::numeric_limits<std::size_t>::max(), nullptr);
  }
  /// take_each, stopping once at least max samples were taken (whole batches of kBatch); *more (when given)
  /// says whether the reader may hold more.
  template <class F>
  std::size_t take_each(F&& fn, std::size_t max, bool* more) {
    std::size_t valid = 0, taken = 0;
    for (;;) {
      std::array<void*, kBatch> buf{};
      std::array<dds_sample_info_t, kBatch> info{};
      const dds_return_t n = check(dds_take(handle(), buf.data(), info.data(), kBatch, kBatch), "dds_take");
      valid += visit_loan(buf.data(), info.data(), n, fn);
      taken += static_cast<std::size_t>(n);
      const bool full = static_cast<std::size_t>(n) == kBatch;
      if (!full || taken >= max) {
        if (more) *more = full;
        return valid;
      }
    }
  }
  /// Like take_each but leaves the samples in the reader (at most kReadMax, already read ones included).
  template <class F>
  std::size_t read_each(F&& fn) {
    std::vector<void*> buf(kReadMax, nullptr);
    std::vector<dds_sample_info_t> info(kReadMax);
    const dds_return_t n = check(dds_read(handle(), buf.data(), info.data(), kReadMax, kReadMax), "dds_read");
    return visit_loan(buf.data(), info.data(), n, fn);
  }
  /// Takes everything and returns the last valid sample, if any (the freshest for KEEP_LAST 1 with one key).
  std::optional<T> take_latest() {
    std::optional<T> latest;
    take_each([&](const T& s, const dds_sample_info_t&) { latest = s; });
    return latest;
  }
  /// Takes every valid sample.
  std::vector<T> take_all() {
    std::vector<T> out;
    take_each([&](const T& s, const dds_sample_info_t&) { out.push_back(s); });
    return out;
  }
  /// Reads (without removing) every valid sample held, up to kReadMax.
  std::vector<T> read_all() {
    std::vector<T> out;
    read_each([&](const T& s, const dds_sample_info_t&) { out.push_back(s); });
    return out;
  }

  /// Deadline misses seen by this reader (reading resets total_count_change).
  dds_requested_deadline_missed_status_t requested_deadline_missed_status() const {
    dds_requested_deadline_missed_status_t s{};
    check(dds_get_requested_deadline_missed_status(handle(), &s), "dds_get_requested_deadline_missed_status");
    return s;
  }
  /// Matched writers alive / not alive now, and the changes since the last call.
  dds_liveliness_changed_status_t liveliness_changed_status() const {
    dds_liveliness_changed_status_t s{};
    check(dds_get_liveliness_changed_status(handle(), &s), "dds_get_liveliness_changed_status");
    return s;
  }
  /// Writers that offered QoS incompatible with this reader's request (and the last policy at fault).
  dds_requested_incompatible_qos_status_t requested_incompatible_qos_status() const {
    dds_requested_incompatible_qos_status_t s{};
    check(dds_get_requested_incompatible_qos_status(handle(), &s), "dds_get_requested_incompatible_qos_status");
    return s;
  }
  /// Writers matched now and in total.
  dds_subscription_matched_status_t subscription_matched_status() const {
    dds_subscription_matched_status_t s{};
    check(dds_get_subscription_matched_status(handle(), &s), "dds_get_subscription_matched_status");
    return s;
  }
  /// Samples lost (never received) so far.
  dds_sample_lost_status_t sample_lost_status() const {
    dds_sample_lost_status_t s{};
    check(dds_get_sample_lost_status(handle(), &s), "dds_get_sample_lost_status");
    return s;
  }
  /// Polls until at least count writers match or timeout passes; true when matched.
  bool wait_for_writers(std::uint32_t count, std::chrono::nanoseconds timeout) const {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (subscription_matched_status().current_count < count) {
      if (std::chrono::steady_clock::now() >= until) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return true;
  }

 private:
  DataReader(dds_entity_t parent, const Topic<T>& topic, const Qos& qos, const Listener* listener)
      : Entity(check(dds_create_reader(parent, topic.handle(), qos.get(), listener ? listener->get() : nullptr),
                     "dds_create_reader")) {
    if (listener) keep_alive(listener->state());
  }

  // Calls fn on the valid samples of a loan of n, returning the loan whatever happens.
  template <class F>
  std::size_t visit_loan(void** buf, const dds_sample_info_t* info, dds_return_t n, F& fn) {
    if (n <= 0) return 0;
    struct LoanGuard {
      dds_entity_t reader;
      void** buf;
      int32_t n;
      ~LoanGuard() { (void)dds_return_loan(reader, buf, n); }  // cannot usefully fail: a bad handle was caught by take
    } guard{handle(), buf, n};
    std::size_t valid = 0;
    for (int32_t i = 0; i < n; ++i) {
      if (!info[i].valid_data) continue;
      fn(*static_cast<const T*>(buf[i]), info[i]);
      ++valid;
    }
    return valid;
  }
};

/// Short alias.
template <class T>
using Reader = DataReader<T>;

}  // namespace auv::dds
