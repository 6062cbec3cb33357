#include "topics.hpp"

#include <spdlog/fmt/fmt.h>

namespace auv::tap {
namespace {

// A tap that falls this many samples behind (seconds at 100 Hz) starts dropping the oldest.
constexpr std::int32_t kTapDepth = 1024;

std::string format_duration(dds_duration_t d) {
  if (d == DDS_INFINITY) return "infinite";
  if (d % DDS_NSECS_IN_SEC == 0) return fmt::format("{} s", d / DDS_NSECS_IN_SEC);
  if (d % DDS_NSECS_IN_MSEC == 0) return fmt::format("{} ms", d / DDS_NSECS_IN_MSEC);
  return fmt::format("{} us", d / DDS_NSECS_IN_USEC);
}

}  // namespace

const std::array<TopicInfo, 6>& topics() {
  static const std::array<TopicInfo, 6> kTopics{{
      {TopicId::kVehicleState, dds::kVehicleStateTopic, "state", "auv_msgs::VehicleState"},
      {TopicId::kThrusterCommand, dds::kThrusterCommandTopic, "command", "auv_msgs::ThrusterCommand"},
      {TopicId::kThrusterStatus, dds::kThrusterStatusTopic, "thruster_status", "auv_msgs::ThrusterStatus"},
      {TopicId::kFaultCommand, dds::kFaultCommandTopic, "fault", "auv_msgs::FaultCommand"},
      {TopicId::kControllerStatus, dds::kControllerStatusTopic, "controller_status", "auv_msgs::ControllerStatus"},
      {TopicId::kHealthStatus, dds::kHealthStatusTopic, "health", "auv_msgs::HealthStatus"},
  }};
  return kTopics;
}

std::optional<TopicId> find_topic(const std::string& name) {
  for (const auto& t : topics())
    if (name == t.name || name == t.short_name) return t.id;
  return std::nullopt;
}

const TopicInfo& info(TopicId id) {
  for (const auto& t : topics())
    if (t.id == id) return t;
  return topics().front();  // unreachable: every enumerator is in the table
}

std::string topic_names() {
  std::string s;
  for (const auto& t : topics()) s += fmt::format("{}{} ({})", s.empty() ? "" : ", ", t.name, t.short_name);
  return s;
}

dds::Qos writer_profile(TopicId id) {
  switch (id) {
    // Best-effort in a realtime stack with stack.control_qos sensor_data; a best-effort reader matches both kinds.
    case TopicId::kVehicleState:
    case TopicId::kThrusterCommand: return dds::periodic_qos(true);
    case TopicId::kThrusterStatus:
    case TopicId::kControllerStatus: return dds::periodic_qos();
    case TopicId::kFaultCommand: return dds::fault_command_qos();
    case TopicId::kHealthStatus: break;
  }
  return dds::health_status_qos();
}

dds::Qos tap_reader_qos(const dds::Qos& profile) {
  dds_reliability_kind_t reliability = DDS_RELIABILITY_RELIABLE;
  dds_duration_t max_blocking = 0;
  dds_durability_kind_t durability = DDS_DURABILITY_VOLATILE;
  // An unset policy in the profile means Cyclone's default (writers: reliable, volatile), so the fallbacks above hold.
  (void)dds_qget_reliability(profile.get(), &reliability, &max_blocking);
  (void)dds_qget_durability(profile.get(), &durability);
  dds::Qos q;
  if (reliability == DDS_RELIABILITY_RELIABLE) q.reliable();
  else q.best_effort();
  // Requesting more durability than offered would not match; requesting less loses the late-joiner samples.
  if (durability == DDS_DURABILITY_VOLATILE) q.durability_volatile();
  else q.transient_local();
  q.keep_last(kTapDepth);
  q.observer();  // never counted as a peer by a process waiting for its monitor or controller
  return q;
}

std::string describe_qos(const dds::Qos& qos) { return describe_qos(qos.get()); }

std::string describe_qos(const dds_qos_t* q) {
  std::string s;
  dds_reliability_kind_t rel{};
  dds_duration_t blocking = 0;
  s += dds_qget_reliability(q, &rel, &blocking) && rel == DDS_RELIABILITY_BEST_EFFORT ? "best-effort" : "reliable";
  dds_durability_kind_t dur{};
  if (dds_qget_durability(q, &dur)) {
    switch (dur) {
      case DDS_DURABILITY_VOLATILE: s += ", volatile"; break;
      case DDS_DURABILITY_TRANSIENT_LOCAL: s += ", transient-local"; break;
      case DDS_DURABILITY_TRANSIENT: s += ", transient"; break;
      case DDS_DURABILITY_PERSISTENT: s += ", persistent"; break;
    }
  } else {
    s += ", volatile";
  }
  dds_history_kind_t hist{};
  int32_t depth = 0;
  if (dds_qget_history(q, &hist, &depth))
    s += hist == DDS_HISTORY_KEEP_ALL ? std::string(", keep-all") : fmt::format(", keep-last {}", depth);
  dds_duration_t deadline = DDS_INFINITY;
  if (dds_qget_deadline(q, &deadline) && deadline != DDS_INFINITY) s += ", deadline " + format_duration(deadline);
  dds_liveliness_kind_t live{};
  dds_duration_t lease = DDS_INFINITY;
  if (dds_qget_liveliness(q, &live, &lease) && lease != DDS_INFINITY) {
    const char* kind = live == DDS_LIVELINESS_AUTOMATIC               ? "automatic"
                       : live == DDS_LIVELINESS_MANUAL_BY_PARTICIPANT ? "manual-by-participant"
                                                                      : "manual-by-topic";
    s += fmt::format(", liveliness {} {}", kind, format_duration(lease));
  }
  return s;
}

}  // namespace auv::tap
