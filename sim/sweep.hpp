#pragma once
/// `auv-sim sweep`: a grid of offline runs (scenario × controller × allocation × FTC × thrust lag × seed) on all
/// cores, summarised as one row per run and as median and spread over the seeds.
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "auv/io/config.hpp"
#include "auv/io/run_folder.hpp"

namespace auv::sim {

/// How faults are tolerated: passively (the paper), or by allocating with an Ê from thruster telemetry or from
/// the vehicle's motion (issue 12).
enum class Ftc { kPassive, kTelemetry, kMotion };
/// FTC modes by name, as --ftc takes them.
inline constexpr std::array<EnumName<Ftc>, 3> kFtcNames{
    {{Ftc::kPassive, "passive"}, {Ftc::kTelemetry, "active"}, {Ftc::kMotion, "fdi"}}};
constexpr const auto& enum_names(Ftc) { return kFtcNames; }

/// One run of a sweep.
struct SweepCase {
  std::string scenario;                                          ///< name or FILE.yaml
  ControllerMode controller = ControllerMode::kApism;            ///< the law
  AllocationStrategy allocation = AllocationStrategy::kPseudoInverse;  ///< τ → u
  Ftc ftc = Ftc::kPassive;                                       ///< passive, or active from telemetry or motion
  std::optional<double> lag_s;  ///< first-order thrust lag of the plant (s); empty: the scenario's own
  std::uint64_t seed = 1;       ///< seed of the RBF initial weights and of the sensor noise
  std::optional<double> sensor_noise;  ///< σ of the plant's sensor noise; empty: the scenario's own
};

/// The grid: every combination of its values, in this order (the seed varies fastest).
struct SweepGrid {
  std::vector<std::string> scenarios{"healthy", "fault1", "fault2"};  ///< names or FILE.yaml
  std::vector<ControllerMode> controllers;         ///< empty: every mode
  std::vector<AllocationStrategy> allocations{AllocationStrategy::kPseudoInverse};  ///< strategies
  std::vector<Ftc> ftc{Ftc::kPassive};             ///< FTC modes
  std::vector<double> lags_s;                      ///< plant thrust lags (s); empty: each scenario's own
  std::vector<std::uint64_t> seeds{1, 2, 3};       ///< seeds of the RBF initial weights and the sensor noise
  std::optional<double> duration_s;                ///< empty: each scenario's own
  std::optional<double> sensor_noise;              ///< σ of every run's sensor noise; empty: each scenario's own
};

/// What one run gave: its summary, or why the configuration refused the combination.
struct SweepResult {
  SweepCase run;                           ///< the case
  std::optional<io::RunSummary> summary;   ///< empty when skipped
  std::string skipped;                     ///< the configuration's reason (file, key, why) when skipped
  double lag_s = 0.0;                      ///< the plant's thrust lag in the run (s; 0: none)
  double sensor_noise = 0.0;               ///< the plant's sensor noise σ in the run (0: none)
  double wall_s = 0.0;                     ///< the run's wall time (s)
};

/// Every case of the grid, seed fastest.
std::vector<SweepCase> expand(const SweepGrid& grid);

/// The configuration of one case (the scenario's, with the case's overrides), validated: throws
/// io::ConfigError for a combination the configuration refuses (e.g. active with apism-paper).
io::RunConfig case_config(const SweepCase& c, const std::optional<double>& duration_s);

/// Runs every case on `jobs` threads (in memory, no files); results in case order. on_done(k, n) is
/// called (from the worker threads, one at a time) after each run.
std::vector<SweepResult> run_sweep(const SweepGrid& grid, int jobs,
                                   const std::function<void(std::size_t, std::size_t)>& on_done = {});

/// sweep.csv: a header, then one row per case (null for a figure that does not exist).
std::string sweep_csv(const std::vector<SweepResult>& results);

/// sweep.md: one table row per (scenario, controller, allocation, FTC, lag, noise) with the median and the
/// [min, max] over the seeds of recovery, pose recovery, band held, RMS position and attitude and the motion
/// estimator's isolation, and the paper's figure beside.
std::string sweep_markdown(const std::vector<SweepResult>& results);

/// Median of the values (empty: none); even counts average the middle two.
std::optional<double> median(std::vector<double> v);

}  // namespace auv::sim
