// auv-sim: the offline closed-loop simulation of the paper's experiment, and an open-loop replay
// of the true plant for cross-checking the model against other implementations.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "auv/io/cli.hpp"
#include "auv/io/overrides.hpp"
#include "auv/io/run_checked.hpp"
#include "offline_run.hpp"
#include "sweep.hpp"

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
  std::string scenario_list;
  for (const std::string& n : auv::io::scenario_names()) scenario_list += (scenario_list.empty() ? "" : " | ") + n;
  run->add_option("--scenario", scenario, "a name from " + auv::io::scenario_directory() + " (" + scenario_list +
                                              ") or FILE.yaml")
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

  auto* sweep = app.add_subcommand(
      "sweep", "A grid of offline runs on all cores: DIR/sweep.csv (a row per run) and DIR/sweep.md (median and "
               "spread over the seeds, the paper's figure beside)");
  auv::sim::SweepGrid grid;
  std::vector<std::string> sweep_controllers, sweep_allocations{"pseudo_inverse"}, sweep_ftc{"passive"};
  std::string sweep_out;
  double sweep_duration = 0.0;
  int sweep_jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  sweep->add_option("--out", sweep_out, "folder for sweep.csv and sweep.md")->required();
  sweep->add_option("--scenarios", grid.scenarios, "comma-separated names or FILE.yaml")->delimiter(',')->capture_default_str();
  sweep->add_option("--controllers", sweep_controllers, "comma-separated modes (default: all)")
      ->delimiter(',')
      ->check(CLI::IsMember(auv::enum_name_list<auv::ControllerMode>()));
  sweep->add_option("--allocations", sweep_allocations, "comma-separated strategies")
      ->delimiter(',')
      ->check(CLI::IsMember(auv::enum_name_list<auv::AllocationStrategy>()))
      ->capture_default_str();
  sweep->add_option("--ftc", sweep_ftc,
                    "comma-separated: passive, active (allocation with Ê from thruster telemetry), fdi (with Ê from "
                    "the motion alone)")
      ->delimiter(',')
      ->check(CLI::IsMember(auv::enum_name_list<auv::sim::Ftc>()))
      ->capture_default_str();
  double sweep_noise = -1.0;
  sweep->add_option("--sensor-noise", sweep_noise, "σ of every run's sensor noise (default: each scenario's own)")
      ->check(auv::io::cli::range(0.0, 1.0));
  sweep->add_option("--lags", grid.lags_s, "comma-separated plant thrust lags (s; default: each scenario's own)")
      ->delimiter(',')
      ->check(auv::io::cli::range(0.0, 5.0));
  sweep->add_option("--seeds", grid.seeds, "comma-separated seeds of the RBF initial weights and the sensor noise")
      ->delimiter(',')
      ->capture_default_str();
  sweep->add_option("--duration", sweep_duration, "simulated seconds of every run (default: each scenario's)")
      ->check(auv::io::cli::range(1.0, 86400.0));
  sweep->add_option("--jobs", sweep_jobs, "runs at once")->check(CLI::Range(1, 256))->capture_default_str();

  if (const auto status = auv::io::cli::parse(app, argc, argv)) return *status;
  // Logs go to stderr: stdout carries only results ("run folder: …", check's summary line).
  spdlog::set_default_logger(spdlog::stderr_color_mt("auv-sim"));
  spdlog::set_level(spdlog::level::from_str(log_level));

  return auv::io::run_checked([&] {
    if (*sweep) {
      grid.controllers.clear();
      for (const std::string& c : sweep_controllers) grid.controllers.push_back(*auv::enum_value<auv::ControllerMode>(c));
      grid.allocations.clear();
      for (const std::string& a : sweep_allocations)
        grid.allocations.push_back(*auv::enum_value<auv::AllocationStrategy>(a));
      grid.ftc.clear();
      for (const std::string& f : sweep_ftc) grid.ftc.push_back(*auv::enum_value<auv::sim::Ftc>(f));
      if (sweep_noise >= 0.0) grid.sensor_noise = sweep_noise;
      if (sweep_duration > 0.0) grid.duration_s = sweep_duration;
      // Every scenario is loaded (and so validated) before the first run: a bad name stops it at once (exit 2).
      for (const std::string& s : grid.scenarios) (void)auv::io::load_run_config(s);
      const std::size_t n = auv::sim::expand(grid).size();
      spdlog::info("sweep: {} runs on {} threads", n, sweep_jobs);
      std::size_t next_report = 0;
      const auto started = std::chrono::steady_clock::now();
      const auto results = auv::sim::run_sweep(grid, sweep_jobs, [&](std::size_t done, std::size_t total) {
        if (done * 10 >= next_report * total) {
          spdlog::info("progress: {} / {} runs", done, total);
          next_report = done * 10 / total + 1;
        }
      });
      std::size_t skipped = 0;
      for (const auto& r : results)
        if (!r.summary) {
          ++skipped;
          spdlog::warn("skipped {} {} {}: {}", r.run.scenario, auv::to_string(r.run.controller),
                       auv::enum_name(r.run.ftc), r.skipped);
        }
      std::filesystem::create_directories(sweep_out);
      auv::io::write_text_file((std::filesystem::path(sweep_out) / "sweep.csv").string(), auv::sim::sweep_csv(results));
      auv::io::write_text_file((std::filesystem::path(sweep_out) / "sweep.md").string(),
                               auv::sim::sweep_markdown(results));
      const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      std::printf("sweep: %zu runs, %zu skipped, in %.1f s on %d threads: %s/sweep.csv, %s/sweep.md\n",
                  results.size() - skipped, skipped, wall_s, sweep_jobs, sweep_out.c_str(), sweep_out.c_str());
      return 0;
    }
    if (*check) {
      auv::io::RunConfig rc = auv::io::load_run_config(check_scenario);
      check_overrides.apply(rc);
      auv::io::warn_thruster_knowledge(rc.scenario);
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
      auv::io::warn_thruster_knowledge(rc.scenario);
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
