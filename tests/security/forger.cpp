// A forger for the security tests: joins a secured stack's domain with whatever credentials its
// CYCLONEDDS_URI names (none, an untrusted CA's, a grant without ThrusterCommand, an expired
// certificate) and publishes ThrusterCommand samples whose every thrust is VALUE, a value the stack
// never commands, at 1 kHz for SECONDS. It reports how far it got, one line on stdout:
//   forger: participant refused: WHY                              (exit 10)
//   forger: writer refused: WHY                                   (exit 11)
//   forger: wrote N commands of VALUE N, matched readers max M    (exit 0)
//   forger DOMAIN VEHICLE VALUE SECONDS
// With a fifth argument, a topic name (auv_HealthStatus …), it only asks for a writer on that topic
// (the grant's publish side, checked locally) and says which:
//   forger: writer created on TOPIC                               (exit 0)
//   forger: writer refused: WHY                                   (exit 11)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <optional>
#include <thread>

#include <cstring>

#include "auv/dds/dds.hpp"

namespace {

namespace dds = auv::dds;

/// Asks for a writer of Msg's topic when it is `name`: 0 created, 11 refused, -1 not this topic.
template <class Msg>
int try_writer(const dds::DomainParticipant& participant, const char* name) {
  if (std::strcmp(name, dds::MsgDesc<Msg>::kTopic) != 0) return -1;
  try {
    dds::Topic<Msg> topic(participant, dds::MsgDesc<Msg>::kTopic);
    dds::DataWriter<Msg> writer(participant, topic, dds::Qos{});
    std::printf("forger: writer created on %s\n", name);
    return 0;
  } catch (const std::exception& e) {
    std::printf("forger: writer refused: %s\n", e.what());
    return 11;
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5 && argc != 6) {
    std::fprintf(stderr, "usage: forger DOMAIN VEHICLE VALUE SECONDS [TOPIC]\n");
    return 2;
  }
  const int domain = std::atoi(argv[1]);
  const int vehicle = std::atoi(argv[2]);
  const double value = std::atof(argv[3]);
  const double seconds = std::atof(argv[4]);
  std::optional<dds::DomainParticipant> participant;
  try {
    participant.emplace(static_cast<dds_domainid_t>(domain));
  } catch (const std::exception& e) {
    std::printf("forger: participant refused: %s\n", e.what());
    return 10;
  }
  if (argc == 6) {
    for (int r : {try_writer<auv_msgs_VehicleState>(*participant, argv[5]),
                  try_writer<auv_msgs_ThrusterCommand>(*participant, argv[5]),
                  try_writer<auv_msgs_ThrusterStatus>(*participant, argv[5]),
                  try_writer<auv_msgs_FaultCommand>(*participant, argv[5]),
                  try_writer<auv_msgs_ControllerStatus>(*participant, argv[5]),
                  try_writer<auv_msgs_HealthStatus>(*participant, argv[5]),
                  try_writer<auv_msgs_BridgeRequest>(*participant, argv[5])})
      if (r >= 0) return r;
    std::fprintf(stderr, "forger: unknown topic '%s'\n", argv[5]);
    return 2;
  }
  std::optional<dds::Topic<auv_msgs_ThrusterCommand>> topic;
  std::optional<dds::DataWriter<auv_msgs_ThrusterCommand>> writer;
  try {
    topic.emplace(*participant, dds::kThrusterCommandTopic);
    // The stack's own profile (default 100 Hz, 5 periods, 200 ms lease): reliable, so it matches a
    // best-effort or a reliable plant reader.
    const dds::StackProfiles qos(100.0, 5.0, 0.2);
    writer.emplace(*participant, *topic, qos.command);
  } catch (const std::exception& e) {
    std::printf("forger: writer refused: %s\n", e.what());
    return 11;
  }
  const auto start = std::chrono::steady_clock::now();
  const auto end = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                               std::chrono::duration<double>(seconds));
  long written = 0;
  std::uint32_t matched_max = 0;
  for (auto next = start; next < end; next += std::chrono::milliseconds(1)) {
    std::this_thread::sleep_until(next);  // the forger's own 1 kHz rate, not a wait for an event
    auv_msgs_ThrusterCommand c{};
    c.vehicle_id = vehicle;
    c.seq = static_cast<unsigned long long>(5000000 + written);
    c.state_seq = static_cast<unsigned long long>(written);
    for (double& u : c.u) u = value;
    c.mode = auv_msgs_APISM;
    c.status = auv_msgs_STATUS_OK;
    c.stamp_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                     std::chrono::system_clock::now().time_since_epoch()).count();
    if (writer->write(c) == DDS_RETCODE_OK) ++written;
    matched_max = std::max(matched_max, writer->publication_matched_status().current_count);
  }
  std::printf("forger: wrote %ld commands of %g, matched readers max %u\n", written, value, matched_max);
  return 0;
}
