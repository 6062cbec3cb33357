#include "live_node.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "auv/dds/take_valid.hpp"
#include "auv/io/json.hpp"
#include "auv/node/runtime.hpp"
#include "auv/record/run_recording.hpp"
#include "timeline.hpp"

namespace auv::live {
namespace {

constexpr std::int64_t kPollNs = 5'000'000;  // forward every 5 ms: 200 batches a second at most
constexpr std::int32_t kReaderDepth = 256;   // per instance; a viewer wants the newest, not every sample

/// Best effort, volatile, an observer: matches every writer of the stack and never holds one back.
dds::Qos viewer_qos() {
  dds::Qos q;
  q.best_effort().durability_volatile().keep_last(kReaderDepth).observer();
  return q;
}

/// The fault topic's own profile (transient-local, reliable), as an observer: the held events are seen.
dds::Qos fault_observer_qos() {
  dds::Qos q = dds::fault_command_qos();
  q.observer();
  return q;
}

std::uint16_t channel_of(std::size_t topic) { return static_cast<std::uint16_t>(topic); }

}  // namespace

std::vector<FaultMenuEntry> load_fault_menu(const std::string& dir) {
  namespace fs = std::filesystem;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::vector<FaultMenuEntry> menu;
  for (const fs::path& f : files) {
    const faults::Timeline t = faults::load_scenario_timeline(f.string());
    if (t.events.empty()) continue;
    std::string description;
    for (const FaultEvent& e : shift_to(t.events, 0.0)) description += (description.empty() ? "" : "; ") + faults::describe(e);
    // The same faults as another scenario (fault1-lag has fault1's): one button, the shorter name.
    const auto same = std::find_if(menu.begin(), menu.end(), [&](const FaultMenuEntry& m) { return m.description == description; });
    if (same != menu.end()) {
      if (f.stem().string().size() < same->name.size()) same->name = f.stem().string();
      continue;
    }
    menu.push_back({f.stem().string(), description, t.events});
  }
  for (FaultMenuEntry& m : menu) m.description += " (start = now)";
  return menu;
}

std::vector<FaultEvent> shift_to(const std::vector<FaultEvent>& events, double now_s) {
  if (events.empty()) return events;
  double first = events.front().start_s;
  for (const FaultEvent& e : events) first = std::min(first, e.start_s);
  std::vector<FaultEvent> out = events;
  for (FaultEvent& e : out) e.start_s = now_s + (e.start_s - first);
  return out;
}

LiveNode::LiveNode(const io::RunConfig& config, dds::DomainParticipant& participant, LiveOptions options)
    : config_(config),
      options_(std::move(options)),
      state_topic_(participant, dds::kVehicleStateTopic),
      command_topic_(participant, dds::kThrusterCommandTopic),
      thruster_topic_(participant, dds::kThrusterStatusTopic),
      controller_topic_(participant, dds::kControllerStatusTopic),
      fault_topic_(participant, dds::kFaultCommandTopic),
      health_topic_(participant, dds::kHealthStatusTopic),
      pubsub_(participant, dds::partitions_of(config.stack)),
      state_reader_(pubsub_.subscriber, state_topic_, viewer_qos()),
      command_reader_(pubsub_.subscriber, command_topic_, viewer_qos()),
      thruster_reader_(pubsub_.subscriber, thruster_topic_, viewer_qos()),
      controller_reader_(pubsub_.subscriber, controller_topic_, viewer_qos()),
      fault_reader_(pubsub_.subscriber, fault_topic_, fault_observer_qos()),
      health_reader_(pubsub_.subscriber, health_topic_, viewer_qos()),
      fault_writer_(pubsub_.publisher, fault_topic_, fault_observer_qos()) {}

std::map<std::string, std::string> LiveNode::metadata() const {
  std::string alarms = "{";
  for (int i = 0; i < dds::kAlarmCount; ++i)
    alarms += fmt::format("{}\"{}\":{}", i ? "," : "", 1u << i, io::json::quote(dds::kAlarmNames[i]));
  alarms += "}";
  std::string faults = "[";
  for (const FaultMenuEntry& f : options_.faults)
    faults += fmt::format("{}{{\"name\":{},\"description\":{}}}", faults.size() > 1 ? "," : "", io::json::quote(f.name),
                          io::json::quote(f.description));
  faults += "]";
  const auto& m = config_.scenario.metrics;
  return {{"auv.vehicle_id", std::to_string(config_.stack.vehicle_id)},
          {"auv.mode", options_.mode},
          {"auv.thrust_limit_n", fmt::format("{}", config_.scenario.thrusters.umax_n)},
          {"auv.pose_band", fmt::format("{}", m.epsilon)},
          {"auv.velocity_band", fmt::format("{}", m.epsilon)},
          {"auv.yaw_rate_band", fmt::format("{}", m.yaw_rate_band)},
          {"auv.alarm_bits", alarms},
          {"auv.faults", faults}};
}

void LiveNode::forward() {
  const std::int32_t vid = config_.stack.vehicle_id;
  auto send = [&](auto msg, const auto& sample, double sim_time_s) {
    using Msg = decltype(msg);
    const std::uint16_t ch = channel_of(record::topic_index<Msg>());
    if (!server_.has_subscribers(ch)) return;  // nobody looks: no encoding
    buffer_.clear();
    dds::append_json<Msg>(buffer_, sample);
    server_.publish(ch, record::sim_time_ns(sim_time_s), buffer_);
  };
  auto take = [&](auto& reader, auto&& on) {
    dds::take_valid(reader, [&](const auto& s) { if (s.vehicle_id == vid) on(s); },
                    dds::RejectCounter{rejected_, reject_log_, "sample"});
  };
  take(state_reader_, [&](const dds::StateSample& s) {
    last_sim_time_ = s.state.t;
    send(auv_msgs_VehicleState{}, s, s.state.t);
  });
  take(command_reader_, [&](const dds::CommandSample& s) { send(auv_msgs_ThrusterCommand{}, s, last_sim_time_); });
  take(thruster_reader_, [&](const dds::ThrusterStatusSample& s) { send(auv_msgs_ThrusterStatus{}, s, s.sim_time); });
  take(controller_reader_, [&](const dds::ControllerStatusSample& s) { send(auv_msgs_ControllerStatus{}, s, s.sim_time); });
  take(fault_reader_, [&](const dds::FaultSample& s) {
    held_event_ids_.insert(s.event_id);
    send(auv_msgs_FaultCommand{}, s, last_sim_time_);
  });
  take(health_reader_, [&](const dds::HealthSample& s) { send(auv_msgs_HealthStatus{}, s, last_sim_time_); });
}

void LiveNode::handle_requests() {
  std::deque<ClientMessage> todo;
  {
    std::lock_guard<std::mutex> lock(requests_mutex_);
    todo.swap(requests_);
  }
  for (const ClientMessage& m : todo) {
    std::string why;
    const auto v = io::json::parse(m.payload, &why);
    const io::json::Value* name = v ? v->get("fault") : nullptr;
    if (!name || name->type != io::json::Value::Type::kString) {
      server_.send_status(m.client_id, 2, "fault request refused: expected {\"fault\": \"<name>\"}" +
                                              (why.empty() ? std::string() : " (" + why + ")"));
      continue;
    }
    const auto entry = std::find_if(options_.faults.begin(), options_.faults.end(),
                                    [&](const FaultMenuEntry& f) { return f.name == name->string; });
    if (entry == options_.faults.end()) {
      server_.send_status(m.client_id, 2, "fault request refused: no shipped fault named '" + name->string + "'");
      continue;
    }
    try {
      const std::vector<FaultEvent> events = shift_to(entry->events, last_sim_time_);
      const faults::EventIds ids = faults::choose_event_ids(std::nullopt, events.size(), held_event_ids_);
      for (std::size_t i = 0; i < events.size(); ++i) {
        dds::FaultSample s;
        s.vehicle_id = config_.stack.vehicle_id;
        s.event_id = ids.first + static_cast<std::int32_t>(i);
        s.timeline_size = static_cast<std::int32_t>(events.size());
        s.event = events[i];
        std::string invalid;
        const auto msg = dds::to_msg(s, &invalid);
        if (!msg) throw std::runtime_error(invalid);
        fault_writer_.write_or_throw(*msg);
        held_event_ids_.insert(s.event_id);
      }
      const std::string said = fmt::format("fault {} injected at t = {:.2f} s (event ids {}..{}): {}", entry->name,
                                           last_sim_time_, ids.first, ids.first + static_cast<int>(events.size()) - 1,
                                           entry->description);
      spdlog::info("{} (asked by viewer {})", said, m.client_id);
      server_.send_status(m.client_id, 0, said);
    } catch (const std::exception& e) {
      spdlog::error("fault {} not injected: {}", entry->name, e.what());
      server_.send_status(m.client_id, 2, "fault " + entry->name + " not injected: " + e.what());
    }
  }
}

bool LiveNode::run() {
  std::vector<Channel> channels;
  for (const record::RunChannel& c : record::run_channels())
    channels.push_back({c.id, c.topic, record::kMessageEncoding, c.schema_name, c.schema, record::kSchemaEncoding});
  server_.set_metadata(metadata());
  server_.advertise(channels);
  server_.on_client_message([this](const ClientMessage& m) {
    if (m.topic != kFaultRequestTopic) return;  // the only channel a viewer may publish on
    std::lock_guard<std::mutex> lock(requests_mutex_);
    requests_.push_back(m);
  });
  std::string error;
  if (!server_.start(options_.server, &error)) {
    spdlog::error("{}", error);
    return false;
  }
  const std::vector<std::string> partitions = dds::partitions_of(config_.stack);
  spdlog::info("serving foxglove.websocket.v1 and the dashboard on http://{}:{}/ (vehicle {} in partition {}, {} "
               "shipped faults)", options_.server.address, server_.port(), config_.stack.vehicle_id,
               partitions.empty() ? std::string("\"\" (the default)") : partitions.front(), options_.faults.size());
  if (!options_.port_file.empty()) {
    const std::string tmp = options_.port_file + ".tmp";
    std::ofstream(tmp) << server_.port() << "\n";
    std::filesystem::rename(tmp, options_.port_file);  // whole or absent, for whoever waits on it
  }
  std::int64_t next = node::monotonic_ns();
  while (!node::stop_requested()) {
    forward();
    handle_requests();
    next += kPollNs;
    const std::int64_t now = node::monotonic_ns();
    if (next < now) next = now;  // a stall is not caught up in a burst
    node::sleep_until_monotonic(next);
  }
  const ServerStats st = server_.stats();
  spdlog::info("stopped: {} viewers in all, {} messages sent, {} dropped for slow viewers, {} fault requests",
               st.clients_connected, st.messages_sent, st.messages_dropped, st.client_messages);
  server_.stop();
  return true;
}

}  // namespace auv::live
