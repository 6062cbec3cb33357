// A misbehaving peer for the stack tests: joins a running stack's domain and publishes state and
// thrust commands full of NaN and Inf, as a broken bridge or a corrupted link would. The stack
// must refuse every one of them (counted, logged, reported) and never pass one to a thruster.
//   rogue_publisher DOMAIN COUNT
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <thread>

#include "auv/dds/dds.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: rogue_publisher DOMAIN COUNT\n");
    return 2;
  }
  const int domain = std::atoi(argv[1]);
  const int count = std::atoi(argv[2]);
  try {
    namespace dds = auv::dds;
    dds::DomainParticipant participant(static_cast<dds_domainid_t>(domain));
    dds::Topic<auv_msgs_ThrusterCommand> command_topic(participant, dds::kThrusterCommandTopic);
    dds::Topic<auv_msgs_VehicleState> state_topic(participant, dds::kVehicleStateTopic);
    // The stack's own profiles (default 100 Hz, 5 periods, 200 ms lease), so the peers match.
    const dds::StackProfiles qos(100.0, 5.0, 0.2);
    dds::DataWriter<auv_msgs_ThrusterCommand> commands(participant, command_topic, qos.command);
    dds::DataWriter<auv_msgs_VehicleState> states(participant, state_topic, qos.state);
    // The plant's states pace the attack: a bad state written right after a good one is what the
    // controller's keep-last-1 reader holds at its next take (written at a random phase instead, the
    // next good state would overwrite most of them before the controller ever saw them).
    // Best-effort: matches the plant's state writer whichever stack.control_qos (a realtime stack's default is best-effort).
    dds::DataReader<auv_msgs_VehicleState> plant_states(participant, state_topic, dds::Qos(qos.state).best_effort());
    // Bounded wait for the plant, controller and monitor to match: without them there is no test.
    if (!commands.wait_for_readers(2, std::chrono::seconds(10)) || !states.wait_for_readers(2, std::chrono::seconds(10))) {
      std::fprintf(stderr, "rogue_publisher: the stack's readers did not appear\n");
      return 1;
    }
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    int plant_samples = 0;
    for (int k = 1; k <= count;) {
      if (std::chrono::steady_clock::now() > give_up) {
        std::fprintf(stderr, "rogue_publisher: the plant stopped publishing after %d of %d bad samples\n", k - 1, count);
        return 1;
      }
      bool fresh = false;
      plant_samples += static_cast<int>(plant_states.take_each([&](const auv_msgs_VehicleState& m, const dds_sample_info_t&) {
        if (m.seq < 2000000) fresh = true;  // the plant's, not our own
      }));
      // Every second plant state (20 ms at 100 Hz): the stack keeps tracking between attacks.
      if (!fresh || plant_samples % 2 != 0) {
        std::this_thread::sleep_for(std::chrono::microseconds(100));  // poll interval, not a wait for an event
        continue;
      }
      auv_msgs_ThrusterCommand c{};
      // Half on the stack's own vehicle (the realistic forgery; a keep-last-1 reader may drop one
      // when the next good sample overwrites it first), half on another vehicle's instance, which
      // nothing overwrites: validation comes before the vehicle filter, so each must be refused.
      const int vehicle = (k % 2) ? 1 : 2;
      c.vehicle_id = vehicle;
      c.seq = static_cast<unsigned long long>(1000000 + k);
      c.state_seq = static_cast<unsigned long long>(k);
      for (double& u : c.u) u = 10.0;
      c.u[k % 8] = (k % 2) ? nan : inf;
      c.mode = auv_msgs_APISM;
      c.status = auv_msgs_STATUS_OK;
      commands.write_or_throw(c);
      auv_msgs_VehicleState s{};
      s.vehicle_id = vehicle;
      s.seq = static_cast<unsigned long long>(2000000 + k);
      s.sim_time = 1.0;
      s.eta[k % 6] = nan;
      states.write_or_throw(s);
      ++k;
    }
    // Reliable: make sure every bad sample was delivered before leaving.
    (void)dds_wait_for_acks(commands.handle(), DDS_SECS(5));
    (void)dds_wait_for_acks(states.handle(), DDS_SECS(5));
    std::printf("rogue_publisher: sent %d bad commands and %d bad states\n", count, count);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rogue_publisher: %s\n", e.what());
    return 1;
  }
}
