// auv-live: the stack's topics live in Foxglove (foxglove.websocket.v1) and in the built-in dashboard,
// from beside the stack: it only observes, and injects a shipped fault when a viewer asks and confirms.
// Parse, validate, wire, run. Exit 0 on a stop signal, 1 when it cannot serve, 2 for bad input.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "auv/io/cli.hpp"
#include "auv/io/run_checked.hpp"
#include "auv/node/runtime.hpp"
#include "live_node.hpp"

#ifndef AUV_DASHBOARD_DIR
#error "AUV_DASHBOARD_DIR: the dashboard's folder, set by the build"
#endif
#ifndef AUV_SCENARIO_DIR
#error "AUV_SCENARIO_DIR: the shipped scenarios' folder, set by the build"
#endif

int main(int argc, char** argv) {
  CLI::App app{"auv-live: serve the stack's topics over the Foxglove WebSocket protocol (connect Foxglove to "
               "ws://ADDRESS:PORT) and the built-in dashboard (http://ADDRESS:PORT/); viewers may inject the shipped faults"};
  auv::node::CommonOptions common;
  auv::node::add_common_options(app, common);
  auv::live::LiveOptions options;
  std::string address = options.server.address;
  int port = options.server.port;
  std::string dashboard = AUV_DASHBOARD_DIR, faults_dir = AUV_SCENARIO_DIR;
  app.add_option("--address", address, "address to serve on (loopback by default; 0.0.0.0 for every interface)")
      ->capture_default_str();
  app.add_option("--port", port, "TCP port (0: any free one, see --port-file)")->check(auv::io::cli::range(0, 65535))->capture_default_str();
  app.add_option("--port-file", options.port_file, "write the bound port to this file once serving");
  app.add_option("--mode", options.mode, "the stack's timing mode, shown to viewers")
      ->check(CLI::IsMember({"lockstep", "realtime"}))
      ->capture_default_str();
  app.add_option("--dashboard", dashboard, "the dashboard's folder, served over HTTP")->check(CLI::ExistingDirectory)->capture_default_str();
  app.add_option("--faults-dir", faults_dir, "scenarios whose faults viewers may inject (\"\": none)")->capture_default_str();
  if (const auto status = auv::io::cli::parse(app, argc, argv)) return *status;
  const int domain = auv::node::setup_process("live", common);
  auv::node::install_signal_handlers();
  return auv::io::run_checked([&] {
    const auv::io::RunConfig rc = auv::io::load_run_config(common.scenario);
    if (!faults_dir.empty()) options.faults = auv::live::load_fault_menu(faults_dir);
    options.server.address = address;
    options.server.port = static_cast<std::uint16_t>(port);
    options.server.static_dir = dashboard;
    options.server.name = "auv-live";
    auv::dds::DomainParticipant participant(domain);
    auv::live::LiveNode node(rc, participant, std::move(options));
    return node.run() ? 0 : 1;
  });
}
