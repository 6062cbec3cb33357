#include "run_results.hpp"

#include <filesystem>
#include <optional>
#include <vector>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "auv/io/run_folder.hpp"

namespace auv::monitor {

int write_run_results(const Recorder& recorder, const io::RunConfig& config, const std::string& dir) {
  namespace fs = std::filesystem;
  try {
    // Metrics come from what was recorded, faults included: the run as the vehicle lived it.
    io::RunConfig recorded = config;
    recorded.scenario.faults = recorder.fault_schedule();
    std::size_t incomplete = 0;
    const std::vector<io::TimeseriesRow> rows = recorder.rows(recorded.scenario.reference, &incomplete);
    if (incomplete > 0) spdlog::warn("{} control steps lacked their state or thruster status and were left out", incomplete);
    if (rows.empty()) {
      spdlog::error("nothing to write: no complete control step was recorded");
      return 1;
    }
    recorded.scenario.duration_s = rows.back().t;
    io::write_run_config(dir, recorded);  // config.yaml, and calibration.yaml when the plant emulates thrusters
    {
      io::TimeseriesWriter csv((fs::path(dir) / "timeseries.csv").string());
      for (const auto& r : rows) csv.write(r);
      csv.close();
    }
    const io::RunSummary summary = io::summarize_run(rows, recorded.scenario);
    io::write_text_file((fs::path(dir) / "metrics.json").string(), io::to_json(summary));
    const auto& m = summary.metrics;
    auto opt = [](const std::optional<double>& v) { return v ? fmt::format("{:.4g}", *v) : std::string("null"); };
    spdlog::info("wrote {} rows; settle {} s, hold until {} s, recovery {} s, rms position {} m", rows.size(),
                 opt(m.settle_time_s), opt(m.hold_until_s), opt(m.recovery_time_s), opt(m.rms_position_error_m));
    return 0;
  } catch (const std::exception& e) {
    spdlog::error("writing the run folder failed: {}", e.what());
    return 1;
  }
}


}  // namespace auv::monitor
