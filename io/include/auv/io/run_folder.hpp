#pragma once
/// The run folder (docs/run-folder.md): timeseries.csv, metrics.json and config.yaml, written the
/// same way by the offline simulator and by the stack's monitor.
#include <cstdio>
#include <optional>
#include <functional>
#include <string>
#include <vector>

#include "auv/core/metrics.hpp"
#include "auv/core/simulation.hpp"
#include "auv/io/config.hpp"

namespace auv::io {

/// One row of timeseries.csv (one controller step).
struct TimeseriesRow {
  double t = 0.0;                     ///< simulated time (s)
  Vec6 eta = Vec6::Zero();            ///< η (NED)
  Vec6 eta_d = Vec6::Zero();          ///< ηd
  Vec6 eta_err = Vec6::Zero();        ///< η̃
  Vec6 nu = Vec6::Zero();             ///< ν (body)
  Vec6 nu_err = Vec6::Zero();         ///< ν̃ (13)
  Vec8 cmd = Vec8::Zero();            ///< commanded thrust (N)
  Vec8 applied = Vec8::Zero();        ///< delivered thrust (N)
  Vec8 effectiveness = Vec8::Ones();  ///< eᵢ
  double beta_hat = 0.0;              ///< β̂
};

/// The row of one offline simulation step.
TimeseriesRow to_row(const StepRecord& rec);

/// Makes row judge the true state (η, ν) where the controller measured a noisy one (measured ν, its ν̃ = nu_err):
/// η̃ against row.eta_d, ν̃ shifted by the measurement's error. Offline (to_row) and the stack's monitor alike.
void judge_true_state(TimeseriesRow& row, const Vec6& true_eta, const Vec6& true_nu, const Vec6& measured_nu,
                      const Vec6& nu_err);

/// Appends [","]x in the shortest form that reads back to the same double.
void append_csv_number(std::string& buffer, double x, bool comma = true);

/// The header line of timeseries.csv (no newline).
std::string timeseries_header();

/// Streams rows into timeseries.csv with shortest round-trip doubles.
class TimeseriesWriter {
 public:
  /// Opens (truncates) the file and writes the header; throws std::runtime_error on failure.
  explicit TimeseriesWriter(const std::string& path);
  ~TimeseriesWriter();
  TimeseriesWriter(const TimeseriesWriter&) = delete;
  TimeseriesWriter& operator=(const TimeseriesWriter&) = delete;
  /// Appends one row.
  void write(const TimeseriesRow& row);
  /// Flushes and closes; throws std::runtime_error when the data did not reach the disk.
  void close();

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
  std::string buf_;
};

/// Reads a timeseries.csv back (tests and comparisons); throws std::runtime_error naming the line.
std::vector<TimeseriesRow> read_timeseries(const std::string& path);
/// Reads a timeseries.csv row by row into on_row, in constant memory; throws as read_timeseries.
void for_each_timeseries_row(const std::string& path, const std::function<void(const TimeseriesRow&)>& on_row);

/// What metrics.json holds: the spec §5 figures plus the run's identity and allocation limits.
struct RunSummary {
  std::string scenario;                     ///< scenario name
  std::string controller;                   ///< controller mode name
  std::string allocation;                   ///< allocation strategy name
  double duration_s = 0.0;                  ///< last sample's time (s)
  std::optional<double> fault_onset_s;      ///< first fault onset, if any
  double epsilon = 0.01;                    ///< the pose band
  RunMetrics metrics;                       ///< spec §5
  std::optional<double> limit_pseudo_inverse_s;  ///< physical limit with B⁺ (null: none in the run)
  std::optional<double> limit_minmax_s;          ///< physical limit with min-max allocation
  std::optional<Divergence> failure;  ///< the run diverged at this sample: metrics are null, "valid": false
  std::optional<FdiMetrics> fdi;      ///< [project] the motion estimator's figures (fdi.enabled offline runs only)
};

/// The first fault's onset of a configuration (s); empty: no fault.
std::optional<double> fault_onset(const ScenarioConfig& c);

/// Builds the RunSummary of rows fed one at a time, in time order, with bounded memory. The
/// offline run and the monitor (through summarize_run) share it, so both write the same file.
class RunSummaryBuilder {
 public:
  explicit RunSummaryBuilder(const ScenarioConfig& config);
  /// Adds the next row. The first row whose η or ν has diverged (check_divergence) ends the run:
  /// it is recorded as the failure, and it and every later row are ignored (returns false).
  bool add(const TimeseriesRow& row);
  /// The summary of the rows so far, with the allocation limits up to the last row's time.
  RunSummary finish() const;

 private:
  ScenarioConfig config_;
  MetricsAccumulator metrics_;
  std::optional<Divergence> failure_;
  std::optional<double> last_t_;
};

/// The RunSummary of an offline run fed its steps one at a time: the metrics of the vehicle's true state and,
/// when fdi is enabled, the motion estimator's score. auv-sim run, sweep and the tests share it.
class StepSummaryBuilder {
 public:
  explicit StepSummaryBuilder(const ScenarioConfig& config);
  /// Adds the next step (after the run has diverged its rows are ignored, as RunSummaryBuilder does).
  void add(const StepRecord& rec);
  /// The summary so far.
  RunSummary finish() const;

 private:
  RunSummaryBuilder rows_;
  FdiScorer fdi_;
  bool fdi_enabled_;
};

/// Metrics of recorded rows under a configuration (a RunSummaryBuilder fed every row).
RunSummary summarize_run(const std::vector<TimeseriesRow>& rows, const ScenarioConfig& config);

/// One line saying why a run failed, e.g. "state not finite at t = 3.2 s: nu[2] (w) = nan".
std::string describe(const Divergence& d);

/// metrics.json text.
std::string to_json(const RunSummary& s);

/// Writes text to a file atomically (temp + rename); throws std::runtime_error on failure.
void write_text_file(const std::string& path, const std::string& text);

}  // namespace auv::io
