// Cross-process tests: the other side is dds_test_peer, spawned and always reaped by a ChildProcess guard.
#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <map>
#include <optional>
#include <thread>

#include "auv/dds/conversion.hpp"
#include "test_support.hpp"

using namespace std::chrono_literals;
using namespace auv::dds;
using auv::dds::test::ChildProcess;
using auv::dds::test::domain_for;
using auv::dds::test::peer_path;
using auv::dds::test::wait_until;
using Clock = std::chrono::steady_clock;

namespace {

/// Tolerance on top of a lease before a loss counts as late: the VM is shared and noisy.
constexpr auto kLossMargin = 1000ms;

std::string str(long v) { return std::to_string(v); }

/// Waits on the reader's liveliness-changed status until no matched writer is alive; the time it took.
template <class T>
std::optional<Clock::duration> time_until_lost(DataReader<T>& reader, WaitSet& ws, Clock::time_point since,
                                               std::chrono::milliseconds timeout) {
  const auto until = since + timeout;
  while (Clock::now() < until) {
    (void)ws.wait(50ms);
    const auto s = reader.liveliness_changed_status();
    if (s.alive_count == 0) return Clock::now() - since;
  }
  return std::nullopt;
}

/// What a recorder in another process got of `count` states written while it was stopped (SIGSTOP).
struct StoppedRecorder {
  long recorded = 0;            ///< samples the recorder took
  long gaps = 0;                ///< seqs it never saw
  long write_errors = 0;        ///< dds_write calls that failed (a timeout included)
  Clock::duration writing{};    ///< how long the writes took
  Clock::duration longest{};    ///< the longest single write
};

/// Writes count VehicleStates through recorded_writer_qos(profile, backpressure) while a recorder
/// peer is stopped: for 300 ms when writes may block (they wait for it), else until all are written.
StoppedRecorder write_past_stopped_recorder(dds_domainid_t domain,
                                            std::optional<std::chrono::nanoseconds> backpressure, long count) {
  DomainParticipant p(domain);
  Topic<auv_msgs_VehicleState> st(p, kVehicleStateTopic);
  const StackProfiles qos(100.0, 5.0, 1.0);
  DataWriter<auv_msgs_VehicleState> writer(p, st, recorded_writer_qos(qos.state, backpressure));
  ChildProcess peer(peer_path(), {"recorder", str(domain), str(count)});
  REQUIRE(peer.wait_for_line("READY", 10s));
  REQUIRE(writer.wait_for_readers(1, 10s));
  REQUIRE(peer.wait_for_line("MATCHED", 10s));

  StoppedRecorder r;
  std::atomic<bool> done{false};
  peer.signal(SIGSTOP);
  const auto t0 = Clock::now();
  // The stop is the fault itself: 300 ms is well inside the 1 s participant lease (the writer keeps the reader).
  std::thread resume([&] {
    while (!done && !(backpressure && Clock::now() - t0 > 300ms)) std::this_thread::sleep_for(1ms);
    peer.signal(SIGCONT);
  });
  for (long k = 1; k <= count; ++k) {
    auv::VehicleState s;
    s.t = 0.01 * static_cast<double>(k);
    const auto before = Clock::now();
    if (writer.write(to_msg(s, 7, static_cast<std::uint64_t>(k), 0, 1)) != DDS_RETCODE_OK) ++r.write_errors;
    r.longest = std::max(r.longest, Clock::now() - before);
  }
  r.writing = Clock::now() - t0;
  done = true;
  resume.join();
  const std::optional<std::string> line = peer.wait_for_prefix("RECORDED ", 30s);
  REQUIRE(line);
  REQUIRE(std::sscanf(line->c_str(), "RECORDED %ld GAPS %ld", &r.recorded, &r.gaps) == 2);
  return r;
}

}  // namespace

TEST_CASE("A lockstep writer waits for a stopped recorder, which loses nothing, while a realtime writer never waits",
          "[dds][process]") {
  constexpr long kCount = 20000;  // ~5 × kRecorderMaxUnacked: more than any history or socket buffer holds
  SECTION("lockstep (backpressure): every sample recorded, the writes waited for the recorder") {
    // Fixed domains 208 and 209 (domain_for's ten indices are taken): two sections, two domains, so the
    // first section's killed peer is never a matched reader of the second one's writer.
    const StoppedRecorder r = write_past_stopped_recorder(208, 2s, kCount);
    INFO("recorded " << r.recorded << ", gaps " << r.gaps << ", write errors " << r.write_errors << ", writing took "
                     << std::chrono::duration_cast<std::chrono::milliseconds>(r.writing).count() << " ms");
    CHECK(r.write_errors == 0);
    CHECK(r.recorded == kCount);
    CHECK(r.gaps == 0);
    CHECK(r.writing >= 250ms);  // it blocked while the recorder was stopped
  }
  SECTION("realtime (keep-last): the writes never wait, and the oldest samples are lost (what backpressure fixes)") {
    const StoppedRecorder r = write_past_stopped_recorder(209, std::nullopt, kCount);
    INFO("recorded " << r.recorded << ", gaps " << r.gaps << ", write errors " << r.write_errors << ", writing took "
                     << std::chrono::duration_cast<std::chrono::milliseconds>(r.writing).count() << " ms, the longest "
                     << std::chrono::duration_cast<std::chrono::microseconds>(r.longest).count() << " us");
    CHECK(r.write_errors == 0);
    // A writer throttled on unacknowledged data (Cyclone's WHC watermark) waits for ACKNACKs the stopped
    // recorder never sends, up to the 100 ms max_blocking of its reliability. Below that bound, with room for
    // the VM's stalls of tens of milliseconds, no write waited for the recorder.
    CHECK(std::chrono::duration_cast<std::chrono::milliseconds>(r.longest).count() < 90);
    CHECK(r.recorded < kCount);
    CHECK(r.gaps > 0);
  }
}

TEST_CASE("VehicleState and ThrusterCommand cross between two processes, content checked", "[dds][process]") {
  const auto domain = domain_for(3);
  DomainParticipant p(domain);
  Topic<auv_msgs_VehicleState> st(p, kVehicleStateTopic);
  Topic<auv_msgs_ThrusterCommand> ct(p, kThrusterCommandTopic);
  DataWriter<auv_msgs_VehicleState> writer(p, st, vehicle_state_qos(1s));
  DataReader<auv_msgs_ThrusterCommand> reader(p, ct, thruster_command_qos(1s));
  WaitSet ws(p);
  ws.attach_status(reader, DDS_DATA_AVAILABLE_STATUS, 1);

  ChildProcess peer(peer_path(), {"echo", str(domain)});
  REQUIRE(peer.wait_for_line("READY", 10s));
  REQUIRE(writer.wait_for_readers(1, 10s));
  REQUIRE(reader.wait_for_writers(1, 10s));

  // Lockstep: each state is republished until its answer arrives (the first ones may race discovery).
  for (std::uint64_t k = 1; k <= 10; ++k) {
    auv::VehicleState s;
    s.t = 0.01 * static_cast<double>(k);
    for (int j = 0; j < 6; ++j) {
      s.eta[j] = static_cast<double>(k) + 0.1 * j;
      s.nu[j] = 0.5 * j;
    }
    const auto msg = to_msg(s, 7, k, 0, 1);
    std::optional<CommandSample> answer;
    const auto until = Clock::now() + 10s;
    while (!answer && Clock::now() < until) {
      writer.write_or_throw(msg);
      (void)ws.wait(200ms);
      reader.take_each([&](const auv_msgs_ThrusterCommand& c, const dds_sample_info_t&) {
        if (c.state_seq != k) return;  // an answer to an earlier, repeated state
        std::string why;
        answer = from_msg(c, &why);
        INFO(why);
        CHECK(answer);
      });
    }
    REQUIRE(answer);
    CHECK(answer->vehicle_id == 7);
    CHECK(answer->mode == auv::ControllerMode::kApism);
    CHECK(answer->status == auv::ControlStatus::kOk);
    for (int i = 0; i < 8; ++i) {
      CHECK(answer->u[i] == Approx(10.0 * s.eta[i % 6] + s.nu[i % 6] + i));
      CHECK(answer->saturated[static_cast<std::size_t>(i)] == ((i % 2) == 1));
    }
  }
}

TEST_CASE("A late joiner receives the whole transient-local fault set", "[dds][process]") {
  const auto domain = domain_for(4);
  constexpr int kEvents = 6;
  ChildProcess peer(peer_path(), {"faults", str(domain), str(kEvents)});
  REQUIRE(peer.wait_for_line("READY", 10s));  // every event is written before the reader exists

  DomainParticipant p(domain);
  Topic<auv_msgs_FaultCommand> ft(p, kFaultCommandTopic);
  DataReader<auv_msgs_FaultCommand> reader(p, ft, fault_command_qos());
  WaitSet ws(p);
  ws.attach_status(reader, DDS_DATA_AVAILABLE_STATUS, 1);
  std::map<std::int32_t, FaultSample> events;
  const auto until = Clock::now() + 10s;
  while (static_cast<int>(events.size()) < kEvents && Clock::now() < until) {
    (void)ws.wait(500ms);
    reader.take_each([&](const auv_msgs_FaultCommand& m, const dds_sample_info_t&) {
      std::string why;
      auto f = from_msg(m, &why);
      INFO(why);
      REQUIRE(f);
      events[f->event_id] = *f;
    });
  }
  REQUIRE(static_cast<int>(events.size()) == kEvents);
  for (int i = 1; i <= kEvents; ++i) {
    const auto& f = events.at(i);
    CHECK(f.vehicle_id == 7);
    CHECK(f.event.thruster == (i - 1) % 8 + 1);
    CHECK(f.event.kind == auv::FaultKind::kEffectiveness);
    CHECK(f.event.value == Approx(0.1 * i));
    CHECK(f.event.start_s == Approx(1.0 * i));
    CHECK(f.event.announced == ((i % 2) == 0));
  }
}

TEST_CASE("A stalled writer produces requested_deadline_missed", "[dds][process]") {
  const auto domain = domain_for(5);
  constexpr long kDeadlineMs = 50;
  DomainParticipant p(domain);
  Topic<auv_msgs_VehicleState> st(p, kVehicleStateTopic);
  DataReader<auv_msgs_VehicleState> reader(p, st, vehicle_state_qos(std::chrono::milliseconds(kDeadlineMs)));
  // 20 samples at 100 Hz, then the peer stays alive but silent.
  ChildProcess peer(peer_path(), {"state", str(domain), "20", "100", str(kDeadlineMs), "500"});
  REQUIRE(peer.wait_for_line("READY", 10s));

  WaitSet ws(p);
  ws.attach_status(reader, DDS_DATA_AVAILABLE_STATUS | DDS_REQUESTED_DEADLINE_MISSED_STATUS, 1);
  std::uint64_t last_seq = 0;
  dds_requested_deadline_missed_status_t missed{};
  const auto until = Clock::now() + 10s;
  while (missed.total_count == 0 && Clock::now() < until) {
    (void)ws.wait(200ms);
    reader.take_each([&](const auv_msgs_VehicleState& m, const dds_sample_info_t&) {
      CHECK(m.seq > last_seq);
      CHECK(m.eta[1] == Approx(static_cast<double>(m.seq) + 0.1));
      last_seq = m.seq;
    });
    missed = reader.requested_deadline_missed_status();
  }
  CHECK(last_seq > 0);
  REQUIRE(missed.total_count >= 1);
}

TEST_CASE("A publisher killed with SIGKILL is reported not alive within its lease", "[dds][process]") {
  const auto domain = domain_for(6);
  constexpr long kLeaseMs = 500;
  DomainParticipant p(domain);
  Topic<auv_msgs_VehicleState> st(p, kVehicleStateTopic);
  DataReader<auv_msgs_VehicleState> reader(p, st, vehicle_state_qos(1s, std::chrono::milliseconds(kLeaseMs)));
  ChildProcess peer(peer_path(), {"state", str(domain), "0", "100", "1000", str(kLeaseMs)});
  REQUIRE(peer.wait_for_line("READY", 10s));
  REQUIRE(wait_until([&] { return reader.liveliness_changed_status().alive_count == 1; }, 10s));
  REQUIRE(wait_until([&] { return reader.take_latest().has_value(); }, 10s));

  WaitSet ws(p);
  ws.attach_status(reader, DDS_LIVELINESS_CHANGED_STATUS, 1);
  (void)reader.liveliness_changed_status();  // clear the status so only the loss triggers
  const auto t0 = Clock::now();
  peer.signal(SIGKILL);
  const auto lost = time_until_lost(reader, ws, t0, 10s);
  peer.kill_and_reap();
  REQUIRE(lost);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(*lost).count();
  INFO("lost after " << ms << " ms");
  CHECK(*lost < std::chrono::milliseconds(kLeaseMs) + kLossMargin);
}

TEST_CASE("A controller stopped with SIGSTOP is reported not alive (manual-by-participant)", "[dds][process]") {
  const auto domain = domain_for(7);
  DomainParticipant p(domain);
  Topic<auv_msgs_ThrusterCommand> ct(p, kThrusterCommandTopic);
  DataReader<auv_msgs_ThrusterCommand> reader(p, ct, thruster_command_qos(1s, kControllerLease));
  ChildProcess peer(peer_path(), {"controller", str(domain), str(kControllerLease.count())});
  REQUIRE(peer.wait_for_line("READY", 10s));
  REQUIRE(wait_until([&] { return reader.liveliness_changed_status().alive_count == 1; }, 10s));
  REQUIRE(wait_until([&] { return reader.take_latest().has_value(); }, 10s));

  WaitSet ws(p);
  ws.attach_status(reader, DDS_LIVELINESS_CHANGED_STATUS, 1);
  (void)reader.liveliness_changed_status();
  const auto t0 = Clock::now();
  peer.signal(SIGSTOP);  // hung: the process exists, nothing of it runs
  const auto lost = time_until_lost(reader, ws, t0, 10s);
  const auto status = reader.liveliness_changed_status();
  peer.kill_and_reap();  // SIGCONT + SIGKILL + waitpid
  REQUIRE(lost);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(*lost).count();
  INFO("lost after " << ms << " ms");
  CHECK(*lost < kControllerLease + kLossMargin);
  // Lost by liveliness (not-alive), not merely unmatched after the 1 s participant lease.
  CHECK(status.alive_count == 0);
}
