#include "export.hpp"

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
void replay(const record::RunContents& c, Sink& r, F&& after_fault) {
  for (const auto& [topic, i] : c.order) {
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
      replay(*c, results, [] {});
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
