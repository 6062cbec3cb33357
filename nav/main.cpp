// auv-nav: a navigation source of the stack. `auv-nav replay FILE` publishes a recorded track
// (a run's timeseries.csv or topics/vehicle_state.csv) as VehicleState, in real time.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "auv/io/cli.hpp"
#include "auv/io/run_checked.hpp"
#include "auv/node/runtime.hpp"
#include "replay_file.hpp"
#include "replay_node.hpp"

int main(int argc, char** argv) {
  CLI::App app{"auv-nav: a navigation source (VehicleState out, NED, SI units)"};
  auv::node::CommonOptions common;
  auv::node::add_common_options(app, common);
  auv::nav::ReplayOptions opt;
  std::string file;
  CLI::App* replay = app.add_subcommand(
      "replay", "publish a recorded track (RUN/timeseries.csv or RUN/topics/vehicle_state.csv) at its recorded times");
  replay->add_option("file", file, "the track")->required()->check(CLI::ExistingFile);
  replay->add_option("--expect-readers", opt.expect_readers, "state readers to wait for before the first row")
      ->check(auv::io::cli::range(0, 64))
      ->capture_default_str();
  replay->add_option("--startup-timeout", opt.startup_timeout_s, "bound on that wait (s)")
      ->check(auv::io::cli::positive())
      ->capture_default_str();
  app.require_subcommand(1);
  // --scenario, --domain and --log-level may come before or after the subcommand.
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) sub->fallthrough();
  if (const auto status = auv::io::cli::parse(app, argc, argv)) return *status;
  const int domain = auv::node::setup_process("nav", common);
  auv::node::install_signal_handlers();
  // A track that cannot be read is bad input, like a configuration: exit 2, naming file and line.
  std::vector<auv::nav::NavRow> track;
  try {
    track = auv::nav::read_track(file);
  } catch (const std::exception& e) {
    spdlog::error("invalid track: {}", e.what());
    return auv::io::kExitInvalidConfig;
  }
  return auv::io::run_checked([&] {
    const auv::io::RunConfig rc = auv::io::load_run_config(common.scenario);
    spdlog::info("{} on domain {}: replaying {} ({} rows)", rc.scenario.name, domain, file, track.size());
    auv::dds::DomainParticipant participant(domain);
    auv::nav::ReplayNode node(rc, participant, std::move(track), opt);
    return node.run();
  });
}
