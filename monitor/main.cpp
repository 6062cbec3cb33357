// auv-monitor: the health monitor and run recorder. It only listens and judges: it never commands thrust.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <string>
#include <utility>
#include <vector>

#include "auv/io/cli.hpp"
#include "auv/io/run_checked.hpp"
#include "auv/node/runtime.hpp"
#include "monitor_node.hpp"

int main(int argc, char** argv) {
  CLI::App app{"auv-monitor: liveliness, deadlines and alarms (HealthStatus), and the run's recording and metrics"};
  auv::node::CommonOptions common;
  auv::node::add_common_options(app, common);
  std::string out_dir;
  app.add_option("--out", out_dir, "run folder: run.mcap recorded as samples come, timeseries.csv, metrics.json, config.yaml at the stop; "
                 "one that already holds a recording (run.mcap) gets a new segment-N/ beside it (docs/run-folder.md)")->required();
  bool csv_topics = false;
  app.add_flag("--csv-topics", csv_topics, "also stream every topic to topics/*.csv as it comes (the same files as "
               "`auv-tap export run.mcap --csv DIR` writes afterwards)");
  std::string mode = "lockstep";
  app.add_option("--mode", mode, "the stack's timing mode, which sets the state/command readers' QoS (stack.control_qos)")
      ->check(CLI::IsMember({"lockstep", "realtime"}))
      ->capture_default_str();
  std::vector<std::pair<std::string, std::string>> fleet;
  app.add_option("--fleet-vehicle", fleet, "CONFIG DIR: one more vehicle on the domain (repeatable): its resolved "
                 "configuration (its stack.vehicle_id, its scenario) and its run folder; --scenario and --out are the "
                 "first vehicle's (deploy/launch.sh --vehicles N)");
  if (const auto status = auv::io::cli::parse(app, argc, argv)) return *status;
  const int domain = auv::node::setup_process("monitor", common);
  auv::node::install_signal_handlers();
  return auv::io::run_checked([&] {
    const auv::io::RunConfig rc = auv::io::load_run_config(common.scenario);
    auv::dds::DomainParticipant participant(domain);
    // Every vehicle's configuration first: the readers are made in all their partitions.
    std::vector<auv::io::RunConfig> more;
    std::vector<std::string> partitions = auv::dds::partitions_of(rc.stack);
    for (const auto& fv : fleet) {
      more.push_back(auv::io::load_run_config(fv.first));
      for (std::string& p : auv::dds::partitions_of(more.back().stack)) partitions.push_back(std::move(p));
    }
    auv::monitor::MonitorNode node(rc, participant, out_dir, mode == "lockstep", csv_topics, partitions);
    for (std::size_t i = 0; i < fleet.size(); ++i) node.add_vehicle(more[i], fleet[i].second);
    return node.run();
  });
}
