// A forger for the security tests: joins a secured stack's domain with whatever credentials its
// CYCLONEDDS_URI names (none, an untrusted CA's, a grant without ThrusterCommand, an expired
// certificate) and publishes ThrusterCommand samples whose every thrust is VALUE, a value the stack
// never commands, at 1 kHz for SECONDS. It reports how far it got, one line on stdout:
//   forger: participant refused: WHY                              (exit 10)
//   forger: writer refused: WHY                                   (exit 11)
//   forger: wrote N commands of VALUE N, matched readers max M    (exit 0)
//   forger DOMAIN VEHICLE VALUE SECONDS
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <optional>
#include <thread>

#include "auv/dds/dds.hpp"

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: forger DOMAIN VEHICLE VALUE SECONDS\n");
    return 2;
  }
  const int domain = std::atoi(argv[1]);
  const int vehicle = std::atoi(argv[2]);
  const double value = std::atof(argv[3]);
  const double seconds = std::atof(argv[4]);
  namespace dds = auv::dds;
  std::optional<dds::DomainParticipant> participant;
  try {
    participant.emplace(static_cast<dds_domainid_t>(domain));
  } catch (const std::exception& e) {
    std::printf("forger: participant refused: %s\n", e.what());
    return 10;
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
