#include "run_results.hpp"

#include <cstdio>
#include <filesystem>
#include <limits>
#include <utility>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

namespace auv::monitor {

std::optional<io::TimeseriesRow> RowJoiner::make_row(const Pending& p) {
  if (!p.controller) return std::nullopt;  // no control step at this instant
  if (!p.state || !p.thruster) {
    ++incomplete_;
    return std::nullopt;
  }
  const dds::ControllerStatusSample& cs = *p.controller;
  const dds::ThrusterStatusSample& ts = *p.thruster;
  const VehicleState& measured = p.state->state;
  io::TimeseriesRow r;
  r.t = measured.t;
  r.eta_d = sample_reference(reference_, r.t).eta;
  r.eta = measured.eta;
  r.eta_err = cs.eta_err;
  r.nu = measured.nu;
  r.nu_err = cs.nu_err;
  // A noisy state: the row judges the vehicle as it really moved, as io::to_row does offline.
  if (ts.true_eta && ts.true_nu) io::judge_true_state(r, *ts.true_eta, *ts.true_nu, measured.nu, cs.nu_err);
  r.cmd = ts.commanded;
  // Ground truth comes only from an emulator; from a bridge the row says what is known: the
  // device's thrust estimate, and no effectiveness (NaN, never a made-up 1).
  const Vec8 unknown = Vec8::Constant(std::numeric_limits<double>::quiet_NaN());
  r.applied = ts.applied ? *ts.applied : ts.thrust ? *ts.thrust : unknown;
  r.effectiveness = ts.effectiveness ? *ts.effectiveness : unknown;
  r.beta_hat = cs.beta_hat;
  return r;
}

RunResults::RunResults(const io::RunConfig& config, std::string dir, Estimates estimates)
    : config_(config),
      dir_(std::move(dir)),
      partial_path_((std::filesystem::path(dir_) / "timeseries.csv.partial").string()),
      joiner_(config.scenario.reference) {
  std::filesystem::create_directories(dir_);
  csv_.emplace(partial_path_);
  if (config_.scenario.fdi.enabled && estimates == Estimates::kOwn) own_tracker_.emplace(config_.scenario);
}

void RunResults::add(const dds::StateSample& s) {
  joiner_.add(s, [&](const io::TimeseriesRow& r) { on_row(r); });
  feed_own_tracker(s);
}

void RunResults::add(const dds::CommandSample& c) { feed_own_tracker(c); }

void RunResults::add(const dds::ThrusterStatusSample& s) {
  joiner_.add(s, [&](const io::TimeseriesRow& r) { on_row(r); });
}

void RunResults::add(const dds::ControllerStatusSample& s) {
  joiner_.add(s, [&](const io::TimeseriesRow& r) { on_row(r); });
}

void RunResults::add(const dds::FaultSample& f) { faults_[f.event_id] = f.event; }

ScenarioConfig RunResults::recorded_scenario() const {
  ScenarioConfig c = config_.scenario;
  FaultSchedule sched;
  for (const auto& [id, e] : faults_) sched.add(e);
  c.faults = sched;
  return c;
}

void RunResults::add(const FdiUpdate& u) {
  if (own_tracker_) return;  // Estimates::kOwn: its own estimator's updates are scored, not a second stream
  on_update(u);
}

void RunResults::on_update(const FdiUpdate& u) {
  if (!config_.scenario.fdi.enabled) return;
  last_estimate_ = u.estimate;
  const std::int64_t key = time_key(u.t);
  if (const auto row = truths_.find(key); row != truths_.end()) {  // its row is written already
    score(row->second.first, u.estimate, row->second.second);
    return;
  }
  estimates_[key] = u.estimate;
  while (estimates_.size() > RowJoiner::kMaxPendingSteps) estimates_.erase(estimates_.begin());
}

void RunResults::score(double t, const FdiEstimate& est, const Vec8& truth) {
  if (!scorer_) {
    // The faults recorded so far, else the configuration's timeline (its events may be taken after the
    // first samples); an injection later may still move the onset (finish() says so).
    scored_onset_s_ = io::fault_onset(faults_.empty() ? config_.scenario : recorded_scenario());
    scorer_.emplace(scored_onset_s_);
  }
  scorer_->add(t, est, truth);
}

void RunResults::on_row(const io::TimeseriesRow& row) {
  if (error_) return;
  try {
    csv_->write(row);
  } catch (const std::exception& e) {
    error_ = e.what();
    spdlog::error("writing the run's rows failed: {}", e.what());
    return;
  }
  ++rows_;
  last_t_ = row.t;
  if (!config_.scenario.fdi.enabled) return;
  // The estimate of this step, scored against the truth of its row; one that comes later is scored then.
  const std::int64_t key = time_key(row.t);
  const bool truth = row.effectiveness.allFinite();  // a bridge reports none: nothing to score against
  if (const auto it = estimates_.find(key); truth && it != estimates_.end())
    score(row.t, it->second, row.effectiveness);
  estimates_.erase(estimates_.begin(), estimates_.upper_bound(key));
  if (truth) truths_[key] = {row.t, row.effectiveness};
  while (truths_.size() > RowJoiner::kMaxPendingSteps) truths_.erase(truths_.begin());
}

int RunResults::finish() {
  namespace fs = std::filesystem;
  joiner_.finish([&](const io::TimeseriesRow& r) { on_row(r); });
  try {
    if (csv_) csv_->close();
  } catch (const std::exception& e) {
    if (!error_) error_ = e.what();
  }
  csv_.reset();
  if (joiner_.incomplete() > 0)
    spdlog::warn("{} control steps lacked their state or thruster status and were left out", joiner_.incomplete());
  if (joiner_.late() > 0)
    spdlog::warn("{} samples came after their step was written and were left out of timeseries.csv", joiner_.late());
  if (error_) {
    spdlog::error("writing the run folder failed: {}", *error_);
    return 1;
  }
  try {
    if (rows_ == 0) {
      spdlog::error("nothing to write: no complete control step was recorded");
      fs::remove(partial_path_);
      return 1;
    }
    // Metrics come from what was recorded, faults included: the run as the vehicle lived it.
    io::RunConfig recorded = config_;
    recorded.scenario = recorded_scenario();
    recorded.scenario.duration_s = last_t_;
    io::write_run_config(dir_, recorded);  // config.yaml, and calibration.yaml when the plant emulates thrusters
    io::RunSummaryBuilder builder(recorded.scenario);
    io::for_each_timeseries_row(partial_path_, [&](const io::TimeseriesRow& r) { builder.add(r); });
    io::RunSummary summary = builder.finish();
    if (config_.scenario.fdi.enabled) {
      const std::optional<double> onset = io::fault_onset(recorded.scenario);
      if (scorer_ && scored_onset_s_ != onset)
        spdlog::warn("a fault came after the estimator was first scored: its figures count from the onset known "
                     "then ({}), not {}", scored_onset_s_ ? fmt::format("{} s", *scored_onset_s_) : "none",
                     onset ? fmt::format("{} s", *onset) : "none");
      summary.fdi = scorer_ ? scorer_->finish() : FdiScorer(onset).finish();
      if (!scorer_ && last_estimate_) summary.fdi->final_estimate = last_estimate_->effectiveness;
    }
    fs::rename(partial_path_, fs::path(dir_) / "timeseries.csv");
    io::write_text_file((fs::path(dir_) / "metrics.json").string(), io::to_json(summary));
    const auto& m = summary.metrics;
    auto opt = [](const std::optional<double>& v) { return v ? fmt::format("{:.4g}", *v) : std::string("null"); };
    spdlog::info("wrote {} rows; settle {} s, hold until {} s, recovery {} s, rms position {} m", rows_,
                 opt(m.settle_time_s), opt(m.hold_until_s), opt(m.recovery_time_s), opt(m.rms_position_error_m));
    return 0;
  } catch (const std::exception& e) {
    spdlog::error("writing the run folder failed: {}", e.what());
    return 1;
  }
}

}  // namespace auv::monitor
