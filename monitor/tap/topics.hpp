#pragma once
/// The six topics of the stack as auv-tap sees them: names, short names, types and QoS.
#include <array>
#include <optional>
#include <string>

#include "auv/dds/dds.hpp"

namespace auv::tap {

/// One of the stack's topics.
enum class TopicId { kVehicleState, kThrusterCommand, kThrusterStatus, kFaultCommand, kControllerStatus, kHealthStatus };

/// Names of one topic.
struct TopicInfo {
  TopicId id;              ///< which
  const char* name;        ///< DDS topic name (qos_profiles.hpp), e.g. "auv_VehicleState"
  const char* short_name;  ///< what auv-tap also accepts, e.g. "state"
  const char* type_name;   ///< IDL type, e.g. "auv_msgs::VehicleState"
};

/// Every topic, in the order auv-tap lists them.
const std::array<TopicInfo, 6>& topics();

/// The topic a full or short name (case-sensitive) names, if any.
std::optional<TopicId> find_topic(const std::string& name);

/// The entry of id.
const TopicInfo& info(TopicId id);

/// "auv_VehicleState (state), auv_ThrusterCommand (command), …" for error messages.
std::string topic_names();

/// The policies a reader of the topic must match (qos_profiles.hpp): reliability and durability. The
/// deadline and leases come from the stack's configuration; `list` reads the writers' own from discovery.
dds::Qos writer_profile(TopicId id);

/// A reader QoS that matches any writer of the profile: the profile's reliability and durability, no deadline and
/// no liveliness (requested = infinite, which every offer satisfies), and a deep keep-last history so a slow
/// terminal drops old samples instead of ever holding a writer back.
dds::Qos tap_reader_qos(const dds::Qos& profile);

/// "reliable, transient-local, keep-last 1, deadline 30 ms, liveliness manual-by-participant 200 ms".
std::string describe_qos(const dds::Qos& qos);
/// See above (a QoS from discovery, e.g. dds_builtintopic_endpoint_t::qos).
std::string describe_qos(const dds_qos_t* qos);

/// Calls fn(TypeTag<auv_msgs_X>{}) with the IDL type of id; returns what fn returns.
template <class T>
struct TypeTag {
  using type = T;  ///< the generated IDL struct
};

/// See TypeTag.
template <class F>
decltype(auto) visit_type(TopicId id, F&& fn) {
  switch (id) {
    case TopicId::kVehicleState: return fn(TypeTag<auv_msgs_VehicleState>{});
    case TopicId::kThrusterCommand: return fn(TypeTag<auv_msgs_ThrusterCommand>{});
    case TopicId::kThrusterStatus: return fn(TypeTag<auv_msgs_ThrusterStatus>{});
    case TopicId::kFaultCommand: return fn(TypeTag<auv_msgs_FaultCommand>{});
    case TopicId::kControllerStatus: return fn(TypeTag<auv_msgs_ControllerStatus>{});
    case TopicId::kHealthStatus: break;
  }
  return fn(TypeTag<auv_msgs_HealthStatus>{});
}

}  // namespace auv::tap
