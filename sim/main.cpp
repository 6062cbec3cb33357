// auv-sim: the offline closed-loop simulation of the paper's experiment, and an open-loop replay
// of the true plant for cross-checking the model against other implementations.
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "auv/io/cli.hpp"
#include "auv/io/run_checked.hpp"
#include "offline_run.hpp"

namespace {

/// Exit status of a run that stopped because its state diverged (its files are written, with
/// "valid": false in metrics.json). 2 is bad input, 1 any other failure (io::run_checked).
constexpr int kExitDiverged = 3;

std::string fmt_opt(const std::optional<double>& v, const char* unit) {
  return v ? fmt::format("{:.4g} {}", *v, unit) : std::string("never");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"auv-sim: offline simulation of APISM-FTC on the ODIN AUV (no DDS)"};
  app.require_subcommand(1);
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")->capture_default_str();

  auto* run = app.add_subcommand("run", "Closed-loop run of a scenario; writes a run folder (exit 3: the state diverged)");
  std::string scenario = "fault1", controller, allocation, out_dir;
  double duration = 0.0, rate = 0.0;
  bool quiet = false, active = false;
  run->add_option("--scenario", scenario, "healthy | fault1 | fault2 | stuck | dead | bias | intermittent | FILE.yaml")
      ->capture_default_str();
  run->add_option("--controller", controller, "apism (default, with the project's reaching term) | apism-paper")
      ->check(CLI::IsMember({"apism", "apism-paper"}));
  run->add_option("--allocation", allocation, "pseudo_inverse (the paper's B⁺) | minmax (project)")
      ->check(CLI::IsMember({"pseudo_inverse", "minmax"}));
  run->add_option("--out", out_dir, "run folder to write")->required();
  run->add_option("--duration", duration, "simulated seconds (default: the scenario's, 150 s)")->check(auv::io::cli::positive());
  run->add_option("--rate", rate, "controller rate in Hz (default 100; the plant runs at 1 kHz)")
      ->check(auv::io::cli::range(1.0, 1000.0));
  run->add_flag("--quiet", quiet, "no progress lines");
  run->add_flag("--active", active, "[project] active FTC: allocate with (BÊ)⁺, Ê estimated from thruster telemetry");

  auto* replay = app.add_subcommand("replay", "Open-loop replay of a thrust table through the default true plant");
  std::string thrust_csv, replay_out, replay_scenario = "healthy";
  double replay_max_duration = auv::sim::kReplayDefaultMaxDurationS;
  replay->add_option("--thrust", thrust_csv,
                     "input CSV (zero-order hold): a thrust table t,u1,…,u8 (s, N), or a run folder's timeseries.csv "
                     "(its t and cmd1..cmd8)")
      ->required()
      ->check(CLI::ExistingFile);
  replay->add_option("--max-duration", replay_max_duration, "refuse input whose times go beyond this (s)")
      ->check(auv::io::cli::range(0.0, auv::sim::kReplayMaxDurationS))
      ->capture_default_str();
  replay->add_option("--out", replay_out, "output CSV: t,x,y,z,phi,theta,psi,u,v,w,p,q,r per plant step")->required();
  replay->add_option("--scenario", replay_scenario, "configuration whose plant is used (faults ignored)")->capture_default_str();

  auto* check = app.add_subcommand("check", "Validate a configuration (with overrides) and write it fully resolved");
  std::string check_scenario = "fault1", check_write, check_controller, check_allocation;
  bool check_active = false;
  double check_duration = 0.0, check_rate = 0.0;
  check->add_option("--scenario", check_scenario, "scenario name or FILE.yaml")->capture_default_str();
  check->add_option("--controller", check_controller, "apism | apism-paper")->check(CLI::IsMember({"apism", "apism-paper"}));
  check->add_option("--allocation", check_allocation, "pseudo_inverse | minmax")
      ->check(CLI::IsMember({"pseudo_inverse", "minmax"}));
  check->add_option("--duration", check_duration, "simulated seconds")->check(auv::io::cli::positive());
  check->add_option("--rate", check_rate, "controller rate (Hz)")->check(auv::io::cli::range(1.0, 1000.0));
  check->add_option("--write", check_write, "write the resolved configuration to this file");
  check->add_flag("--active", check_active, "[project] active FTC (allocation with Ê)");

  if (const auto status = auv::io::cli::parse(app, argc, argv)) return *status;
  // Logs go to stderr: stdout carries only results ("run folder: …", check's summary line).
  spdlog::set_default_logger(spdlog::stderr_color_mt("auv-sim"));
  spdlog::set_level(spdlog::level::from_str(log_level));

  return auv::io::run_checked([&] {
    if (*check) {
      auv::io::RunConfig rc = auv::io::load_run_config(check_scenario);
      if (!check_controller.empty())
        rc.scenario.controller.mode =
            check_controller == "apism-paper" ? auv::ControllerMode::kApismPaper : auv::ControllerMode::kApism;
      if (!check_allocation.empty())
        rc.scenario.allocation =
            check_allocation == "minmax" ? auv::AllocationStrategy::kMinMax : auv::AllocationStrategy::kPseudoInverse;
      if (check_duration > 0.0) rc.scenario.duration_s = check_duration;
      if (check_rate > 0.0) rc.scenario.controller_rate_hz = check_rate;
      if (check_active) rc.scenario.controller.active_allocation = true;
      auv::io::validate(rc, rc.source + " (with command-line overrides)");
      if (!check_write.empty()) auv::io::write_text_file(check_write, auv::io::to_yaml(rc));
      // One machine-readable line for scripts.
      std::printf("ok scenario=%s duration_s=%g faults=%d controller=%s allocation=%s active=%d\n",
                  rc.scenario.name.c_str(), rc.scenario.duration_s, rc.scenario.faults.size(),
                  auv::to_string(rc.scenario.controller.mode), auv::to_string(rc.scenario.allocation),
                  rc.scenario.controller.active_allocation ? 1 : 0);
      return 0;
    }
    if (*run) {
      auv::io::RunConfig rc = auv::io::load_run_config(scenario);
      if (!controller.empty())
        rc.scenario.controller.mode =
            controller == "apism-paper" ? auv::ControllerMode::kApismPaper : auv::ControllerMode::kApism;
      if (!allocation.empty())
        rc.scenario.allocation =
            allocation == "minmax" ? auv::AllocationStrategy::kMinMax : auv::AllocationStrategy::kPseudoInverse;
      if (duration > 0.0) rc.scenario.duration_s = duration;
      if (rate > 0.0) rc.scenario.controller_rate_hz = rate;
      if (active) rc.scenario.controller.active_allocation = true;
      auv::io::validate(rc, rc.source + " (with command-line overrides)");
      spdlog::info("running {} with {} ({}), {:.0f} s at {:.0f} Hz", rc.scenario.name,
                   auv::to_string(rc.scenario.controller.mode), auv::to_string(rc.scenario.allocation),
                   rc.scenario.duration_s, rc.scenario.controller_rate_hz);
      const auv::io::RunSummary s = auv::sim::run_offline(rc, out_dir, !quiet);
      std::printf("run folder: %s\n", out_dir.c_str());
      if (s.failure) return kExitDiverged;  // already logged, with the reason and the time
      const auto& m = s.metrics;
      spdlog::info("settled {}, held until {}, recovery {}, rms position {}, attitude {}",
                   fmt_opt(m.settle_time_s, "s"), fmt_opt(m.hold_until_s, "s"), fmt_opt(m.recovery_time_s, "s"),
                   fmt_opt(m.rms_position_error_m, "m"), fmt_opt(m.rms_attitude_error_rad, "rad"));
      return 0;
    }
    auv::io::RunConfig rc = auv::io::load_run_config(replay_scenario);
    long rows = 0;
    try {
      rows = auv::sim::replay_open_loop(rc, thrust_csv, replay_out, replay_max_duration);
    } catch (const auv::sim::ReplayInputError& e) {
      spdlog::error("refused: {}", e.what());
      return auv::io::cli::kExitUsage;  // bad input, as a bad configuration
    }
    spdlog::info("replayed {} plant steps into {}", rows, replay_out);
    return 0;
  });
}
