#include "auv/dds/listener.hpp"

#include <stdexcept>
#include <utility>

namespace auv::dds {

struct Listener::Callbacks {
  ReaderFn data_available;
  DeadlineMissedFn requested_deadline_missed;
  LivelinessChangedFn liveliness_changed;
  IncompatibleQosFn requested_incompatible_qos;
  SubscriptionMatchedFn subscription_matched;
  OfferedDeadlineMissedFn offered_deadline_missed;
  LivelinessLostFn liveliness_lost;
  PublicationMatchedFn publication_matched;
  std::atomic<std::uint64_t> errors{0};
};

namespace {

using Cb = Listener::Callbacks;

// Calls fn(args...) and swallows any exception: unwinding through Cyclone's C frames is undefined.
template <class Fn, class... Args>
void invoke(void* arg, Fn Cb::*member, Args&&... args) noexcept {
  auto* cb = static_cast<Cb*>(arg);
  try {
    if (cb && cb->*member) (cb->*member)(std::forward<Args>(args)...);
  } catch (...) {
    if (cb) cb->errors.fetch_add(1, std::memory_order_relaxed);
  }
}

// Plain C++ functions (internal linkage) are passed where Cyclone expects C callbacks; gcc/clang accept it.
void on_data_available_c(dds_entity_t e, void* arg) noexcept { invoke(arg, &Cb::data_available, e); }
void on_requested_deadline_missed_c(dds_entity_t e, const dds_requested_deadline_missed_status_t s,
                                    void* arg) noexcept {
  invoke(arg, &Cb::requested_deadline_missed, e, s);
}
void on_liveliness_changed_c(dds_entity_t e, const dds_liveliness_changed_status_t s, void* arg) noexcept {
  invoke(arg, &Cb::liveliness_changed, e, s);
}
void on_requested_incompatible_qos_c(dds_entity_t e, const dds_requested_incompatible_qos_status_t s,
                                     void* arg) noexcept {
  invoke(arg, &Cb::requested_incompatible_qos, e, s);
}
void on_subscription_matched_c(dds_entity_t e, const dds_subscription_matched_status_t s, void* arg) noexcept {
  invoke(arg, &Cb::subscription_matched, e, s);
}
void on_offered_deadline_missed_c(dds_entity_t e, const dds_offered_deadline_missed_status_t s, void* arg) noexcept {
  invoke(arg, &Cb::offered_deadline_missed, e, s);
}
void on_liveliness_lost_c(dds_entity_t e, const dds_liveliness_lost_status_t s, void* arg) noexcept {
  invoke(arg, &Cb::liveliness_lost, e, s);
}
void on_publication_matched_c(dds_entity_t e, const dds_publication_matched_status_t s, void* arg) noexcept {
  invoke(arg, &Cb::publication_matched, e, s);
}

}  // namespace

Listener::Listener() : callbacks_(std::make_shared<Callbacks>()) {
  listener_ = dds_create_listener(callbacks_.get());
  if (!listener_) throw std::runtime_error("dds_create_listener: out of memory");
}

Listener::Listener(Listener&& other) noexcept
    : callbacks_(std::move(other.callbacks_)), listener_(std::exchange(other.listener_, nullptr)) {}

Listener& Listener::operator=(Listener&& other) noexcept {
  if (this != &other) {
    if (listener_) dds_delete_listener(listener_);
    callbacks_ = std::move(other.callbacks_);
    listener_ = std::exchange(other.listener_, nullptr);
  }
  return *this;
}

Listener::~Listener() {
  if (listener_) dds_delete_listener(listener_);
}

Listener& Listener::on_data_available(ReaderFn fn) {
  callbacks_->data_available = std::move(fn);
  dds_lset_data_available(listener_, on_data_available_c);
  return *this;
}
Listener& Listener::on_requested_deadline_missed(DeadlineMissedFn fn) {
  callbacks_->requested_deadline_missed = std::move(fn);
  dds_lset_requested_deadline_missed(listener_, on_requested_deadline_missed_c);
  return *this;
}
Listener& Listener::on_liveliness_changed(LivelinessChangedFn fn) {
  callbacks_->liveliness_changed = std::move(fn);
  dds_lset_liveliness_changed(listener_, on_liveliness_changed_c);
  return *this;
}
Listener& Listener::on_requested_incompatible_qos(IncompatibleQosFn fn) {
  callbacks_->requested_incompatible_qos = std::move(fn);
  dds_lset_requested_incompatible_qos(listener_, on_requested_incompatible_qos_c);
  return *this;
}
Listener& Listener::on_subscription_matched(SubscriptionMatchedFn fn) {
  callbacks_->subscription_matched = std::move(fn);
  dds_lset_subscription_matched(listener_, on_subscription_matched_c);
  return *this;
}
Listener& Listener::on_offered_deadline_missed(OfferedDeadlineMissedFn fn) {
  callbacks_->offered_deadline_missed = std::move(fn);
  dds_lset_offered_deadline_missed(listener_, on_offered_deadline_missed_c);
  return *this;
}
Listener& Listener::on_liveliness_lost(LivelinessLostFn fn) {
  callbacks_->liveliness_lost = std::move(fn);
  dds_lset_liveliness_lost(listener_, on_liveliness_lost_c);
  return *this;
}
Listener& Listener::on_publication_matched(PublicationMatchedFn fn) {
  callbacks_->publication_matched = std::move(fn);
  dds_lset_publication_matched(listener_, on_publication_matched_c);
  return *this;
}

std::shared_ptr<const void> Listener::state() const noexcept { return callbacks_; }

std::uint64_t Listener::callback_errors() const noexcept {
  return callbacks_ ? callbacks_->errors.load(std::memory_order_relaxed) : 0;
}

}  // namespace auv::dds
