// auv-controller: the APISM-FTC controller process. The same binary can face the plant emulator
// or a hardware bridge: it only sees VehicleState and answers with ThrusterCommand.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "auv/io/cli.hpp"
#include "auv/io/overrides.hpp"
#include "auv/io/run_checked.hpp"
#include "auv/node/runtime.hpp"
#include "controller_node.hpp"

int main(int argc, char** argv) {
  CLI::App app{"auv-controller: APISM-FTC at a fixed rate over DDS (VehicleState in, ThrusterCommand out)"};
  auv::node::CommonOptions common;
  auv::node::add_common_options(app, common);
  std::string mode = "realtime";
  auv::io::RunOverrides overrides;
  app.add_option("--mode", mode, "realtime (own fixed-rate loop) | lockstep (one command per state)")
      ->check(CLI::IsMember({"lockstep", "realtime"}))
      ->capture_default_str();
  overrides.add_to(app, auv::io::kOverrideLaw | auv::io::kOverrideRate);
  if (const auto status = auv::io::cli::parse(app, argc, argv)) return *status;
  const int domain = auv::node::setup_process("controller", common);
  auv::node::install_signal_handlers();
  return auv::io::run_checked([&] {
    auv::io::RunConfig rc = auv::io::load_run_config(common.scenario);
    overrides.apply(rc);
    auv::dds::DomainParticipant participant(domain);
    auv::controller::ControllerNode node(
        rc, participant,
        mode == "lockstep" ? auv::controller::TimingMode::kLockstep : auv::controller::TimingMode::kRealtime);
    return node.run();
  });
}
