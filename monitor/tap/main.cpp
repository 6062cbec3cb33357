// auv-tap: look at the stack's topics from outside, like `ros2 topic` (list, echo, hz), and at a
// run's recording afterwards (info, export).
// Thin main: parse, resolve the topic, run the Tap command. Exit 0 ok, 1 DDS failure, 2 bad input,
// 3 (kExitTimedOut) when --count samples / --wait-for's writer did not arrive within --duration, or echo's
// first sample not within --timeout, 4 (kExitDamaged) for a damaged recording (what it held was used).
#include <chrono>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "auv/io/cli.hpp"
#include "auv/node/runtime.hpp"
#include "export.hpp"
#include "tap.hpp"
#include "topics.hpp"

namespace {

constexpr int kExitDdsError = 1;
constexpr int kExitBadInput = 2;
constexpr double kListDefaultS = 2.0;
constexpr double kDefaultWindowS = 10.0;
constexpr double kEchoTimeoutS = 10.0;

std::chrono::nanoseconds seconds(double s) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
}

// --domain and --log-level on every subcommand, so they go where users type them (after the command).
void add_process_options(CLI::App& cmd, auv::node::CommonOptions& o, std::vector<std::string>& partitions) {
  cmd.add_option("--domain", o.domain, "DDS domain id (default: $AUV_DOMAIN, else 0)")->check(auv::io::cli::range(0, 232));
  cmd.add_option("--partition", partitions, "DDS partition to read (repeatable; default: the default partition): a "
                 "fleet's vehicle K is in vehicle-K, and vehicle-* reads them all (stack.own_partition)");
  cmd.add_option("--log-level", o.log_level, "trace, debug, info, warn, error");
  auv::node::add_security_option(cmd, o);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"auv-tap: inspect the AUV stack's DDS topics (list, echo, hz) and a run's recording (info, export). "
               "Topics: " + auv::tap::topic_names()};
  app.require_subcommand(1);
  auv::node::CommonOptions common;
  std::vector<std::string> partitions;
  common.log_level = "warn";  // stderr stays quiet unless something is wrong; data goes to stdout

  std::string topic_name;
  double duration_s = -1.0;
  std::uint64_t count = 0;
  double window_s = kDefaultWindowS;
  double timeout_s = kEchoTimeoutS;
  bool source_time = false;
  std::string wait_for_name;

  auto* list = app.add_subcommand("list", "the six topics, their types and QoS, and which have writers now");
  add_process_options(*list, common, partitions);
  list->add_option("--duration", duration_s, "discovery time (s, default 2)")->check(auv::io::cli::positive());
  list->add_option("--wait-for", wait_for_name, "end as soon as this topic has a writer (exit 3 if none in time)");

  auto* echo = app.add_subcommand("echo", "print every sample of a topic, one line each");
  add_process_options(*echo, common, partitions);
  echo->add_option("topic", topic_name, "topic: full name (auv_VehicleState) or short (state)")->required();
  auto* count_opt = echo->add_option("--count", count, "stop after N samples (exit 3 if --duration ends first)")
                        ->check(auv::io::cli::positive());
  echo->add_option("--duration", duration_s, "stop after S seconds (default: until Ctrl-C)")
      ->check(auv::io::cli::positive());
  echo->add_option("--timeout", timeout_s, "exit 3 with a message if no sample arrives within S seconds")
      ->check(auv::io::cli::positive())
      ->capture_default_str();

  auto* hz = app.add_subcommand("hz", "print a topic's arrival rate every second");
  add_process_options(*hz, common, partitions);
  hz->add_option("topic", topic_name, "topic: full name or short")->required();
  hz->add_option("--window", window_s, "statistics over the last S seconds")
      ->check(auv::io::cli::positive())
      ->capture_default_str();
  hz->add_option("--duration", duration_s, "stop after S seconds (default: until Ctrl-C)")->check(auv::io::cli::positive());
  hz->add_flag("--source-time", source_time, "use the writers' source timestamps instead of reception time");

  std::string recording;
  auto* info = app.add_subcommand("info", "what a run's recording (run.mcap) holds: channels, counts, time span, damage");
  info->add_option("file", recording, "a run's recording (DIR/run.mcap)")->required()->check(CLI::ExistingFile);
  info->add_option("--log-level", common.log_level, "trace, debug, info, warn, error");
  auv::tap::ExportOptions export_options;
  auto* exp = app.add_subcommand("export", "a run's recording (run.mcap) as files, from the file alone");
  exp->add_option("file", recording, "a run's recording (DIR/run.mcap)")->required()->check(CLI::ExistingFile);
  exp->add_option("--csv", export_options.csv_dir, "write every topic to DIR/<topic>.csv (the files auv-monitor --csv-topics streams)");
  exp->add_option("--run-folder", export_options.run_folder,
                  "write DIR/config.yaml, timeseries.csv and metrics.json, computed from the recording");
  exp->add_option("--log-level", common.log_level, "trace, debug, info, warn, error");

  if (const auto status = auv::io::cli::parse(app, argc, argv)) return *status;
  if (info->parsed() || exp->parsed()) {
    if (exp->parsed() && export_options.csv_dir.empty() && export_options.run_folder.empty()) {
      std::fprintf(stderr, "auv-tap export: usage error: give --csv DIR, --run-folder DIR or both (see --help)\n");
      return kExitBadInput;
    }
    auv::node::setup_process("tap", common);  // logging only: no DDS entity is made
    return info->parsed() ? auv::tap::info(recording, stdout) : auv::tap::export_recording(recording, export_options);
  }
  const int domain = auv::node::setup_process("tap", common);
  auv::node::install_signal_handlers();

  auto resolve = [](const std::string& name, const char* what) -> std::optional<auv::tap::TopicId> {
    const auto id = auv::tap::find_topic(name);
    if (!id) spdlog::error("{}: unknown topic '{}' (expected one of {})", what, name, auv::tap::topic_names());
    return id;
  };
  std::optional<std::chrono::nanoseconds> duration;
  if (duration_s > 0.0) duration = seconds(duration_s);

  try {
    if (list->parsed()) {
      std::optional<auv::tap::TopicId> wait_for;
      if (!wait_for_name.empty() && !(wait_for = resolve(wait_for_name, "--wait-for"))) return kExitBadInput;
      auv::tap::Tap tap(domain, partitions);
      return tap.list(duration.value_or(seconds(kListDefaultS)), wait_for, stdout);
    }
    const auto topic = resolve(topic_name, "topic");
    if (!topic) return kExitBadInput;
    auv::tap::Tap tap(domain, partitions);
    if (echo->parsed()) {
      std::optional<std::uint64_t> n;
      if (count_opt->count() > 0) n = count;
      return tap.echo(*topic, n, duration, seconds(timeout_s), stdout);
    }
    return tap.hz(*topic, seconds(window_s), duration, source_time, stdout);
  } catch (const std::exception& e) {
    spdlog::error("DDS failure: {}", e.what());
    return kExitDdsError;
  }
}
