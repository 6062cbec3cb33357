// The monitor node in-process over DDS (domain 206: run in a netns): a controller that goes silent is
// published lost within its liveliness lease, and a rising alarm at the next drain, not at the next
// fixed-rate HealthStatus; waiting on the liveliness statuses does not keep the monitor busy.
#include <catch2/catch.hpp>

#include <pthread.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "auv/dds/conversion.hpp"
#include "auv/dds/dds.hpp"
#include "auv/node/runtime.hpp"
#include "monitor_node.hpp"

using namespace auv;

namespace {

constexpr int kDomain = 206;

// The arrival time (monotonic ns) of the first HealthStatus on reader for which is(h) holds, within
// timeout, or empty.
template <class Pred>
std::optional<std::int64_t> wait_health(dds::WaitSet& ws, dds::DataReader<auv_msgs_HealthStatus>& reader, Pred is,
                                        std::chrono::milliseconds timeout) {
  const std::int64_t end = node::monotonic_ns() + std::chrono::nanoseconds(timeout).count();
  for (std::int64_t now = node::monotonic_ns(); now < end; now = node::monotonic_ns()) {
    ws.wait(std::chrono::nanoseconds(end - now));
    const std::int64_t at = node::monotonic_ns();
    bool found = false;
    reader.take_each([&](const auv_msgs_HealthStatus& h, const dds_sample_info_t&) {
      found = found || is(h);
    });
    if (found) return at;
  }
  return std::nullopt;
}

auto controller_alive(bool alive) {
  return [alive](const auv_msgs_HealthStatus& h) { return h.controller_alive == alive; };
}

}  // namespace

TEST_CASE("Health is published at once when a liveliness flag or an alarm bit changes, not at the fixed rate",
          "[monitor][node][dds]") {
  io::RunConfig config;
  config.stack.health_rate_hz = 0.1;  // the fixed rate alone would tell it up to 10 s later
  const double lease_s = config.stack.liveliness_lease_s;
  const auto dir = std::filesystem::temp_directory_path() / ("auv_monitor_node_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);

  dds::DomainParticipant monitor_participant(kDomain);
  monitor::MonitorNode node(config, monitor_participant, dir.string(), /*lockstep=*/true);
  std::thread monitor([&] { node.run(); });

  // A stand-in controller: commands with the stack's QoS (MANUAL_BY_PARTICIPANT liveliness, writes assert it).
  dds::DomainParticipant controller_participant(kDomain);
  const dds::StackProfiles qos(config.scenario.controller_rate_hz, config.stack.deadline_periods, lease_s);
  dds::Topic<auv_msgs_ThrusterCommand> command_topic(controller_participant, dds::kThrusterCommandTopic);
  dds::DataWriter<auv_msgs_ThrusterCommand> commands(controller_participant, command_topic,
                                                     dds::recorded_writer_qos(qos.command, qos.recorder_backpressure));
  dds::Topic<auv_msgs_ControllerStatus> status_topic(controller_participant, dds::kControllerStatusTopic);
  dds::DataWriter<auv_msgs_ControllerStatus> statuses(
      controller_participant, status_topic, dds::recorded_writer_qos(qos.controller_status, qos.recorder_backpressure));
  dds::Topic<auv_msgs_HealthStatus> health_topic(controller_participant, dds::kHealthStatusTopic);
  dds::DataReader<auv_msgs_HealthStatus> health(controller_participant, health_topic, dds::health_status_qos());
  dds::WaitSet ws(controller_participant);
  dds::ReadCondition health_arrived(health);
  ws.attach(health_arrived, 0);

  dds::CommandSample c;
  c.vehicle_id = config.stack.vehicle_id;
  dds::ControllerStatusSample cs;
  cs.vehicle_id = c.vehicle_id;
  std::int64_t last_write = 0;
  auto publish = [&](int i) {  // what a controller publishes each period: both its topics
    c.seq = cs.seq = static_cast<std::uint64_t>(i + 1);
    cs.sim_time = 0.01 * (i + 1);
    REQUIRE(commands.write(dds::to_msg(c)) == DDS_RETCODE_OK);
    REQUIRE(statuses.write(dds::to_msg(cs)) == DDS_RETCODE_OK);
    last_write = node::monotonic_ns();
  };
  auto control_step = [&](int i) {  // one 100 Hz period: publish, then 10 ms of health
    publish(i);
    return wait_health(ws, health, controller_alive(true), std::chrono::milliseconds(10)).has_value();
  };
  bool seen_alive = false;
  int step = 0;
  // Until the monitor has published the controller alive (bounded: 20 s).
  while (step < 2000 && !seen_alive) seen_alive = control_step(step++);
  REQUIRE(seen_alive);
  // Half a second of a live controller: the monitor waits on the liveliness statuses, it must not spin
  // on them (a status left unread keeps its trigger set).
  clockid_t monitor_clock;
  REQUIRE(pthread_getcpuclockid(monitor.native_handle(), &monitor_clock) == 0);
  auto cpu_ns = [&] {
    timespec ts{};
    clock_gettime(monitor_clock, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
  };
  const std::int64_t cpu0 = cpu_ns(), wall0 = node::monotonic_ns();
  for (const int end = step + 50; step < end;) control_step(step++);
  const double busy = static_cast<double>(cpu_ns() - cpu0) / static_cast<double>(node::monotonic_ns() - wall0);
  WARN("monitor thread busy " << 100.0 * busy << " % of the wall time beside a live controller");
  CHECK(busy < 0.3);

  // An alarm bit that rises is published at the next drain (20 ms batches), not at the fixed rate.
  cs.eta_err << 0.5, 0, 0, 0, 0, 0;  // 0.5 m > stack.alarm_position_error_m
  publish(step++);
  const std::int64_t raised = last_write;
  const auto tracking_at = wait_health(
      ws, health, [](const auv_msgs_HealthStatus& h) { return (h.alarms & dds::kAlarmTracking) != 0; },
      std::chrono::seconds(5));
  REQUIRE(tracking_at);
  const double tracking_ms = static_cast<double>(*tracking_at - raised) * 1e-6;
  WARN("tracking alarm published " << tracking_ms << " ms after the status that raised it");
  CHECK(tracking_ms <= 20.0 + 100.0);  // one drain period plus a loaded VM's scheduling, not 10 s
  cs.eta_err.setZero();
  control_step(step++);
  // Then silence, as a kill -9 or a hung loop: the lease runs out lease_s after the last write.
  const std::optional<std::int64_t> lost_at = wait_health(ws, health, controller_alive(false), std::chrono::seconds(5));
  node::request_stop();
  monitor.join();
  std::filesystem::remove_all(dir);
  REQUIRE(lost_at);
  const double latency_ms = static_cast<double>(*lost_at - last_write) * 1e-6;
  WARN("controller lost published " << latency_ms << " ms after its last command (lease " << lease_s * 1e3
                                    << " ms)");
  CHECK(latency_ms >= lease_s * 1e3 * 0.5);  // not before the lease could have run out
  CHECK(latency_ms <= lease_s * 1e3 + 100.0);  // the lease plus a loaded VM's scheduling, not 10 s
}

TEST_CASE("A fleet's monitor reads in its vehicles' partitions and refuses a vehicle outside them",
          "[monitor][node][partition]") {
  io::RunConfig first;
  first.stack.own_partition = true;  // vehicle 1, in vehicle-1
  const auto dir = std::filesystem::temp_directory_path() / ("auv_monitor_fleet_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  dds::DomainParticipant participant(kDomain);  // nothing is exchanged: no run()
  monitor::MonitorNode node(first, participant, (dir / "1").string(), /*lockstep=*/true, false,
                            std::vector<std::string>{"vehicle-1", "vehicle-2"});
  const auto vehicle = [](int id, bool own_partition) {
    io::RunConfig c;
    c.stack.vehicle_id = id;
    c.stack.own_partition = own_partition;
    return c;
  };
  CHECK_NOTHROW(node.add_vehicle(vehicle(2, true), (dir / "2").string()));
  CHECK_THROWS_WITH(node.add_vehicle(vehicle(3, true), (dir / "3").string()),
                    Catch::Contains("partition vehicle-3, which this monitor does not read"));
  CHECK_THROWS_WITH(node.add_vehicle(vehicle(4, false), (dir / "4").string()),
                    Catch::Contains("the default partition, which this monitor does not read"));
  std::filesystem::remove_all(dir);
}
