// auv-controller: the APISM-FTC controller process. The same binary can face the plant emulator
// or a hardware bridge: it only sees VehicleState and answers with ThrusterCommand.
#include <fstream>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "auv/io/cli.hpp"
#include "auv/io/overrides.hpp"
#include "auv/io/run_checked.hpp"
#include "auv/node/realtime.hpp"
#include "auv/node/runtime.hpp"
#include "controller_node.hpp"

int main(int argc, char** argv) {
  CLI::App app{"auv-controller: APISM-FTC over DDS (VehicleState in, ThrusterCommand out)"};
  auv::node::CommonOptions common;
  auv::node::add_common_options(app, common);
  std::string mode = "realtime";
  std::string timing_out;
  auv::io::RunOverrides overrides;
  app.add_option("--mode", mode, "realtime (each state triggers a step, at most rates.controller_hz; a watchdog without one) | lockstep (one command per state)")
      ->check(CLI::IsMember({"lockstep", "realtime"}))
      ->capture_default_str();
  app.add_option("--timing-out", timing_out,
                 "write the loop's timing figures (period error, compute time, misses, states answered) to this "
                 "JSON file at exit");
  overrides.add_to(app, auv::io::kOverrideLaw | auv::io::kOverrideRate);
  if (const auto status = auv::io::cli::parse(app, argc, argv)) return *status;
  const int domain = auv::node::setup_process("controller", common);
  auv::node::install_signal_handlers();
  return auv::io::run_checked([&] {
    auv::io::RunConfig rc = auv::io::load_run_config(common.scenario);
    overrides.apply(rc);
    auv::io::warn_thruster_knowledge(rc.scenario);
    // stack.realtime is validated in both modes but applied in realtime only (ControllerNode::run), as the plant
    // does. Lockstep instead shares one CPU with the plant, before the participant so Cyclone's threads inherit it.
    const std::string file = auv::io::resolve_scenario_path(common.scenario);
    if (mode == "lockstep") {
      auv::io::validate(rc.stack.realtime, file);
      (void)auv::node::share_lockstep_cpu(rc.stack.lockstep_cpu, domain);
    } else {
      auv::node::prepare_realtime(rc.stack.realtime, file);
    }
    auv::dds::DomainParticipant participant(domain);
    auv::controller::ControllerNode node(
        rc, participant,
        mode == "lockstep" ? auv::controller::TimingMode::kLockstep : auv::controller::TimingMode::kRealtime);
    const int status = node.run();
    if (!timing_out.empty()) {
      std::ofstream out(timing_out);
      out << node.figures().to_json();
      if (!out.flush()) {
        spdlog::error("--timing-out {}: cannot write the file", timing_out);
        return 1;
      }
    }
    return status;
  });
}
