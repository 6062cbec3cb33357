// loop_rtt: the stack's state → command round trip over DDS, against a real auv-controller
// --mode lockstep. It plays the plant's part with the plant's own topics, QoS and wait (yield-poll,
// then the waitset), and times each VehicleState write to the receipt of the ThrusterCommand that
// answers it (state_seq). Between samples it integrates the true plant for one control period with
// that command (outside the timed part), so the controller computes on a real closed loop.
// Prints (and with --json writes) p50/p90/p99/max in µs and the VehicleState sample size, the
// payload bench/run.sh gives `ddsperf ping size`. A benchmark: no pass/fail threshold.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "auv/core/plant.hpp"
#include "auv/core/scenario.hpp"
#include "auv/dds/conversion.hpp"
#include "auv/dds/dds.hpp"
#include "auv/dds/take_valid.hpp"
#include "auv/io/cli.hpp"
#include "auv/io/config.hpp"
#include "auv/io/run_checked.hpp"
#include "auv/node/realtime.hpp"
#include "auv/node/runtime.hpp"

namespace {

using std::chrono::nanoseconds;

constexpr dds_attach_t kCommandToken = 1;

/// What the command line asks.
struct Options {
  long samples = 20000;         ///< timed round trips
  long warmup = 500;            ///< round trips before timing (discovery, caches)
  double timeout_s = 1.0;       ///< bound on one wait for a command (s)
  double startup_timeout_s = 30.0;  ///< bound on the wait for the controller (s)
  std::string json;             ///< output file ("" = stdout only)
};

/// The q-quantile (0..1) of sorted values (nearest rank).
double quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return std::nan("");
  const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size())));
  return sorted[std::min(sorted.size() - 1, i == 0 ? 0 : i - 1)];
}

int run(const auv::io::RunConfig& rc, int domain, const Options& opt) {
  namespace dds = auv::dds;
  // As the lockstep plant does: every thread on the CPU the controller shares (stack.lockstep_cpu).
  (void)auv::node::share_lockstep_cpu(rc.stack.lockstep_cpu, domain);
  dds::DomainParticipant participant(domain);
  const dds::StackProfiles qos(rc, true);  // lockstep: the profiles the lockstep plant uses
  dds::Topic<auv_msgs_VehicleState> state_topic(participant, dds::kVehicleStateTopic);
  dds::Topic<auv_msgs_ThrusterCommand> command_topic(participant, dds::kThrusterCommandTopic);
  dds::DataWriter<auv_msgs_VehicleState> state_writer(participant, state_topic,
                                                      dds::recorded_writer_qos(qos.state, qos.recorder_backpressure));
  dds::DataReader<auv_msgs_ThrusterCommand> command_reader(participant, command_topic, qos.command);
  dds::WaitSet waitset(participant);
  waitset.attach_status(command_reader, DDS_DATA_AVAILABLE_STATUS, kCommandToken);

  const std::int64_t give_up = auv::node::monotonic_ns() + dds::from_seconds(opt.startup_timeout_s).count();
  while (dds::matched_peers(state_writer, true) < 1 || dds::matched_peers(command_reader, false) < 1) {
    if (auv::node::stop_requested()) return 130;
    if (auv::node::monotonic_ns() > give_up) {
      spdlog::error("no controller (state reader and command writer) within {:.0f} s on domain {}",
                    opt.startup_timeout_s, domain);
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }

  const auv::ScenarioConfig& sc = rc.scenario;
  auv::PlantSimulator plant(auv::true_plant_model(sc), sc.plant.initial, auv::FaultSchedule{});
  const int substeps = static_cast<int>(std::lround(sc.plant_rate_hz / sc.controller_rate_hz));
  const double h = 1.0 / sc.plant_rate_hz;
  const std::int64_t wait_ns = dds::from_seconds(opt.timeout_s).count();
  std::vector<double> rtt_us;
  rtt_us.reserve(static_cast<std::size_t>(opt.samples));
  std::uint64_t seq = 0;
  long timeouts = 0;
  std::uint64_t rejected = 0;
  auv::node::RateLimiter reject_log;
  const std::int64_t wall0 = auv::node::monotonic_ns();
  for (long k = 0; k < opt.warmup + opt.samples && !auv::node::stop_requested(); ++k) {
    const auto msg = dds::to_msg(plant.state(), rc.stack.vehicle_id, ++seq, auv::node::wall_ns(),
                                 static_cast<std::uint32_t>(rc.stack.state_source_id));
    const std::int64_t sent = auv::node::monotonic_ns();
    if (const dds_return_t w = state_writer.write(msg); w != DDS_RETCODE_OK) {
      spdlog::error("VehicleState write failed: {}", dds_strretcode(w));
      return 1;
    }
    std::optional<auv::Vec8> command;
    std::int64_t received = 0;
    while (!command && !auv::node::stop_requested()) {
      dds::take_valid(
          command_reader,
          [&](const dds::CommandSample& c) {
            if (c.vehicle_id == rc.stack.vehicle_id && c.state_seq == seq) command = c.u;
          },
          dds::RejectCounter{rejected, reject_log, "thruster command"});
      const std::int64_t now = auv::node::monotonic_ns();
      if (command) {
        received = now;
        break;
      }
      if (now - sent >= wait_ns) break;
      if (now - sent < auv::node::kLockstepPollNs) {
        std::this_thread::yield();
        continue;
      }
      dds_attach_t token = 0;
      (void)waitset.wait(&token, 1, nanoseconds(std::min<std::int64_t>(wait_ns - (now - sent), 100'000'000)));
    }
    if (!command) {
      if (auv::node::stop_requested()) break;
      ++timeouts;
      spdlog::warn("no command answered state {} within {:.2f} s", seq, opt.timeout_s);
      if (timeouts >= 3) {
        spdlog::error("3 round trips lost: the controller is gone");
        return 1;
      }
      continue;
    }
    if (k >= opt.warmup) rtt_us.push_back(static_cast<double>(received - sent) * 1e-3);
    plant.set_command(*command);
    for (int s = 0; s < substeps; ++s) plant.step(h);
  }
  const double wall_s = static_cast<double>(auv::node::monotonic_ns() - wall0) * 1e-9;
  if (rtt_us.empty()) {
    spdlog::error("no round trip measured");
    return 1;
  }
  double mean = 0.0;
  for (double v : rtt_us) mean += v;
  mean /= static_cast<double>(rtt_us.size());
  std::sort(rtt_us.begin(), rtt_us.end());
  const auto j = fmt::format(
      "{{\"samples\": {}, \"warmup\": {}, \"timeouts\": {}, \"commands_rejected\": {}, \"state_sample_bytes\": {}, "
      "\"wall_s\": {:.3f}, \"rtt_us\": {{\"min\": {:.2f}, \"mean\": {:.2f}, \"p50\": {:.2f}, \"p90\": {:.2f}, "
      "\"p99\": {:.2f}, \"max\": {:.2f}}}}}",
      rtt_us.size(), opt.warmup, timeouts, rejected, sizeof(auv_msgs_VehicleState), wall_s, rtt_us.front(), mean,
      quantile(rtt_us, 0.5), quantile(rtt_us, 0.9), quantile(rtt_us, 0.99), rtt_us.back());
  std::printf("%s\n", j.c_str());
  if (!opt.json.empty()) {
    std::ofstream f(opt.json);
    f << j << '\n';
    if (!f) {
      spdlog::error("{}: cannot write", opt.json);
      return 1;
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"loop_rtt: VehicleState → ThrusterCommand round trip against auv-controller --mode lockstep "
               "(plays the plant; start the controller on the same --domain and --scenario)"};
  auv::node::CommonOptions common;
  auv::node::add_common_options(app, common);
  Options opt;
  app.add_option("--samples", opt.samples, "timed round trips")->check(auv::io::cli::range(1, 1e8))->capture_default_str();
  app.add_option("--warmup", opt.warmup, "untimed round trips first")->check(auv::io::cli::range(0, 1e6))->capture_default_str();
  app.add_option("--timeout", opt.timeout_s, "bound on one wait for a command (s)")->check(auv::io::cli::positive())->capture_default_str();
  app.add_option("--startup-timeout", opt.startup_timeout_s, "bound on the wait for the controller (s)")
      ->check(auv::io::cli::positive())
      ->capture_default_str();
  app.add_option("--json", opt.json, "also write the figures to this file");
  bool sample_size = false;
  app.add_flag("--sample-size", sample_size, "print the VehicleState sample size (bytes, ddsperf's payload) and exit");
  if (const auto status = auv::io::cli::parse(app, argc, argv)) return *status;
  if (sample_size) {
    std::printf("%zu\n", sizeof(auv_msgs_VehicleState));
    return 0;
  }
  const int domain = auv::node::setup_process("loop_rtt", common);
  auv::node::install_signal_handlers();
  return auv::io::run_checked([&] { return run(auv::io::load_run_config(common.scenario), domain, opt); });
}
