#include "auv/dds/entity.hpp"

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>

#include <stdexcept>
#include <string>
#include <utility>

#include "auv/dds/participant.hpp"
#include "auv/dds/pubsub.hpp"
#include "auv/dds/qos.hpp"
#include "auv/dds/waitset.hpp"

namespace auv::dds {

dds_return_t check(dds_return_t rc, const char* what) {
  if (rc < 0) throw std::runtime_error(std::string(what) + ": " + dds_strretcode(rc));
  return rc;
}

dds_duration_t to_duration(std::chrono::nanoseconds d) noexcept {
  if (d.count() >= DDS_INFINITY || d == std::chrono::nanoseconds::max()) return DDS_INFINITY;
  return static_cast<dds_duration_t>(d.count());
}

// ---- Entity -----------------------------------------------------------------------------------

Entity::Entity(Entity&& other) noexcept
    : handle_(std::exchange(other.handle_, 0)), keepalive_(std::move(other.keepalive_)) {}

Entity& Entity::operator=(Entity&& other) noexcept {
  if (this != &other) {
    close();
    handle_ = std::exchange(other.handle_, 0);
    keepalive_ = std::move(other.keepalive_);
  }
  return *this;
}

Entity::~Entity() { close(); }

void Entity::close() noexcept {
  if (handle_ > 0) {
    // Fails harmlessly (ALREADY_DELETED) when the parent was deleted first.
    (void)dds_delete(handle_);
    handle_ = 0;
  }
  keepalive_.reset();  // only now can no callback run any more
}

void Entity::set_status_mask(std::uint32_t mask) { check(dds_set_status_mask(handle_, mask), "dds_set_status_mask"); }

std::uint32_t Entity::status_changes() const {
  std::uint32_t s = 0;
  check(dds_get_status_changes(handle_, &s), "dds_get_status_changes");
  return s;
}

// ---- Qos --------------------------------------------------------------------------------------

Qos::Qos() : qos_(dds_create_qos()) {
  if (!qos_) throw std::runtime_error("dds_create_qos: out of memory");
}

Qos::Qos(const Qos& other) : qos_(dds_create_qos()) {
  if (!qos_) throw std::runtime_error("dds_create_qos: out of memory");
  if (other.qos_) check(dds_copy_qos(qos_, other.qos_), "dds_copy_qos");
}

Qos& Qos::operator=(const Qos& other) {
  if (this != &other) {
    Qos copy(other);
    std::swap(qos_, copy.qos_);
  }
  return *this;
}

Qos::Qos(Qos&& other) noexcept : qos_(std::exchange(other.qos_, nullptr)) {}

Qos& Qos::operator=(Qos&& other) noexcept {
  if (this != &other) {
    if (qos_) dds_delete_qos(qos_);
    qos_ = std::exchange(other.qos_, nullptr);
  }
  return *this;
}

Qos::~Qos() {
  if (qos_) dds_delete_qos(qos_);
}

namespace {
// A moved-from Qos has no policy set; give it one again so builder calls stay valid.
dds_qos_t* ensure(dds_qos_t*& q) {
  if (!q) {
    q = dds_create_qos();
    if (!q) throw std::runtime_error("dds_create_qos: out of memory");
  }
  return q;
}
}  // namespace

Qos& Qos::reliable(std::chrono::nanoseconds max_blocking) {
  dds_qset_reliability(ensure(qos_), DDS_RELIABILITY_RELIABLE, to_duration(max_blocking));
  return *this;
}
Qos& Qos::best_effort() {
  dds_qset_reliability(ensure(qos_), DDS_RELIABILITY_BEST_EFFORT, 0);
  return *this;
}
Qos& Qos::durability_volatile() {
  dds_qset_durability(ensure(qos_), DDS_DURABILITY_VOLATILE);
  return *this;
}
Qos& Qos::transient_local() {
  dds_qset_durability(ensure(qos_), DDS_DURABILITY_TRANSIENT_LOCAL);
  return *this;
}
Qos& Qos::keep_last(std::int32_t depth) {
  if (depth < 1) throw std::runtime_error("Qos::keep_last: depth must be >= 1");
  dds_qset_history(ensure(qos_), DDS_HISTORY_KEEP_LAST, depth);
  return *this;
}
Qos& Qos::keep_all() {
  dds_qset_history(ensure(qos_), DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
  return *this;
}
Qos& Qos::deadline(std::chrono::nanoseconds period) {
  dds_qset_deadline(ensure(qos_), to_duration(period));
  return *this;
}
Qos& Qos::liveliness(dds_liveliness_kind_t kind, std::chrono::nanoseconds lease) {
  dds_qset_liveliness(ensure(qos_), kind, to_duration(lease));
  return *this;
}
Qos& Qos::lifespan(std::chrono::nanoseconds duration) {
  dds_qset_lifespan(ensure(qos_), to_duration(duration));
  return *this;
}
Qos& Qos::autodispose(bool dispose_on_delete) {
  dds_qset_writer_data_lifecycle(ensure(qos_), dispose_on_delete);
  return *this;
}
Qos& Qos::resource_limits(std::int32_t max_samples, std::int32_t max_instances, std::int32_t max_samples_per_instance) {
  dds_qset_resource_limits(ensure(qos_), max_samples, max_instances, max_samples_per_instance);
  return *this;
}

Qos& Qos::partitions(const std::vector<std::string>& names) {
  std::vector<const char*> ps;
  ps.reserve(names.size());
  for (const std::string& n : names) ps.push_back(n.c_str());
  dds_qset_partition(ensure(qos_), static_cast<std::uint32_t>(ps.size()), ps.data());
  return *this;
}
Qos& Qos::observer() {
  dds_qset_userdata(ensure(qos_), kObserverUserData, std::strlen(kObserverUserData));
  return *this;
}

std::uint32_t matched_peers(const Entity& endpoint, bool endpoint_is_writer) {
  constexpr std::size_t kMax = 256;
  std::array<dds_instance_handle_t, kMax> handles{};
  const dds_return_t n = endpoint_is_writer
                             ? dds_get_matched_subscriptions(endpoint.handle(), handles.data(), handles.size())
                             : dds_get_matched_publications(endpoint.handle(), handles.data(), handles.size());
  check(n, endpoint_is_writer ? "dds_get_matched_subscriptions" : "dds_get_matched_publications");
  std::uint32_t peers = 0;
  for (std::size_t i = 0; i < std::min<std::size_t>(static_cast<std::size_t>(n), kMax); ++i) {
    dds_builtintopic_endpoint_t* ep = endpoint_is_writer
                                          ? dds_get_matched_subscription_data(endpoint.handle(), handles[i])
                                          : dds_get_matched_publication_data(endpoint.handle(), handles[i]);
    if (!ep) continue;  // unmatched meanwhile
    void* data = nullptr;
    size_t size = 0;
    const bool observer = ep->qos && dds_qget_userdata(ep->qos, &data, &size) && data &&
                          size == std::strlen(kObserverUserData) && std::memcmp(data, kObserverUserData, size) == 0;
    dds_free(data);
    dds_builtintopic_free_endpoint(ep);
    if (!observer) ++peers;
  }
  return peers;
}

// ---- Publisher, Subscriber ---------------------------------------------------------------------

Publisher::Publisher(const DomainParticipant& participant, const std::vector<std::string>& partitions)
    : Entity(check(dds_create_publisher(participant.handle(), Qos().partitions(partitions).get(), nullptr),
                   "dds_create_publisher")) {}

Subscriber::Subscriber(const DomainParticipant& participant, const std::vector<std::string>& partitions)
    : Entity(check(dds_create_subscriber(participant.handle(), Qos().partitions(partitions).get(), nullptr),
                   "dds_create_subscriber")) {}

// ---- DomainParticipant ------------------------------------------------------------------------

namespace {

// The parts of CYCLONEDDS_URI that hold a <Security> element (files by path, inline XML as
// "inline"), comma-separated; "" when the configuration is not secured.
std::string security_parts() {
  const char* uri = std::getenv("CYCLONEDDS_URI");
  std::string found;
  std::string rest = uri ? uri : "";
  while (!rest.empty()) {
    const std::size_t comma = rest.find(',');
    std::string part = rest.substr(0, comma);
    rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
    std::string text = part;
    if (part.rfind("file://", 0) == 0) {
      part.erase(0, 7);
      std::ifstream in(part);
      text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    } else {
      part = "inline";
    }
    if (text.find("<Security") != std::string::npos) found += (found.empty() ? "" : ", ") + part;
  }
  return found;
}

// dds_create_participant; under DDS Security a refusal says so (Cyclone itself answers only
// "Error", after logging its reason on stderr).
dds_entity_t create_participant(dds_domainid_t domain, const Qos* qos, const Listener* listener) {
  const dds_entity_t p = dds_create_participant(domain, qos ? qos->get() : nullptr, listener ? listener->get() : nullptr);
  if (p < 0) {
    const std::string parts = security_parts();
    if (!parts.empty())
      throw std::runtime_error("dds_create_participant: " + std::string(dds_strretcode(p)) +
                               ": the DDS Security configuration was refused (" + parts +
                               "): Cyclone's reason is in the lines it logged just before (identity certificate, "
                               "key, governance or permissions); deploy/security/check-credentials.sh on the "
                               "credentials folder (the one given to --secure) names the bad file");
  }
  return check(p, "dds_create_participant");
}

}  // namespace

DomainParticipant::DomainParticipant(dds_domainid_t domain, const Qos* qos, const Listener* listener)
    : Entity(create_participant(domain, qos, listener)) {
  if (listener) keep_alive(listener->state());
}

dds_domainid_t DomainParticipant::domain_id() const {
  dds_domainid_t id = 0;
  check(dds_get_domainid(handle(), &id), "dds_get_domainid");
  return id;
}

dds_return_t DomainParticipant::assert_liveliness() noexcept { return dds_assert_liveliness(handle()); }

// ---- Conditions and WaitSet -------------------------------------------------------------------

GuardCondition::GuardCondition(const DomainParticipant& participant)
    : Entity(check(dds_create_guardcondition(participant.handle()), "dds_create_guardcondition")) {}

void GuardCondition::set(bool triggered) { check(dds_set_guardcondition(handle(), triggered), "dds_set_guardcondition"); }

bool GuardCondition::take() {
  bool triggered = false;
  check(dds_take_guardcondition(handle(), &triggered), "dds_take_guardcondition");
  return triggered;
}

WaitSet::WaitSet(const DomainParticipant& participant)
    : Entity(check(dds_create_waitset(participant.handle()), "dds_create_waitset")) {}

void WaitSet::attach(const Entity& condition, dds_attach_t token) {
  check(dds_waitset_attach(handle(), condition.handle(), token), "dds_waitset_attach");
  ++attached_;
}

void WaitSet::attach_status(Entity& entity, std::uint32_t mask, dds_attach_t token) {
  entity.set_status_mask(mask);
  attach(entity, token);
}

void WaitSet::detach(const Entity& condition) {
  check(dds_waitset_detach(handle(), condition.handle()), "dds_waitset_detach");
  if (attached_ > 0) --attached_;
}

std::vector<dds_attach_t> WaitSet::wait(std::chrono::nanoseconds timeout) {
  std::vector<dds_attach_t> tokens(attached_ > 0 ? attached_ : 1);
  const dds_return_t n = check(wait(tokens.data(), tokens.size(), timeout), "dds_waitset_wait");
  tokens.resize(std::min(static_cast<std::size_t>(n), tokens.size()));
  return tokens;
}

dds_return_t WaitSet::wait(dds_attach_t* tokens, std::size_t capacity, std::chrono::nanoseconds timeout) noexcept {
  return dds_waitset_wait(handle(), tokens, capacity, to_duration(timeout));
}

}  // namespace auv::dds
