// auv-controller: the APISM-FTC controller process. The same binary can face the plant emulator
// or a hardware bridge: it only sees VehicleState and answers with ThrusterCommand.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "auv/io/cli.hpp"
#include "auv/io/run_checked.hpp"
#include "auv/node/runtime.hpp"
#include "controller_node.hpp"

int main(int argc, char** argv) {
  CLI::App app{"auv-controller: APISM-FTC at a fixed rate over DDS (VehicleState in, ThrusterCommand out)"};
  auv::node::CommonOptions common;
  auv::node::add_common_options(app, common);
  std::string mode = "realtime", law, allocation;
  double rate = 0.0;
  app.add_option("--mode", mode, "realtime (own fixed-rate loop) | lockstep (one command per state)")
      ->check(CLI::IsMember({"lockstep", "realtime"}))
      ->capture_default_str();
  app.add_option("--controller", law, "apism (default, with the project's reaching term) | apism-paper")
      ->check(CLI::IsMember({"apism", "apism-paper"}));
  app.add_option("--allocation", allocation, "pseudo_inverse (the paper's B⁺) | minmax (project)")
      ->check(CLI::IsMember({"pseudo_inverse", "minmax"}));
  app.add_option("--rate", rate, "control rate in Hz (default: the scenario's, 100)")->check(auv::io::cli::range(1.0, 1000.0));
  if (const auto status = auv::io::cli::parse(app, argc, argv)) return *status;
  const int domain = auv::node::setup_process("controller", common);
  auv::node::install_signal_handlers();
  return auv::io::run_checked([&] {
    auv::io::RunConfig rc = auv::io::load_run_config(common.scenario);
    if (!law.empty())
      rc.scenario.controller.mode = law == "apism-paper" ? auv::ControllerMode::kApismPaper : auv::ControllerMode::kApism;
    if (!allocation.empty())
      rc.scenario.allocation =
          allocation == "minmax" ? auv::AllocationStrategy::kMinMax : auv::AllocationStrategy::kPseudoInverse;
    if (rate > 0.0) rc.scenario.controller_rate_hz = rate;
    auv::io::validate(rc, rc.source);
    auv::dds::DomainParticipant participant(domain);
    auv::controller::ControllerNode node(
        rc, participant,
        mode == "lockstep" ? auv::controller::TimingMode::kLockstep : auv::controller::TimingMode::kRealtime);
    return node.run();
  });
}
