// dds_test_peer: the other process of the cross-process DDS tests. Prints "READY" on stdout once its
// entities exist (and, for faults, once the events are written). Never runs longer than kLifetime, and the
// tests kill it anyway. Modes:
//   echo <domain>                          answer every VehicleState with a ThrusterCommand derived from it
//   state <domain> <count> <hz> <deadline_ms> <lease_ms>
//                                          publish count VehicleStates (0 = until killed) at hz, then idle
//   faults <domain> <n>                    publish n FaultCommands (transient-local), then idle
//   controller <domain> <lease_ms>         publish ThrusterCommands at 50 Hz (MANUAL_BY_PARTICIPANT liveliness)
//   recorder <domain> <count>              record VehicleStates with the monitor's reader profile; print
//                                          "MATCHED" once a writer is matched, then once count arrived (or 3 s
//                                          passed without one) "RECORDED <n> GAPS <g>", g the seqs skipped
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "auv/dds/conversion.hpp"
#include "auv/dds/dds.hpp"

namespace {

using namespace std::chrono_literals;
using namespace auv::dds;

constexpr auto kLifetime = 60s;  // a peer orphaned by a crashed test still goes away

void ready() {
  std::printf("READY\n");
  std::fflush(stdout);
}

void idle_until(std::chrono::steady_clock::time_point end) {
  while (std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(50ms);
}

/// The command the echo peer derives from a state; the test checks this exact formula.
auv_msgs_ThrusterCommand echo_of(const auv_msgs_VehicleState& s, std::uint64_t seq) {
  auv_msgs_ThrusterCommand c{};
  c.vehicle_id = s.vehicle_id;
  c.seq = seq;
  c.state_seq = s.seq;
  for (int i = 0; i < 8; ++i) {
    c.u[i] = 10.0 * s.eta[i % 6] + s.nu[i % 6] + i;
    c.saturated[i] = (i % 2) == 1;
  }
  c.mode = auv_msgs_APISM;
  c.status = auv_msgs_STATUS_OK;
  return c;
}

int run_echo(dds_domainid_t domain) {
  const auto end = std::chrono::steady_clock::now() + kLifetime;
  DomainParticipant p(domain);
  Topic<auv_msgs_VehicleState> st(p, kVehicleStateTopic);
  Topic<auv_msgs_ThrusterCommand> ct(p, kThrusterCommandTopic);
  DataReader<auv_msgs_VehicleState> reader(p, st, vehicle_state_qos(1s));
  DataWriter<auv_msgs_ThrusterCommand> writer(p, ct, thruster_command_qos(1s));
  WaitSet ws(p);
  ws.attach_status(reader, DDS_DATA_AVAILABLE_STATUS, 1);
  ready();
  std::uint64_t seq = 0;
  while (std::chrono::steady_clock::now() < end) {
    if (ws.wait(100ms).empty()) continue;
    reader.take_each([&](const auv_msgs_VehicleState& s, const dds_sample_info_t&) {
      (void)writer.write(echo_of(s, ++seq));
    });
  }
  return 0;
}

int run_state(dds_domainid_t domain, long count, double hz, long deadline_ms, long lease_ms) {
  const auto end = std::chrono::steady_clock::now() + kLifetime;
  DomainParticipant p(domain);
  Topic<auv_msgs_VehicleState> st(p, kVehicleStateTopic);
  DataWriter<auv_msgs_VehicleState> writer(p, st,
                                           vehicle_state_qos(std::chrono::milliseconds(deadline_ms),
                                                             std::chrono::milliseconds(lease_ms)));
  ready();
  if (!writer.wait_for_readers(1, 10s)) return 2;
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(1.0 / hz));
  auto next = std::chrono::steady_clock::now();
  for (long k = 1; (count == 0 || k <= count) && std::chrono::steady_clock::now() < end; ++k) {
    auv::VehicleState s;
    s.t = 0.01 * static_cast<double>(k);
    for (int j = 0; j < 6; ++j) {
      s.eta[j] = static_cast<double>(k) + 0.1 * j;
      s.nu[j] = -0.5 * j;
    }
    (void)writer.write(to_msg(s, 7, static_cast<std::uint64_t>(k), 0, 1));
    next += period;
    std::this_thread::sleep_until(next);
  }
  idle_until(end);  // alive but silent: the reader's deadline must fire
  return 0;
}

int run_faults(dds_domainid_t domain, int n) {
  const auto end = std::chrono::steady_clock::now() + kLifetime;
  DomainParticipant p(domain);
  Topic<auv_msgs_FaultCommand> ft(p, kFaultCommandTopic);
  DataWriter<auv_msgs_FaultCommand> writer(p, ft, fault_command_qos());
  for (int i = 1; i <= n; ++i) {
    FaultSample f;
    f.vehicle_id = 7;
    f.event_id = i;
    f.event.thruster = (i - 1) % 8 + 1;
    f.event.kind = auv::FaultKind::kEffectiveness;
    f.event.value = 0.1 * i;
    f.event.start_s = 1.0 * i;
    f.event.announced = (i % 2) == 0;
    std::string why;
    const auto m = to_msg(f, &why);
    if (!m) {
      std::fprintf(stderr, "bad fault: %s\n", why.c_str());
      return 3;
    }
    writer.write_or_throw(*m);
  }
  ready();
  idle_until(end);
  return 0;
}

int run_controller(dds_domainid_t domain, long lease_ms) {
  const auto end = std::chrono::steady_clock::now() + kLifetime;
  DomainParticipant p(domain);
  Topic<auv_msgs_ThrusterCommand> ct(p, kThrusterCommandTopic);
  DataWriter<auv_msgs_ThrusterCommand> writer(p, ct, thruster_command_qos(1s, std::chrono::milliseconds(lease_ms)));
  ready();
  std::uint64_t seq = 0;
  while (std::chrono::steady_clock::now() < end) {
    auv_msgs_ThrusterCommand c{};
    c.vehicle_id = 7;
    c.seq = ++seq;
    c.mode = auv_msgs_APISM;
    c.status = auv_msgs_STATUS_OK;
    (void)writer.write(c);  // each write asserts the participant's MANUAL_BY_PARTICIPANT liveliness
    std::this_thread::sleep_for(20ms);
  }
  return 0;
}

int run_recorder(dds_domainid_t domain, long count) {
  using Clock = std::chrono::steady_clock;
  const auto end = Clock::now() + kLifetime;
  DomainParticipant p(domain);
  Topic<auv_msgs_VehicleState> st(p, kVehicleStateTopic);
  const StackProfiles qos(100.0, 5.0, 1.0);
  DataReader<auv_msgs_VehicleState> reader(p, st, recorder_reader_qos(qos.state));
  WaitSet ws(p);
  ws.attach_status(reader, DDS_DATA_AVAILABLE_STATUS, 1);
  ready();
  if (!reader.wait_for_writers(1, 10s)) return 2;
  std::printf("MATCHED\n");
  std::fflush(stdout);
  long got = 0;
  long gaps = 0;
  std::uint64_t last = 0;
  auto last_sample = Clock::now();
  while (got < count && Clock::now() < end && (got == 0 || Clock::now() - last_sample < 3s)) {
    (void)ws.wait(100ms);
    reader.take_each([&](const auv_msgs_VehicleState& s, const dds_sample_info_t&) {
      ++got;
      if (s.seq > last + 1) gaps += static_cast<long>(s.seq - last - 1);
      last = s.seq;
      last_sample = Clock::now();
    });
  }
  std::printf("RECORDED %ld GAPS %ld\n", got, gaps);
  std::fflush(stdout);
  idle_until(end);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc < 3) {
      std::fprintf(stderr, "usage: dds_test_peer echo|state|faults|controller|recorder <domain> ...\n");
      return 1;
    }
    const std::string mode = argv[1];
    const auto domain = static_cast<dds_domainid_t>(std::atoi(argv[2]));
    if (mode == "echo") return run_echo(domain);
    if (mode == "state" && argc == 7)
      return run_state(domain, std::atol(argv[3]), std::atof(argv[4]), std::atol(argv[5]), std::atol(argv[6]));
    if (mode == "faults" && argc == 4) return run_faults(domain, std::atoi(argv[3]));
    if (mode == "controller" && argc == 4) return run_controller(domain, std::atol(argv[3]));
    if (mode == "recorder" && argc == 4) return run_recorder(domain, std::atol(argv[3]));
    std::fprintf(stderr, "dds_test_peer: bad arguments\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dds_test_peer: %s\n", e.what());
    return 4;
  }
}
