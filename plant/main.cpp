// auv-plant: the plant emulator process (stands in for the thruster hardware).
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "auv/io/cli.hpp"
#include "auv/io/overrides.hpp"
#include "auv/io/run_checked.hpp"
#include "auv/node/realtime.hpp"
#include "auv/node/runtime.hpp"
#include "plant_node.hpp"

int main(int argc, char** argv) {
  CLI::App app{"auv-plant: the ODIN true plant at 1 kHz behind DDS (VehicleState out, ThrusterCommand in)"};
  auv::node::CommonOptions common;
  auv::node::add_common_options(app, common);
  std::string mode = "lockstep";
  auv::io::RunOverrides overrides;
  auv::plant::PlantOptions opt;
  app.add_option("--mode", mode, "lockstep (deterministic, as fast as possible) | realtime (wall clock)")
      ->check(CLI::IsMember({"lockstep", "realtime"}))
      ->capture_default_str();
  overrides.add_to(app, auv::io::kOverrideDuration);
  app.add_option("--expect-readers", opt.expect_readers, "state readers to wait for before starting")
      ->check(auv::io::cli::range(0, 64))
      ->capture_default_str();
  app.add_flag("--expect-faults", opt.expect_faults, "wait for a whole fault timeline before starting");
  app.add_option("--startup-timeout", opt.startup_timeout_s, "bound on the startup waits (s)")
      ->check(auv::io::cli::positive())
      ->capture_default_str();
  if (const auto status = auv::io::cli::parse(app, argc, argv)) return *status;
  const int domain = auv::node::setup_process("plant", common);
  auv::node::install_signal_handlers();
  opt.mode = mode == "realtime" ? auv::plant::TimingMode::kRealtime : auv::plant::TimingMode::kLockstep;
  return auv::io::run_checked([&] {
    auv::io::RunConfig rc = auv::io::load_run_config(common.scenario);
    overrides.apply(rc);
    spdlog::info("{} on domain {}, {} mode, {:.0f} s at {:.0f} Hz (state at {:.0f} Hz)", rc.scenario.name, domain,
                 mode, rc.scenario.duration_s, rc.scenario.plant_rate_hz,
                 opt.mode == auv::plant::TimingMode::kLockstep ? rc.scenario.controller_rate_hz : rc.stack.state_rate_hz);
    // A realtime plant's thread gets stack.realtime (PlantNode::run), and so does the thread that takes its commands.
    if (opt.mode == auv::plant::TimingMode::kRealtime)
      auv::node::prepare_realtime(rc.stack.realtime, auv::io::resolve_scenario_path(common.scenario));
    else  // before the participant: the threads Cyclone starts inherit it
      (void)auv::node::share_lockstep_cpu(rc.stack.lockstep_cpu, domain);
    auv::dds::DomainParticipant participant(domain);
    auv::plant::PlantNode node(rc, participant, opt);
    return node.run();
  });
}
