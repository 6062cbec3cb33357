// auv-sim: the offline closed-loop simulation of the paper's experiment, and an open-loop replay
// of the true plant for cross-checking the model against other implementations.
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "auv/io/cli.hpp"
#include "auv/io/overrides.hpp"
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
  std::string scenario = "fault1", out_dir;
  auv::io::RunOverrides run_overrides;
  bool quiet = false;
  run->add_option("--scenario", scenario, "healthy | fault1 | fault2 | stuck | dead | bias | intermittent | FILE.yaml")
      ->capture_default_str();
  run->add_option("--out", out_dir, "run folder to write")->required();
  run_overrides.add_to(*run, auv::io::kOverrideAll);
  run->add_flag("--quiet", quiet, "no progress lines");
  bool no_recording = false;
  run->add_flag("--no-recording", no_recording, "skip run.mcap (the topics' recording): about 4x faster, for sweeps");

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
  std::string check_scenario = "fault1", check_write;
  auv::io::RunOverrides check_overrides;
  check->add_option("--scenario", check_scenario, "scenario name or FILE.yaml")->capture_default_str();
  check_overrides.add_to(*check, auv::io::kOverrideAll);
  check->add_option("--write", check_write, "write the resolved configuration to this file");

  if (const auto status = auv::io::cli::parse(app, argc, argv)) return *status;
  // Logs go to stderr: stdout carries only results ("run folder: …", check's summary line).
  spdlog::set_default_logger(spdlog::stderr_color_mt("auv-sim"));
  spdlog::set_level(spdlog::level::from_str(log_level));

  return auv::io::run_checked([&] {
    if (*check) {
      auv::io::RunConfig rc = auv::io::load_run_config(check_scenario);
      check_overrides.apply(rc);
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
      run_overrides.apply(rc);
      spdlog::info("running {} with {} ({}), {:.0f} s at {:.0f} Hz", rc.scenario.name,
                   auv::to_string(rc.scenario.controller.mode), auv::to_string(rc.scenario.allocation),
                   rc.scenario.duration_s, rc.scenario.controller_rate_hz);
      const auv::io::RunSummary s = auv::sim::run_offline(rc, out_dir, !quiet, !no_recording);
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
