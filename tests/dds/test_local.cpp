// In-process tests of the auv::dds layer: QoS builder and profiles, two participants in one process,
// waitsets, listeners and QoS incompatibility.
#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <limits>
#include <vector>
#include <set>
#include <stdexcept>

#include "auv/dds/conversion.hpp"
#include "auv/dds/instance_deadline.hpp"
#include "auv/dds/take_valid.hpp"
#include "auv/io/config.hpp"
#include "test_support.hpp"

using namespace std::chrono_literals;
using namespace auv::dds;
using auv::dds::test::domain_for;
using auv::dds::test::wait_until;

namespace {
auv_msgs_VehicleState state_msg(std::int32_t vehicle, std::uint64_t seq) {
  auv_msgs_VehicleState m{};
  m.vehicle_id = vehicle;
  m.seq = seq;
  m.sim_time = 0.1 * static_cast<double>(seq);
  for (int i = 0; i < 6; ++i) m.eta[i] = vehicle + 0.01 * i;
  return m;
}
}  // namespace

// A VehicleState writer and reader with qos on two participants of one domain, matched.
struct StateLink {
  StateLink(dds_domainid_t domain, const Qos& qos)
      : pub(domain), sub(domain), pt(pub, kVehicleStateTopic), st(sub, kVehicleStateTopic), writer(pub, pt, qos),
        reader(sub, st, qos) {
    REQUIRE(writer.wait_for_readers(1, 10s));
    REQUIRE(reader.wait_for_writers(1, 10s));
  }
  DomainParticipant pub, sub;
  Topic<auv_msgs_VehicleState> pt, st;
  DataWriter<auv_msgs_VehicleState> writer;
  DataReader<auv_msgs_VehicleState> reader;
};

TEST_CASE("Qos builder copies deeply and profiles hold their policies", "[dds][qos]") {
  Qos a;
  a.reliable().keep_last(1);
  Qos b = a;
  b.best_effort();
  dds_reliability_kind_t kind{};
  dds_duration_t blocking = 0;
  REQUIRE(dds_qget_reliability(a.get(), &kind, &blocking));
  CHECK(kind == DDS_RELIABILITY_RELIABLE);
  REQUIRE(dds_qget_reliability(b.get(), &kind, &blocking));
  CHECK(kind == DDS_RELIABILITY_BEST_EFFORT);
  Qos c = std::move(b);
  CHECK(b.get() == nullptr);
  b.keep_all();  // a moved-from builder is usable again
  CHECK(b.get() != nullptr);

  const Qos cmd = thruster_command_qos(30ms);
  dds_liveliness_kind_t lk{};
  dds_duration_t lease = 0;
  REQUIRE(dds_qget_liveliness(cmd.get(), &lk, &lease));
  CHECK(lk == DDS_LIVELINESS_MANUAL_BY_PARTICIPANT);
  CHECK(lease == DDS_MSECS(200));
  dds_duration_t deadline = 0;
  REQUIRE(dds_qget_deadline(cmd.get(), &deadline));
  CHECK(deadline == DDS_MSECS(30));

  const Qos faults = fault_command_qos();
  dds_durability_kind_t dk{};
  REQUIRE(dds_qget_durability(faults.get(), &dk));
  CHECK(dk == DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_history_kind_t hk{};
  int32_t depth = 0;
  REQUIRE(dds_qget_history(faults.get(), &hk, &depth));
  CHECK(hk == DDS_HISTORY_KEEP_LAST);
  CHECK(depth == 1);
  REQUIRE(dds_qget_reliability(health_status_qos().get(), &kind, &blocking));
  CHECK(kind == DDS_RELIABILITY_RELIABLE);
  CHECK(deadline_for(10ms, 3) == 30ms);
  CHECK_THROWS(deadline_for(0ms, 3));
}

TEST_CASE("Setup failures throw with the DDS return code", "[dds]") {
  DomainParticipant p(domain_for(8));
  try {
    Topic<auv_msgs_VehicleState> bad(p, "");
    FAIL("an empty topic name was accepted");
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    CHECK(what.find("dds_create_topic: ") == 0);
    CHECK(what.size() > std::string("dds_create_topic: ").size());
  }
}

TEST_CASE("Two participants exchange keyed samples, waitset, read condition, disposal", "[dds]") {
  StateLink link(domain_for(0), vehicle_state_qos(1s));
  DomainParticipant& sub = link.sub;
  auto& writer = link.writer;
  auto& reader = link.reader;

  WaitSet ws(sub);
  ReadCondition unread(reader, DDS_NOT_READ_SAMPLE_STATE | DDS_ANY_VIEW_STATE | DDS_ANY_INSTANCE_STATE);
  GuardCondition guard(sub);
  ws.attach(unread, 5);
  ws.attach(guard, 6);

  for (int v = 1; v <= 3; ++v) writer.write_or_throw(state_msg(v, 10 + static_cast<std::uint64_t>(v)));
  std::set<std::int32_t> seen;
  const auto until = std::chrono::steady_clock::now() + 10s;
  while (seen.size() < 3 && std::chrono::steady_clock::now() < until) {
    const auto fired = ws.wait(1s);
    if (fired.empty()) continue;
    CHECK(fired.front() == 5);
    for (const auto& m : reader.take_all()) {
      CHECK(m.seq == 10 + static_cast<std::uint64_t>(m.vehicle_id));
      CHECK(m.eta[2] == Approx(m.vehicle_id + 0.02));
      seen.insert(m.vehicle_id);
    }
  }
  CHECK(seen == std::set<std::int32_t>{1, 2, 3});

  // KEEP_LAST 1 per instance: of two samples of one vehicle only the newest is kept.
  writer.write_or_throw(state_msg(2, 100));
  writer.write_or_throw(state_msg(2, 101));
  std::optional<auv_msgs_VehicleState> latest;
  REQUIRE(wait_until([&] { return (latest = reader.take_latest()) && latest->seq == 101; }, 10s));

  // A disposal arrives as an invalid_data sample: take_each skips it.
  ReadCondition disposed(reader, DDS_ANY_SAMPLE_STATE | DDS_ANY_VIEW_STATE | DDS_NOT_ALIVE_DISPOSED_INSTANCE_STATE);
  ws.attach(disposed, 7);
  REQUIRE(writer.dispose(state_msg(1, 0)) == DDS_RETCODE_OK);
  bool got_disposal = false;
  const auto until2 = std::chrono::steady_clock::now() + 10s;
  while (!got_disposal && std::chrono::steady_clock::now() < until2) {
    for (auto token : ws.wait(1s)) got_disposal = got_disposal || token == 7;
  }
  REQUIRE(got_disposal);
  CHECK(reader.take_all().empty());

  guard.set(true);
  const auto fired = ws.wait(1s);
  CHECK(std::find(fired.begin(), fired.end(), 6) != fired.end());
  CHECK(guard.take());
}

TEST_CASE("Listener callbacks run and exceptions are contained", "[dds]") {
  const auto domain = domain_for(1);
  std::atomic<int> data_calls{0};
  std::atomic<int> matched_calls{0};
  Listener listener;
  listener
      .on_data_available([&](dds_entity_t rd) {
        if (data_calls.fetch_add(1) == 0) throw std::runtime_error("must not escape into C");
        void* buf[4] = {};
        dds_sample_info_t info[4];
        const dds_return_t n = dds_take(rd, buf, info, 4, 4);
        if (n > 0) dds_return_loan(rd, buf, n);
      })
      .on_subscription_matched([&](dds_entity_t, const dds_subscription_matched_status_t& s) {
        if (s.current_count_change > 0) ++matched_calls;
      });
  DomainParticipant pub(domain);
  DomainParticipant sub(domain);
  Topic<auv_msgs_VehicleState> pt(pub, kVehicleStateTopic);
  Topic<auv_msgs_VehicleState> st(sub, kVehicleStateTopic);
  DataReader<auv_msgs_VehicleState> reader(sub, st, vehicle_state_qos(1s), &listener);
  DataWriter<auv_msgs_VehicleState> writer(pub, pt, vehicle_state_qos(1s));
  REQUIRE(writer.wait_for_readers(1, 10s));
  REQUIRE(wait_until([&] { return matched_calls.load() >= 1; }, 10s));
  std::uint64_t seq = 0;
  // Keep publishing (each write is a new event) until the callback ran twice: once throwing, once normally.
  REQUIRE(wait_until(
      [&] {
        writer.write_or_throw(state_msg(1, ++seq));
        return data_calls.load() >= 2;
      },
      10s));
  CHECK(listener.callback_errors() >= 1);
}

TEST_CASE("Reliable reader vs best-effort writer is requested_incompatible_qos", "[dds]") {
  const auto domain = domain_for(2);
  DomainParticipant pub(domain);
  DomainParticipant sub(domain);
  Topic<auv_msgs_VehicleState> pt(pub, kVehicleStateTopic);
  Topic<auv_msgs_VehicleState> st(sub, kVehicleStateTopic);
  Qos reliable;
  reliable.reliable().keep_last(1);
  Qos best_effort;
  best_effort.best_effort().keep_last(1);

  DataReader<auv_msgs_VehicleState> reader(sub, st, reliable);
  WaitSet ws(sub);
  ws.attach_status(reader, DDS_REQUESTED_INCOMPATIBLE_QOS_STATUS, 1);
  DataWriter<auv_msgs_VehicleState> writer(pub, pt, best_effort);

  dds_requested_incompatible_qos_status_t s{};
  REQUIRE(wait_until(
      [&] {
        (void)ws.wait(100ms);
        s = reader.requested_incompatible_qos_status();
        return s.total_count >= 1;
      },
      10s));
  CHECK(s.last_policy_id == DDS_RELIABILITY_QOS_POLICY_ID);
  CHECK(reader.subscription_matched_status().current_count == 0);
  CHECK(wait_until([&] { return writer.offered_incompatible_qos_status().total_count >= 1; }, 5s));

  // The reverse pairing (best-effort reader, reliable writer) matches.
  DataReader<auv_msgs_VehicleState> be_reader(sub, st, best_effort);
  DataWriter<auv_msgs_VehicleState> rel_writer(pub, pt, reliable);
  CHECK(be_reader.wait_for_writers(2, 10s));  // both writers: best-effort and reliable
}

TEST_CASE("The periodic topics' deadline is the configuration's stack.deadline_periods, the only default", "[dds]") {
  const auv::io::StackParams stack;  // the one default (5 periods)
  const double rate_hz = 100.0;
  const StackProfiles p(rate_hz, stack.deadline_periods, stack.liveliness_lease_s);
  const auto expected = static_cast<dds_duration_t>(std::llround(stack.deadline_periods * 1e9 / rate_hz));
  for (const Qos* q : {&p.state, &p.command, &p.thruster_status, &p.controller_status}) {
    dds_duration_t deadline = 0;
    REQUIRE(dds_qget_deadline(q->get(), &deadline));
    CHECK(deadline == expected);
  }
  CHECK(expected == DDS_MSECS(50));  // 5 periods at 100 Hz, not the 3 the QoS layer once assumed
}

TEST_CASE("take_valid hands on valid samples, counts and refuses the rest", "[dds]") {
  Qos keep_all = vehicle_state_qos(1s);
  keep_all.keep_all();  // every sample reaches the reader: the counts are exact
  StateLink link(domain_for(9), keep_all);
  auto& writer = link.writer;
  auto& reader = link.reader;

  auto bad = state_msg(1, 2);
  bad.nu[4] = std::numeric_limits<double>::quiet_NaN();
  writer.write_or_throw(state_msg(1, 1));
  writer.write_or_throw(bad);
  writer.write_or_throw(state_msg(1, 3));

  std::vector<std::uint64_t> valid;
  std::vector<std::uint64_t> raw_seen;
  std::set<dds_instance_handle_t> writers;  // for per-writer sequences
  std::uint64_t rejected = 0;
  auv::node::RateLimiter limiter;
  std::string last_reason;
  REQUIRE(wait_until(
      [&] {
        take_valid(
            reader,
            [&](const StateSample& s, const auv_msgs_VehicleState& m, const dds_sample_info_t& info) {
              valid.push_back(s.seq);
              raw_seen.push_back(m.seq);
              writers.insert(info.publication_handle);
            },
            [&](const auv_msgs_VehicleState& m, const std::string& why) {
              RejectCounter{rejected, limiter, "state"}(m, why);
              last_reason = why;
            });
        return valid.size() + rejected >= 3;
      },
      10000ms));
  CHECK(valid == std::vector<std::uint64_t>{1, 3});
  CHECK(raw_seen == valid);
  CHECK(writers.size() == 1);
  CHECK(*writers.begin() != 0);
  CHECK(rejected == 1);
  CHECK(last_reason == "VehicleState: nu is not finite");

  // In slices (the monitor's drain): about max at a time, in whole batches, and whether more may wait.
  for (std::uint64_t k = 0; k < 300; ++k) writer.write_or_throw(state_msg(1, 10 + k));
  REQUIRE(wait_until([&] { return reader.read_each([](const auto&, const auto&) {}) >= 256; }, 10000ms));
  std::size_t got = 0;
  bool more = false;
  const auto count = [&](const StateSample&) { ++got; };
  const auto none = [](const auto&, const auto&) {};
  take_valid(reader, count, none, 100, &more);
  CHECK(got == 128);  // two batches of DataReader::kBatch
  CHECK(more);
  REQUIRE(wait_until([&] {
    take_valid(reader, count, none, 1000, &more);
    return got == 300;
  }, 10000ms));
  CHECK_FALSE(more);
}

TEST_CASE("An observer's reader is matched but never counted as a peer, others are", "[dds][observer]") {
  StateLink link(domain_for(9), vehicle_state_qos(1s));  // one ordinary reader, matched both ways
  DomainParticipant viewer(domain_for(9));
  Topic<auv_msgs_VehicleState> vt(viewer, kVehicleStateTopic);
  Qos observer_qos;
  observer_qos.best_effort().observer();
  DataReader<auv_msgs_VehicleState> observer(viewer, vt, observer_qos);
  REQUIRE(link.writer.wait_for_readers(2, 10s));
  CHECK(link.writer.publication_matched_status().current_count == 2);
  CHECK(matched_peers(link.writer, true) == 1);  // the observer is left out
  CHECK(matched_peers(link.reader, false) == 1);  // an ordinary writer counts
  // An observer's writer is left out of a reader's peers the same way.
  Qos observer_writer_qos = vehicle_state_qos(1s);
  observer_writer_qos.observer();
  DataWriter<auv_msgs_VehicleState> observer_writer(viewer, vt, observer_writer_qos);
  REQUIRE(link.reader.wait_for_writers(2, 10s));
  CHECK(matched_peers(link.reader, false) == 1);
}

TEST_CASE("InstanceDeadlines counts each instance's deadline misses apart", "[dds]") {
  // Domain 8 is shared with the setup-failure case, which creates no VehicleState traffic.
  const auto domain = domain_for(8);
  DomainParticipant pub(domain);
  DomainParticipant sub(domain);
  Topic<auv_msgs_VehicleState> pt(pub, kVehicleStateTopic);
  Topic<auv_msgs_VehicleState> st(sub, kVehicleStateTopic);
  const Qos qos = vehicle_state_qos(20ms);
  InstanceDeadlines deadlines;
  dds_instance_handle_t own = 0, other = 0;
  DataReader<auv_msgs_VehicleState> reader(sub, st, qos, deadlines.listener());
  DataWriter<auv_msgs_VehicleState> writer(pub, pt, qos);
  REQUIRE(writer.wait_for_readers(1, 10s));
  // Vehicles 1 (ours) and 2 both publish; then vehicle 2 falls silent while ours keeps its 5 ms period.
  std::uint64_t seq = 0;
  writer.write_or_throw(state_msg(2, ++seq));
  const auto publish_own_until = [&](auto pred, std::chrono::milliseconds timeout) {
    return wait_until(
        [&] {
          writer.write_or_throw(state_msg(1, ++seq));
          reader.take_each([&](const auv_msgs_VehicleState& m, const dds_sample_info_t& info) {
            (m.vehicle_id == 1 ? own : other) = info.instance_handle;
          });
          std::this_thread::sleep_for(3ms);
          return pred();
        },
        timeout);
  };
  // Vehicle 2's silence misses deadlines (the reader's total counts them) ...
  REQUIRE(publish_own_until([&] { return reader.requested_deadline_missed_status().total_count >= 3; }, 10s));
  // ... but ours kept coming, so they are not ours (a VM stall longer than 20 ms between two of our
  // writes would be a real miss of ours, so a few of ours are possible; vehicle 2's never are).
  const std::uint64_t total = reader.requested_deadline_missed_status().total_count;
  INFO("reader total " << total << ", own " << deadlines.misses(own) << ", vehicle 2 " << deadlines.misses(other));
  REQUIRE(own != 0);
  REQUIRE(other != 0);
  CHECK(deadlines.misses(own) < total);
  CHECK(deadlines.misses(other) >= 3);
  CHECK(deadlines.misses(0) == 0);
  // Now ours falls silent too: its misses are counted.
  const std::uint64_t before = deadlines.misses(own);
  REQUIRE(wait_until([&] { return deadlines.misses(own) >= before + 2; }, 10s));
  // A vehicle whose instance comes back under a new handle keeps its earlier misses (both instances
  // are still missing deadlines here, so the counts only grow).
  InstanceDeadlines::Own vehicle;
  deadlines.note(vehicle, own);
  const std::uint64_t first = deadlines.misses(vehicle);
  CHECK(first >= before + 2);
  deadlines.note(vehicle, other);
  CHECK(deadlines.misses(vehicle) >= first + 3);  // vehicle 2's own misses came on top
}

TEST_CASE("A vehicle's partition keeps its samples from every other vehicle's readers", "[dds][partition]") {
  // Names of this process's own (the pid), so a test sharing the domain cannot match them.
  const std::string base = "test-" + std::to_string(getpid()) + "-vehicle-";
  const std::vector<std::string> one{base + "1"}, two{base + "2"};
  DomainParticipant p1(domain_for(9)), p2(domain_for(9)), monitor(domain_for(9));
  Topic<auv_msgs_VehicleState> t1(p1, kVehicleStateTopic), t2(p2, kVehicleStateTopic), tm(monitor, kVehicleStateTopic);
  const Qos qos = vehicle_state_qos(1s);
  Publisher pub1(p1, one), pub2(p2, two);
  DataWriter<auv_msgs_VehicleState> w1(pub1, t1, qos), w2(pub2, t2, qos);
  Subscriber sub1(monitor, one), sub2(monitor, two), both(monitor, {one[0], two[0]}), wild(monitor, {base + "*"});
  DataReader<auv_msgs_VehicleState> r1(sub1, tm, qos), r2(sub2, tm, qos), rboth(both, tm, qos), rwild(wild, tm, qos);
  DataReader<auv_msgs_VehicleState> rdefault(monitor, tm, qos);  // the default partition

  REQUIRE(rboth.wait_for_writers(2, 10s));
  REQUIRE(rwild.wait_for_writers(2, 10s));
  REQUIRE(r1.wait_for_writers(1, 10s));
  REQUIRE(r2.wait_for_writers(1, 10s));
  REQUIRE(w1.wait_for_readers(3, 10s));
  REQUIRE(w2.wait_for_readers(3, 10s));
  // Each writer is matched by the readers of its partition only: no sample of it can reach the others.
  CHECK(r1.subscription_matched_status().current_count == 1);
  CHECK(r2.subscription_matched_status().current_count == 1);
  CHECK(rdefault.subscription_matched_status().current_count == 0);
  CHECK(w1.publication_matched_status().current_count == 3);  // r1, rboth, rwild

  w1.write_or_throw(state_msg(1, 1));
  w2.write_or_throw(state_msg(2, 1));
  std::set<std::int32_t> in_both, in_wild, in_one, in_two;
  const auto take = [](DataReader<auv_msgs_VehicleState>& r, std::set<std::int32_t>& ids) {
    for (const auto& m : r.take_all()) ids.insert(m.vehicle_id);
  };
  REQUIRE(wait_until([&] {
    take(rboth, in_both), take(rwild, in_wild), take(r1, in_one), take(r2, in_two);
    return in_both.size() == 2 && in_wild.size() == 2 && !in_one.empty() && !in_two.empty();
  }, 10s));
  CHECK(in_one == std::set<std::int32_t>{1});
  CHECK(in_two == std::set<std::int32_t>{2});
  CHECK(rdefault.take_all().empty());
}

TEST_CASE("stack.own_partition names vehicle-<vehicle_id> and is off by default", "[dds][partition]") {
  auv::io::StackParams s;
  CHECK(partitions_of(s).empty());  // the default partition, which DDS Security grants cover
  s.vehicle_id = 7;
  s.own_partition = true;
  CHECK(partitions_of(s) == std::vector<std::string>{"vehicle-7"});
}
