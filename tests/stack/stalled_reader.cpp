// A recorder that stops acknowledging: joins a stack's domain with a reliable VehicleState reader
// whose history holds one sample and is never taken, so every later sample stays unacknowledged
// (Cyclone retransmits them) while the participant itself stays alive. A slow or stuck recorder at
// the end of a run looks like this to the plant's end-of-run wait for acknowledgements.
//   stalled_reader DOMAIN      runs until SIGINT/SIGTERM
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "auv/dds/dds.hpp"

namespace {
std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: stalled_reader DOMAIN\n");
    return 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    namespace dds = auv::dds;
    dds::DomainParticipant participant(static_cast<dds_domainid_t>(std::atoi(argv[1])));
    dds::Topic<auv_msgs_VehicleState> topic(participant, dds::kVehicleStateTopic);
    dds::Qos q;
    q.reliable().keep_all().resource_limits(1, 1, 1);
    dds::DataReader<auv_msgs_VehicleState> reader(participant, topic, q);
    std::printf("stalled reader ready\n");
    std::fflush(stdout);
    while (!g_stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stalled_reader: %s\n", e.what());
    return 1;
  }
  return 0;
}
