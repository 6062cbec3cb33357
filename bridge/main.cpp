// auv-bridge: the hardware bridge, in the plant emulator's place (ThrusterCommand in, ThrusterStatus
// out), and the tool that arms or disarms it.
//   auv-bridge run --bridge-config F [--scenario CFG] [--domain N]   the bridge
//   auv-bridge check --bridge-config F                              validate only (exit 2 with file, key, reason)
//   auv-bridge arm|disarm --vehicle N [--domain N]                  send one request, wait for the bridge to confirm
#include <chrono>
#include <thread>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "auv/bridge/bridge_config.hpp"
#include "auv/dds/conversion.hpp"
#include "auv/dds/dds.hpp"
#include "auv/dds/take_valid.hpp"
#include "auv/io/cli.hpp"
#include "auv/io/run_checked.hpp"
#include "auv/node/realtime.hpp"
#include "auv/node/runtime.hpp"
#include "bridge_node.hpp"

namespace {

/// Sends one arm or disarm request and waits until the bridge's ThrusterStatus shows it took
/// effect (0), or timeout_s passes (1: no bridge, or it refused).
int send_request(const auv::io::RunConfig& config, int domain, int vehicle, auv::BridgeRequestKind kind,
                 const std::string& requester, double timeout_s) {
  using namespace auv;
  dds::DomainParticipant participant(domain);
  dds::Topic<auv_msgs_BridgeRequest> topic(participant, dds::kBridgeRequestTopic);
  dds::Topic<auv_msgs_ThrusterStatus> status_topic(participant, dds::kThrusterStatusTopic);
  dds::DataWriter<auv_msgs_BridgeRequest> writer(participant, topic, dds::bridge_request_qos());
  // The stack's own telemetry profile: it matches the bridge's status writer.
  dds::DataReader<auv_msgs_ThrusterStatus> status(participant, status_topic,
                                                  dds::StackProfiles(config, false).thruster_status);
  const char* what = kind == BridgeRequestKind::kArm ? "arm" : "disarm";
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  const auto expired = [&] { return node::stop_requested() || std::chrono::steady_clock::now() >= until; };
  // The topic is volatile (a bridge started later must never act on an old request): wait for one.
  while (writer.publication_matched_status().current_count == 0) {
    if (expired()) {
      spdlog::error("no bridge listening on domain {} within {:.0f} s", domain, timeout_s);
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  dds::BridgeRequestSample r;
  r.vehicle_id = vehicle;
  r.seq = 1;
  r.request = kind;
  r.stamp_ns = node::wall_ns();
  r.requester = requester;
  if (const dds_return_t rc = writer.write(dds::to_msg(r)); rc != DDS_RETCODE_OK) {
    spdlog::error("BridgeRequest write failed: {}", dds_strretcode(rc));
    return 1;
  }
  const auto done = [&](DeviceState s) {
    return kind == BridgeRequestKind::kArm
               ? s == DeviceState::kArmed || s == DeviceState::kRunning || s == DeviceState::kFailsafe
               : s == DeviceState::kDisarmed;
  };
  std::uint64_t ignored = 0;
  while (!expired()) {
    bool confirmed = false;
    dds::take_valid(
        status,
        [&](const dds::ThrusterStatusSample& s) {
          if (s.vehicle_id == vehicle && s.stamp_ns >= r.stamp_ns && done(s.device_state)) confirmed = true;
        },
        [&](const auv_msgs_ThrusterStatus&, const std::string&) { ++ignored; });
    if (confirmed) {
      spdlog::info("vehicle {}: {} confirmed by the bridge", vehicle, what);
      return 0;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  spdlog::error("vehicle {}: the bridge did not confirm the {} request within {:.0f} s (see its log)", vehicle, what,
                timeout_s);
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"auv-bridge: the hardware bridge in the plant's place (ThrusterCommand in, ThrusterStatus out)"};
  auv::node::CommonOptions common;
  auv::node::add_common_options(app, common);
  std::string bridge_file;
  auv::bridge::BridgeOptions opt;
  double duration = 0.0;

  CLI::App* run = app.add_subcommand("run", "run the bridge: disarmed until an arm request, neutral whenever not running");
  run->add_option("--bridge-config", bridge_file, "the bridge's configuration (bridge/config/*.yaml)")->required();
  run->add_option("--expect-readers", opt.expect_readers, "ThrusterStatus readers to wait for before configuring")
      ->check(auv::io::cli::range(0, 64))
      ->capture_default_str();
  run->add_option("--startup-timeout", opt.startup_timeout_s, "bound on that wait (s)")
      ->check(auv::io::cli::positive())
      ->capture_default_str();
  run->add_option("--duration", duration, "stop after this long (s); default: until SIGINT/SIGTERM")
      ->check(auv::io::cli::positive());

  CLI::App* check = app.add_subcommand("check", "validate a bridge configuration (and its calibration); exit 2 when invalid");
  check->add_option("--bridge-config", bridge_file, "the bridge's configuration")->required();

  int vehicle = 1;
  std::string requester = "auv-bridge";
  double timeout_s = 10.0;
  CLI::App* arm = app.add_subcommand("arm", "ask the bridge to arm, wait until it confirms (exit 1 if it does not)");
  CLI::App* disarm = app.add_subcommand("disarm", "ask the bridge to disarm, wait until it confirms");
  for (CLI::App* sub : {arm, disarm}) {
    sub->add_option("--vehicle", vehicle, "vehicle id")->required()->check(auv::io::cli::range(0, 2147483647));
    sub->add_option("--requester", requester, "who asks (in the bridge's log)")->capture_default_str();
    sub->add_option("--timeout", timeout_s, "how long to wait for a bridge and its confirmation (s)")
        ->check(auv::io::cli::positive())
        ->capture_default_str();
  }
  app.require_subcommand(1);
  // --scenario, --domain and --log-level may come before or after the subcommand.
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) sub->fallthrough();
  if (const auto status = auv::io::cli::parse(app, argc, argv)) return *status;
  if (requester.size() > 64) {
    std::fprintf(stderr, "auv-bridge: --requester: at most 64 characters\n");
    return auv::io::cli::kExitUsage;
  }

  const int domain = auv::node::setup_process("bridge", common);
  auv::node::install_signal_handlers();
  if (*check) {
    return auv::io::run_checked([&] {
      const auto c = auv::bridge::load_bridge_config(bridge_file);
      std::printf("ok protocol=%s calibration=%s rate_hz=%g command_timeout_s=%g\n", c.protocol.c_str(),
                  c.calibration.source.c_str(), c.params.rate_hz, c.params.command_timeout_s);
      return 0;
    });
  }
  if (*arm || *disarm) {
    return auv::io::run_checked([&] {
      return send_request(auv::io::load_run_config(common.scenario), domain, vehicle, *arm ? auv::BridgeRequestKind::kArm : auv::BridgeRequestKind::kDisarm,
                          requester, timeout_s);
    });
  }
  if (duration > 0.0) opt.duration_s = duration;
  return auv::io::run_checked([&] {
    auv::io::RunConfig rc = auv::io::load_run_config(common.scenario);
    const auto bc = auv::bridge::load_bridge_config(bridge_file);
    spdlog::info("vehicle {} on domain {}: {} device, calibration {}, {:.0f} Hz, command timeout {:.3f} s",
                 rc.stack.vehicle_id, domain, bc.protocol, bc.calibration.source, bc.params.rate_hz,
                 bc.params.command_timeout_s);
    // The bridge's loop and the thread that takes its commands get stack.realtime, as the plant's do.
    auv::node::prepare_realtime(rc.stack.realtime, auv::io::resolve_scenario_path(common.scenario));
    auv::dds::DomainParticipant participant(domain);
    auv::bridge::BridgeNode node(rc, bc, participant, opt);
    return node.run();
  });
}
