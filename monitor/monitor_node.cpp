#include "monitor_node.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <iterator>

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

}  // namespace

MonitorNode::MonitorNode(const io::RunConfig& config, dds::DomainParticipant& participant, std::string out_dir,
                         bool lockstep, bool csv_topics)
    : config_(config),
      out_dir_(std::move(out_dir)),
      csv_topics_(csv_topics),
      qos_(config, lockstep),
      state_topic_(participant, dds::kVehicleStateTopic),
      command_topic_(participant, dds::kThrusterCommandTopic),
      thruster_topic_(participant, dds::kThrusterStatusTopic),
      controller_topic_(participant, dds::kControllerStatusTopic),
      fault_topic_(participant, dds::kFaultCommandTopic),
      health_topic_(participant, dds::kHealthStatusTopic),
      // KEEP_ALL readers: the recorder must see every sample, not just the latest.
      state_reader_(participant, state_topic_, dds::recorder_reader_qos(qos_.state)),
      command_reader_(participant, command_topic_,
                      dds::recorder_reader_qos(qos_.command)),
      thruster_reader_(participant, thruster_topic_,
                       dds::recorder_reader_qos(qos_.thruster_status)),
      controller_reader_(participant, controller_topic_,
                         dds::recorder_reader_qos(qos_.controller_status)),
      fault_reader_(participant, fault_topic_, dds::fault_command_qos()),
      health_writer_(participant, health_topic_, dds::health_status_qos()),
      liveliness_waitset_(participant),
      evaluator_(config.stack, config.scenario) {
}

template <class Msg, class F>
void MonitorNode::take_mine(dds::DataReader<Msg>& reader, F&& on_sample) {
  // Refused samples are counted and raised as an alarm; never recorded.
  dds::take_valid(
      reader, [&](const auto& s) { if (s.vehicle_id == config_.stack.vehicle_id) on_sample(s); },
      dds::RejectCounter{rejected_, reject_log_, dds::MsgDesc<Msg>::kName});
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
  take_mine(state_reader_, [&](const dds::StateSample& s) { recorder_.add(s); });
  take_mine(command_reader_, [&](const dds::CommandSample& s) { recorder_.add(s); });
  take_mine(thruster_reader_, [&](const dds::ThrusterStatusSample& s) {
    recorder_.add(s);
    evaluator_.observe(s);
  });
  take_mine(controller_reader_, [&](const dds::ControllerStatusSample& s) {
    recorder_.add(s);
    evaluator_.observe(s);
  });
  take_mine(fault_reader_, [&](const dds::FaultSample& s) {
    spdlog::info("fault event {}: thruster {} {} {} from t = {} s", s.event_id, s.event.thruster,
                 to_string(s.event.kind), s.event.value, s.event.start_s);
    recorder_.add(s);
  });
}

bool MonitorNode::publish_health(bool force) {
  Liveliness l;
  // Each status is read (never short-circuited): reading it is what resets the waitset's trigger.
  const bool commands_alive = command_reader_.liveliness_changed_status().alive_count > 0;
  const bool controller_status_alive = controller_reader_.liveliness_changed_status().alive_count > 0;
  l.controller_alive = commands_alive || controller_status_alive;
  l.plant_alive = state_reader_.liveliness_changed_status().alive_count > 0;
  l.faults_alive = fault_reader_.liveliness_changed_status().alive_count > 0;
  l.deadline_misses = state_reader_.requested_deadline_missed_status().total_count +
                      command_reader_.requested_deadline_missed_status().total_count;
  l.rejected = rejected_;
  // Before a process first appears it is "not yet", not "lost": no alarm for it yet.
  seen_controller_ = seen_controller_ || l.controller_alive;
  seen_plant_ = seen_plant_ || l.plant_alive;
  dds::HealthSample h = evaluator_.evaluate(l);
  if (!seen_controller_) h.alarms &= ~static_cast<std::uint32_t>(dds::kAlarmControllerLost);
  if (!seen_plant_) h.alarms &= ~static_cast<std::uint32_t>(dds::kAlarmPlantLost);
  // A change is news now, not at the next fixed-rate sample: a lost controller is told within its lease.
  const bool changed = !last_health_ || h.alarms != last_health_->alarms ||
                       h.controller_alive != last_health_->controller_alive ||
                       h.plant_alive != last_health_->plant_alive || h.faults_alive != last_health_->faults_alive;
  if (!force && !changed) return false;
  h.seq = ++health_seq_;
  h.stamp_ns = node::wall_ns();
  if (h.alarms != last_alarms_) {
    const auto log = h.alarms & ~last_alarms_ ? spdlog::level::warn : spdlog::level::info;
    const std::string names = dds::alarm_names(h.alarms);
    spdlog::log(log, "health: alarms {} ({})", names.empty() ? "none" : names, h.message);
    last_alarms_ = h.alarms;
  }
  if (const dds_return_t rc = health_writer_.write(dds::to_msg(h)); rc != DDS_RETCODE_OK)
    spdlog::error("HealthStatus write failed: {}", dds_strretcode(rc));
  recorder_.add(h);
  last_health_ = std::move(h);
  return true;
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
  try {
    recorder_.flush();
  } catch (const std::exception& e) {
    // The samples stay in memory for the end of the run; the monitor goes on judging health.
    if (write_error_log_.allow()) spdlog::error("streaming the topics failed: {}", e.what());
    stream_failed_ = true;
  }
}

int MonitorNode::run() {
  namespace fs = std::filesystem;
  segment_ = choose_segment_dir(out_dir_);
  if (segment_.number > 1)
    spdlog::warn("{} already holds an earlier monitor's recording ({} exists): recording segment {} into {}, "
                 "leaving the earlier one untouched",
                 out_dir_, (fs::path(out_dir_) / record::kRunMcapFile).string(), segment_.number, segment_.dir);
  std::vector<record::RunAttachment> attachments;
  for (const io::RunConfigFile& f : io::run_config_files(config_)) attachments.push_back({f.name, "application/yaml", f.text});
  recorder_.record((fs::path(segment_.dir) / record::kRunMcapFile).string(), attachments);
  if (csv_topics_) recorder_.stream_topics((fs::path(segment_.dir) / kTopicsDir).string());
  int token = 0;
  for (dds::Entity* r : std::initializer_list<dds::Entity*>{&command_reader_, &controller_reader_, &state_reader_, &fault_reader_})
    liveliness_waitset_.attach_status(*r, DDS_LIVELINESS_CHANGED_STATUS, token++);
  const auto health_period_ns = static_cast<std::int64_t>(1e9 / config_.stack.health_rate_hz);
  std::int64_t next_health = node::monotonic_ns();
  std::int64_t next_drain = next_health;
  spdlog::info("monitoring vehicle {}; recording into {}", config_.stack.vehicle_id, segment_.dir);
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
  if (stream_failed_ && csv_topics_) {  // a write failed on the way: one more try at the whole of every topic
    try {
      recorder_.stream_topics((fs::path(segment_.dir) / kTopicsDir).string());
    } catch (const std::exception& e) {
      spdlog::error("rewriting the topics failed: {}", e.what());
    }
  }
  try {
    recorder_.finish();
    spdlog::info("recording {}: {:.2f} MB, {:.3f} s spent writing it", (fs::path(segment_.dir) / record::kRunMcapFile).string(),
                 static_cast<double>(recorder_.recording_bytes()) / 1e6, static_cast<double>(recorder_.recording_ns()) * 1e-9);
    if (csv_topics_) {
      std::uintmax_t csv_bytes = 0;
      std::error_code ec;
      for (const auto& e : fs::directory_iterator(fs::path(segment_.dir) / kTopicsDir, ec)) csv_bytes += e.file_size(ec);
      spdlog::info("topics CSV {}: {:.2f} MB, {:.3f} s spent writing them", (fs::path(segment_.dir) / kTopicsDir).string(),
                   static_cast<double>(csv_bytes) / 1e6, static_cast<double>(recorder_.csv_ns()) * 1e-9);
    }
  } catch (const std::exception& e) {
    spdlog::error("completing the recording failed: {}", e.what());
  }
  return write_run_folder();
}

int MonitorNode::write_run_folder() {
  spdlog::info("recorded {}", recorder_.summary());
  return write_run_results(recorder_, config_, segment_.dir);
}

}  // namespace auv::monitor
