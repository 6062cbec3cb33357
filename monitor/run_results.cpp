#include "run_results.hpp"

#include <filesystem>
#include <map>
#include <optional>
#include <vector>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "auv/io/run_folder.hpp"
#include "fdi_tracker.hpp"

namespace auv::monitor {
namespace {

/// The motion estimator's figures (metrics.json "fdi"): the recorded commands in the order they came, each
/// with the state it answers, through the estimator the monitor ran live, scored against the plant's true
/// effectiveness in the rows (a bridge reports none: then only the final estimate counts).
FdiMetrics score_fdi(const Recorder& recorder, const std::vector<io::TimeseriesRow>& rows, const ScenarioConfig& c) {
  std::map<std::uint64_t, const dds::StateSample*> state_by_seq;  // the newest of each seq (a restarted plant)
  for (const dds::StateSample& s : recorder.states()) state_by_seq[s.seq] = &s;
  std::map<std::int64_t, const io::TimeseriesRow*> row_at;
  for (const io::TimeseriesRow& r : rows) row_at.emplace(time_key(r.t), &r);
  FdiTracker tracker(c);
  FdiScorer scorer(io::fault_onset(c));
  bool scored = false;
  for (const dds::CommandSample& cmd : recorder.commands()) {
    const auto s = state_by_seq.find(cmd.state_seq);
    if (s == state_by_seq.end()) continue;
    (void)tracker.observe(*s->second);
    const std::optional<double> t = tracker.observe(cmd);
    if (!t) continue;
    const auto row = row_at.find(time_key(*t));
    if (row == row_at.end() || !row->second->effectiveness.allFinite()) continue;
    scorer.add(*t, *tracker.estimate(), row->second->effectiveness);
    scored = true;
  }
  FdiMetrics m = scorer.finish();
  if (!scored && tracker.estimate()) m.final_estimate = tracker.estimate()->effectiveness;
  return m;
}

}  // namespace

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
    io::RunSummary summary = io::summarize_run(rows, recorded.scenario);
    if (recorded.scenario.fdi.enabled) summary.fdi = score_fdi(recorder, rows, recorded.scenario);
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
