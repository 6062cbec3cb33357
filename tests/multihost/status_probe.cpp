// What the thrusters were given, seen on the plant's own host: prints one line per ThrusterStatus
// sample, "t=<sim time s> failsafe=<0|1> applied_max=<max |applied| N>", flushed at once, as an
// observer (best effort; never a peer the plant waits for). The monitor on the other host cannot see
// the samples written while the link is down; this reader, beside the plant, does.
//   status_probe DOMAIN      runs until SIGINT/SIGTERM
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "auv/dds/dds.hpp"
#include "auv/dds/take_valid.hpp"
#include "auv/node/runtime.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: status_probe DOMAIN\n");
    return 2;
  }
  auv::node::install_signal_handlers();
  try {
    namespace dds = auv::dds;
    dds::DomainParticipant participant(static_cast<dds_domainid_t>(std::atoi(argv[1])));
    dds::Topic<auv_msgs_ThrusterStatus> topic(participant, dds::kThrusterStatusTopic);
    dds::Qos q;
    q.best_effort().keep_all().observer();
    dds::DataReader<auv_msgs_ThrusterStatus> reader(participant, topic, q);
    dds::WaitSet waitset(participant);
    waitset.attach_status(reader, DDS_DATA_AVAILABLE_STATUS, 1);
    std::uint64_t refused = 0;
    while (!auv::node::stop_requested()) {
      waitset.wait(std::chrono::milliseconds(50));
      dds::take_valid(
          reader,
          [](const dds::ThrusterStatusSample& s) {
            const double applied_max = s.applied ? s.applied->cwiseAbs().maxCoeff() : -1.0;
            std::printf("t=%.3f failsafe=%d applied_max=%.3f\n", s.sim_time, s.failsafe ? 1 : 0, applied_max);
            std::fflush(stdout);
          },
          [&](const auv_msgs_ThrusterStatus&, const std::string& why) {
            std::fprintf(stderr, "status_probe: refused a sample (%llu so far): %s\n",
                         static_cast<unsigned long long>(++refused), why.c_str());
          });
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "status_probe: %s\n", e.what());
    return 1;
  }
  return 0;
}
