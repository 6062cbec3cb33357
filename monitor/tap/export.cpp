#include "export.hpp"

#include <algorithm>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <type_traits>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "auv/io/config.hpp"
#include "auv/io/run_folder.hpp"
#include "auv/record/run_recording.hpp"
#include "recorder.hpp"
#include "run_results.hpp"
#include "run_results.hpp"

namespace auv::tap {
namespace {

// Reads path, or logs why it is not a run's recording.
std::optional<record::RunContents> read(const std::string& path) {
  try {
    return record::read_run_recording(path);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return std::nullopt;
  }
}

// Says what was wrong with the file, and what was refused; true when nothing was.
bool report(const std::string& path, const record::RunContents& c) {
  const bool whole = c.report.complete && c.refused == 0;
  if (!c.report.complete) {
    spdlog::warn("{}: {}", path, c.report.describe(c.messages));
    for (const std::string& p : c.report.problems) spdlog::warn("  {}", p);
  }
  if (c.refused > 0) {
    spdlog::warn("{}: {} of {} messages did not decode and were left out", path, c.refused, c.messages);
    for (const std::string& r : c.refusals) spdlog::warn("  {}", r);
  }
  return whole;
}

// c's samples, in file order, to sink (a Recorder or RunResults: what the monitor fed them), and
// after_fault() after each fault event, so a streamed topics/ folder gets every version of an event,
// as the monitor streamed it. HealthStatus goes to a sink that takes it.
template <class Sink, class F>
void replay(const record::RunContents& c, const std::vector<std::pair<std::uint8_t, std::uint32_t>>& order, Sink& r,
            F&& after_fault) {
  for (const auto& [topic, i] : order) {
    switch (topic) {
      case record::topic_index<auv_msgs_VehicleState>(): r.add(c.states[i]); break;
      case record::topic_index<auv_msgs_ThrusterCommand>(): r.add(c.commands[i]); break;
      case record::topic_index<auv_msgs_ThrusterStatus>(): r.add(c.thruster[i]); break;
      case record::topic_index<auv_msgs_ControllerStatus>(): r.add(c.controller[i]); break;
      case record::topic_index<auv_msgs_FaultCommand>(): r.add(c.faults[i]); after_fault(); break;
      case record::topic_index<auv_msgs_HealthStatus>():
        if constexpr (std::is_same_v<Sink, monitor::Recorder>) r.add(c.health[i]);
        break;
      default: break;
    }
  }
}

template <class Sink, class F>
void replay(const record::RunContents& c, Sink& r, F&& after_fault) {
  replay(c, c.order, r, std::forward<F>(after_fault));
}

// The samples by simulated time (a command at its state's, fault events first), each topic keeping its
// file order: as the monitor took them, in turn, while the run went. The file holds each flush's samples
// topic by topic, which after a stall can put more states before their commands than the motion
// estimator pairs (FdiTracker::kMaxPending).
std::vector<std::pair<std::uint8_t, std::uint32_t>> by_sim_time(const record::RunContents& c) {
  std::map<std::uint64_t, double> state_t;  // seq -> simulated time, the newest of each seq
  for (const auto& s : c.states) state_t[s.seq] = s.state.t;
  struct Item {
    double t;
    int rank;  // at one instant: state, command, thruster status, controller status, health
    std::size_t file;
  };
  std::vector<Item> items;
  items.reserve(c.order.size());
  double last_t = 0.0;
  for (std::size_t k = 0; k < c.order.size(); ++k) {
    const auto& [topic, i] = c.order[k];
    Item it{last_t, 4, k};
    switch (topic) {
      case record::topic_index<auv_msgs_VehicleState>(): it = {c.states[i].state.t, 0, k}; break;
      case record::topic_index<auv_msgs_ThrusterCommand>(): {
        const auto at = state_t.find(c.commands[i].state_seq);
        it = {at != state_t.end() ? at->second : last_t, 1, k};
        break;
      }
      case record::topic_index<auv_msgs_ThrusterStatus>(): it = {c.thruster[i].sim_time, 2, k}; break;
      case record::topic_index<auv_msgs_ControllerStatus>(): it = {c.controller[i].sim_time, 3, k}; break;
      case record::topic_index<auv_msgs_FaultCommand>(): it = {-1.0, -1, k}; break;
      default: break;
    }
    if (it.rank >= 0) last_t = std::max(last_t, it.t);
    items.push_back(it);
  }
  std::stable_sort(items.begin(), items.end(),
                   [](const Item& a, const Item& b) { return a.t != b.t ? a.t < b.t : a.rank < b.rank; });
  std::vector<std::pair<std::uint8_t, std::uint32_t>> out;
  out.reserve(items.size());
  for (const Item& it : items) out.push_back(c.order[it.file]);
  return out;
}

}  // namespace

int info(const std::string& path, std::FILE* out) {
  const auto c = read(path);
  if (!c) return 2;
  const bool whole = report(path, *c);
  std::map<std::uint8_t, std::uint64_t> per_topic;
  for (const auto& [topic, i] : c->order) ++per_topic[topic];
  fmt::print(out, "{}: {} ({} messages, written by {})\n", path, c->report.complete ? "complete" : "DAMAGED",
             c->messages, c->source.empty() ? "?" : c->source);
  for (const record::RunChannel& ch : record::run_channels())
    fmt::print(out, "  {:<22} {:>8} messages  {}\n", ch.topic, per_topic[static_cast<std::uint8_t>(ch.id)], ch.schema_name);
  if (!c->states.empty())
    fmt::print(out, "  simulated time {:.2f} .. {:.2f} s\n", c->states.front().state.t, c->states.back().state.t);
  for (const record::RunAttachment& a : c->attachments)
    fmt::print(out, "  attachment {} ({} bytes, {})\n", a.name, a.data.size(), a.media_type);
  return whole ? 0 : kExitDamaged;
}

int export_recording(const std::string& path, const ExportOptions& o) {
  namespace fs = std::filesystem;
  const auto c = read(path);
  if (!c) return 2;
  const bool whole = report(path, *c);
  try {
    if (!o.csv_dir.empty()) {
      monitor::Recorder r;
      r.stream_topics(o.csv_dir);
      replay(*c, r, [&] { r.flush(); });
      r.flush();
      spdlog::info("topics exported to {}", o.csv_dir);
    }
    if (!o.run_folder.empty()) {
      const record::RunAttachment* config = c->attachment("config.yaml");
      if (!config) {
        spdlog::error("{}: no config.yaml attached: the timeseries and metrics need the run's configuration", path);
        return 2;
      }
      fs::create_directories(o.run_folder);
      for (const record::RunAttachment& a : c->attachments)  // config.yaml names calibration.yaml beside it
        io::write_text_file((fs::path(o.run_folder) / a.name).string(), a.data);
      const io::RunConfig rc = io::load_run_config((fs::path(o.run_folder) / "config.yaml").string());
      monitor::RunResults results(rc, o.run_folder);
      replay(*c, by_sim_time(*c), results, [] {});
      if (results.finish() != 0) return 1;
      spdlog::info("run folder written to {}", o.run_folder);
    }
  } catch (const io::ConfigError& e) {
    spdlog::error("{}: the attached configuration does not load: {}", path, e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return whole ? 0 : kExitDamaged;
}

}  // namespace auv::tap
