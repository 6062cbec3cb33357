#include "monitor_node.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <iterator>
#include <stdexcept>
#include <tuple>

#include <spdlog/spdlog.h>

#include "auv/dds/conversion.hpp"
#include "auv/dds/msg_fields.hpp"
#include "auv/dds/take_valid.hpp"
#include "auv/node/runtime.hpp"
#include "run_results.hpp"

namespace auv::monitor {
namespace {

using std::chrono::nanoseconds;

constexpr std::int64_t kDrainPeriodNs = 20'000'000;  // 50 Hz batches
// Samples taken of one topic before the next topic's turn, in a drain: the row join then holds a few
// hundred steps waiting, not a whole stall's worth of one topic (RowJoiner::kMaxPendingSteps).
constexpr std::size_t kDrainSlice = 256;

}  // namespace

MonitorNode::MonitorNode(const io::RunConfig& config, dds::DomainParticipant& participant, std::string out_dir,
                         bool lockstep, bool csv_topics, std::optional<std::vector<std::string>> partitions)
    : config_(config),
      participant_(participant),
      out_dir_(std::move(out_dir)),
      csv_topics_(csv_topics),
      qos_(config, lockstep),
      partitions_(partitions ? std::move(*partitions) : dds::partitions_of(config.stack)),
      pubsub_(participant, partitions_),
      state_topic_(participant, dds::kVehicleStateTopic),
      command_topic_(participant, dds::kThrusterCommandTopic),
      thruster_topic_(participant, dds::kThrusterStatusTopic),
      controller_topic_(participant, dds::kControllerStatusTopic),
      fault_topic_(participant, dds::kFaultCommandTopic),
      health_topic_(participant, dds::kHealthStatusTopic),
      // KEEP_ALL readers: the recorder must see every sample, not just the latest.
      state_reader_(pubsub_.subscriber, state_topic_, dds::recorder_reader_qos(qos_.state), state_deadlines_.listener()),
      command_reader_(pubsub_.subscriber, command_topic_, dds::recorder_reader_qos(qos_.command),
                      command_deadlines_.listener()),
      thruster_reader_(pubsub_.subscriber, thruster_topic_,
                       dds::recorder_reader_qos(qos_.thruster_status)),
      controller_reader_(pubsub_.subscriber, controller_topic_,
                         dds::recorder_reader_qos(qos_.controller_status)),
      fault_reader_(pubsub_.subscriber, fault_topic_, dds::fault_command_qos()),
      health_writer_(pubsub_.publisher, health_topic_, dds::health_status_qos()),
      liveliness_waitset_(participant) {
  vehicles_.push_back(make_vehicle(config_, out_dir_));
}

MonitorNode::Vehicle::Vehicle(const io::RunConfig& c, std::string dir, std::optional<dds::Publisher> own_health_parent,
                              const dds::Topic<auv_msgs_HealthStatus>& health_topic)
    : config(c), out_dir(std::move(dir)), evaluator(c.stack, c.scenario), health_parent(std::move(own_health_parent)) {
  if (health_parent) own_health_writer.emplace(*health_parent, health_topic, dds::health_status_qos());
}

std::unique_ptr<MonitorNode::Vehicle> MonitorNode::make_vehicle(const io::RunConfig& config, std::string out_dir) {
  std::vector<std::string> theirs = dds::partitions_of(config.stack);
  std::optional<dds::Publisher> own;
  if (theirs != partitions_) own.emplace(participant_, theirs);
  return std::make_unique<Vehicle>(config, std::move(out_dir), std::move(own), health_topic_);
}

void MonitorNode::add_vehicle(const io::RunConfig& config, std::string out_dir) {
  const int id = config.stack.vehicle_id;
  if (vehicle(id)) throw std::invalid_argument("vehicle " + std::to_string(id) + " is monitored twice");
  // The readers were made with the first vehicle's QoS: a vehicle offering another would go unread.
  const auto qos_inputs = [](const io::RunConfig& c) {  // what StackProfiles is built from
    return std::make_tuple(c.scenario.controller_rate_hz, c.stack.deadline_periods, c.stack.liveliness_lease_s,
                           c.stack.control_qos);
  };
  if (qos_inputs(config) != qos_inputs(config_))
    throw std::invalid_argument("vehicle " + std::to_string(id) + " (" + config.source + "): its topics' QoS (stack and "
                                "controller rate) differ from vehicle " + std::to_string(config_.stack.vehicle_id) +
                                "'s: one monitor reads one QoS");
  const std::vector<std::string> theirs = dds::partitions_of(config.stack);
  const auto ours = [&](const std::string& p) {
    return std::find(partitions_.begin(), partitions_.end(), p) != partitions_.end();
  };
  if (theirs.empty() ? !partitions_.empty() : !std::all_of(theirs.begin(), theirs.end(), ours))
    throw std::invalid_argument("vehicle " + std::to_string(id) + " (" + config.source + ") publishes in " +
                                (theirs.empty() ? "the default partition" : "partition " + theirs.front()) +
                                ", which this monitor does not read (stack.own_partition)");
  vehicles_.push_back(make_vehicle(config, std::move(out_dir)));
}

MonitorNode::Vehicle* MonitorNode::vehicle(std::int32_t vehicle_id) {
  for (const auto& v : vehicles_)
    if (v->config.stack.vehicle_id == vehicle_id) return v.get();
  return nullptr;
}

template <class Msg, class F>
void MonitorNode::take_mine(dds::DataReader<Msg>& reader, F&& on_sample, const dds::InstanceDeadlines* deadlines,
                            dds::InstanceDeadlines::Own Vehicle::*own, bool* more) {
  // Refused samples are counted and raised as an alarm; never recorded.
  dds::take_valid(
      reader,
      [&](const auto& s, const Msg&, const dds_sample_info_t& info) {
        Vehicle* v = vehicle(s.vehicle_id);
        if (!v) return;
        if (deadlines && own) deadlines->note((*v).*own, info.instance_handle);
        on_sample(*v, s);
      },
      dds::RejectCounter{rejected_, reject_log_, dds::MsgDesc<Msg>::kName}, more ? kDrainSlice : SIZE_MAX, more);
}

void MonitorNode::report_qos_mismatch() {
  if (qos_mismatch_reported_) return;
  const auto refused = [](const auto& reader) { return reader.requested_incompatible_qos_status().total_count > 0; };
  if (!refused(state_reader_) && !refused(command_reader_)) return;
  // Without this a monitor started with the wrong --mode records nothing and says nothing.
  spdlog::error("a VehicleState or ThrusterCommand writer offers a QoS this monitor cannot read: nothing of it is "
                "recorded. A realtime stack (stack.control_qos {}) needs auv-monitor --mode realtime, a lockstep one "
                "--mode lockstep", enum_name(config_.stack.control_qos));
  qos_mismatch_reported_ = true;
}

void MonitorNode::drain() {
  report_qos_mismatch();
  const std::int64_t now = node::monotonic_ns();
  // Fault events first: they come before the samples they shape (the plant waits for its timeline).
  take_mine(fault_reader_, [&](Vehicle& v, const dds::FaultSample& s) {
    spdlog::info("fault event {}{}: thruster {} {} {} from t = {} s", s.event_id,
                 vehicles_.size() > 1 ? fmt::format(" of vehicle {}", s.vehicle_id) : std::string(), s.event.thruster,
                 to_string(s.event.kind), s.event.value, s.event.start_s);
    v.record(s);
    v.last_faults_ns = now;
  });
  // The topics in slices, in turn: after a stall the readers hold many steps of each, and taking one topic
  // whole before the next would hold them all waiting in the row join.
  for (bool more = true; more;) {
    bool m[4] = {};
    take_mine(
        state_reader_,
        [&](Vehicle& v, const dds::StateSample& s) {
          v.record(s);
          v.score(v.evaluator.observe(s));
          v.last_plant_ns = now;
        },
        &state_deadlines_, &Vehicle::state_instance, &m[0]);
    take_mine(
        command_reader_,
        [&](Vehicle& v, const dds::CommandSample& s) {
          v.record(s);
          v.score(v.evaluator.observe(s));
          v.last_controller_ns = now;
        },
        &command_deadlines_, &Vehicle::command_instance, &m[1]);
    take_mine(
        thruster_reader_,
        [&](Vehicle& v, const dds::ThrusterStatusSample& s) {
          v.evaluator.observe(s);
          v.record(s);
        },
        nullptr, nullptr, &m[2]);
    take_mine(
        controller_reader_,
        [&](Vehicle& v, const dds::ControllerStatusSample& s) {
          v.evaluator.observe(s);
          v.record(s);
          v.last_controller_ns = now;
        },
        nullptr, nullptr, &m[3]);
    more = m[0] || m[1] || m[2] || m[3];
  }
}

void MonitorNode::publish_health(bool force) {
  Liveliness l;
  // Each status is read (never short-circuited): reading it is what resets the waitset's trigger.
  const bool commands_alive = command_reader_.liveliness_changed_status().alive_count > 0;
  const bool controller_status_alive = controller_reader_.liveliness_changed_status().alive_count > 0;
  l.controller_alive = commands_alive || controller_status_alive;
  l.plant_alive = state_reader_.liveliness_changed_status().alive_count > 0;
  l.faults_alive = fault_reader_.liveliness_changed_status().alive_count > 0;
  l.rejected = rejected_;
  const bool fleet = vehicles_.size() > 1;
  // A vehicle's own samples within the liveliness lease (and a drain period, their batching) say its process lives.
  const std::int64_t now = node::monotonic_ns();
  const auto window_ns = static_cast<std::int64_t>(config_.stack.liveliness_lease_s * 1e9) + kDrainPeriodNs;
  const auto fresh = [&](std::int64_t at) { return at > 0 && now - at <= window_ns; };
  for (const auto& vp : vehicles_) {
    Vehicle& v = *vp;
    Liveliness lv = l;
    lv.deadline_misses = state_deadlines_.misses(v.state_instance) + command_deadlines_.misses(v.command_instance);
    if (fleet) {
      lv.controller_alive = l.controller_alive && fresh(v.last_controller_ns);
      lv.plant_alive = l.plant_alive && fresh(v.last_plant_ns);
      lv.faults_alive = l.faults_alive && v.last_faults_ns > 0;  // fault events are sent once, then kept
    }
    // Before a process first appears it is "not yet", not "lost": no alarm for it yet.
    v.seen_controller = v.seen_controller || lv.controller_alive;
    v.seen_plant = v.seen_plant || lv.plant_alive;
    dds::HealthSample h = v.evaluator.evaluate(lv);
    if (!v.seen_controller) h.alarms &= ~static_cast<std::uint32_t>(dds::kAlarmControllerLost);
    if (!v.seen_plant) h.alarms &= ~static_cast<std::uint32_t>(dds::kAlarmPlantLost);
    // A change is news now, not at the next fixed-rate sample: a lost controller is told within its lease.
    const auto& last = v.last_health;
    const bool changed = !last || h.alarms != last->alarms || h.controller_alive != last->controller_alive ||
                         h.plant_alive != last->plant_alive || h.faults_alive != last->faults_alive;
    if (!force && !changed) continue;
    h.seq = ++v.health_seq;
    h.stamp_ns = node::wall_ns();
    if (h.alarms != v.last_alarms) {
      const auto log = h.alarms & ~v.last_alarms ? spdlog::level::warn : spdlog::level::info;
      const std::string names = dds::alarm_names(h.alarms);
      spdlog::log(log, "health{}: alarms {} ({})", fleet ? fmt::format(" of vehicle {}", h.vehicle_id) : std::string(),
                  names.empty() ? "none" : names, h.message);
      v.last_alarms = h.alarms;
    }
    auto& writer = v.own_health_writer ? *v.own_health_writer : health_writer_;
    if (const dds_return_t rc = writer.write(dds::to_msg(h)); rc != DDS_RETCODE_OK)
      spdlog::error("HealthStatus write failed: {}", dds_strretcode(rc));
    v.recorder.add(h);
    v.last_health = std::move(h);
  }
}

void MonitorNode::wait_until(std::int64_t deadline_ns) {
  dds_attach_t tokens[5];
  for (std::int64_t now = node::monotonic_ns(); now < deadline_ns && !node::stop_requested(); now = node::monotonic_ns()) {
    const dds_return_t n = liveliness_waitset_.wait(tokens, std::size(tokens), nanoseconds(deadline_ns - now));
    if (n > 0) {
      publish_health(false);  // reads every liveliness status, which resets the triggers
    } else if (n < 0) {
      spdlog::error("waiting on the liveliness statuses failed: {}", dds_strretcode(n));
      node::sleep_until_monotonic(deadline_ns);
      return;
    }
  }
}

void MonitorNode::stream() {
  for (const auto& v : vehicles_) {
    try {
      v->recorder.flush();
    } catch (const std::exception& e) {
      // What did not go stays in memory for the next flush; the monitor goes on judging health.
      if (write_error_log_.allow()) spdlog::error("streaming the topics failed: {}", e.what());
      v->stream_failed = true;
    }
  }
}

int MonitorNode::run() {
  namespace fs = std::filesystem;
  for (const auto& vp : vehicles_) {
    Vehicle& v = *vp;
    v.segment = choose_segment_dir(v.out_dir);
    if (v.segment.number > 1)
      spdlog::warn("{} already holds an earlier monitor's recording ({} exists): recording segment {} into {}, "
                   "leaving the earlier one untouched",
                   v.out_dir, (fs::path(v.out_dir) / record::kRunMcapFile).string(), v.segment.number, v.segment.dir);
    std::vector<record::RunAttachment> attachments;
    for (const io::RunConfigFile& f : io::run_config_files(v.config)) attachments.push_back({f.name, "application/yaml", f.text});
    v.recorder.record((fs::path(v.segment.dir) / record::kRunMcapFile).string(), attachments);
    if (csv_topics_) v.recorder.stream_topics((fs::path(v.segment.dir) / kTopicsDir).string());
    try {
      v.results.emplace(v.config, v.segment.dir, RunResults::Estimates::kGiven);
    } catch (const std::exception& e) {  // the recording goes on; the run folder's results will be missing
      spdlog::error("cannot write the run's results into {}: {}", v.segment.dir, e.what());
    }
    spdlog::info("monitoring vehicle {}; recording into {}", v.config.stack.vehicle_id, v.segment.dir);
  }
  int token = 0;
  for (dds::Entity* r : std::initializer_list<dds::Entity*>{&command_reader_, &controller_reader_, &state_reader_, &fault_reader_})
    liveliness_waitset_.attach_status(*r, DDS_LIVELINESS_CHANGED_STATUS, token++);
  const auto health_period_ns = static_cast<std::int64_t>(1e9 / config_.stack.health_rate_hz);
  std::int64_t next_health = node::monotonic_ns();
  std::int64_t next_drain = next_health;
  while (!node::stop_requested()) {
    // The readers keep every sample (KEEP_ALL), so draining in batches loses nothing and leaves
    // the CPU to the control loop: a wake-up per sample would cost a lockstep run a third of its speed.
    next_drain += kDrainPeriodNs;
    wait_until(next_drain);
    drain();
    stream();
    const bool due = node::monotonic_ns() >= next_health;
    publish_health(due);
    if (due) {
      next_health += health_period_ns;
      if (next_health < node::monotonic_ns()) next_health = node::monotonic_ns() + health_period_ns;
    }
  }
  drain();  // whatever arrived before the stop
  publish_health(true);
  stream();
  int status = 0;
  for (const auto& vp : vehicles_) {
    const int r = finish_vehicle(*vp);
    if (r != 0) status = r;
  }
  return status;
}

int MonitorNode::finish_vehicle(Vehicle& v) {
  namespace fs = std::filesystem;
  Recorder& recorder = v.recorder;
  const fs::path dir(v.segment.dir);
  if (v.stream_failed) spdlog::warn("an append to the recording or the topics failed on the way: one more try now");
  try {
    recorder.finish();
    spdlog::info("recording {}: {:.2f} MB, {:.3f} s spent writing it", (dir / record::kRunMcapFile).string(),
                 static_cast<double>(recorder.recording_bytes()) / 1e6, static_cast<double>(recorder.recording_ns()) * 1e-9);
    if (csv_topics_) {
      std::uintmax_t csv_bytes = 0;
      std::error_code ec;
      for (const auto& e : fs::directory_iterator(dir / kTopicsDir, ec)) csv_bytes += e.file_size(ec);
      spdlog::info("topics CSV {}: {:.2f} MB, {:.3f} s spent writing them", (dir / kTopicsDir).string(),
                   static_cast<double>(csv_bytes) / 1e6, static_cast<double>(recorder.csv_ns()) * 1e-9);
    }
  } catch (const std::exception& e) {
    spdlog::error("completing the recording failed: {}", e.what());
  }
  spdlog::info("recorded {}{}", vehicles_.size() > 1 ? fmt::format("(vehicle {}) ", v.config.stack.vehicle_id) : std::string(),
               recorder.summary());
  return v.results ? v.results->finish() : 1;
}

}  // namespace auv::monitor
