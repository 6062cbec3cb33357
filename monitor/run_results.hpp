#pragma once
/// The results of a recording, built while it is made: what the monitor writes at the stop, and what
/// `auv-tap export` writes from a run.mcap alone, by the same code. Memory stays bounded whatever
/// the run's length (a vehicle running for hours): each control step is joined, written and scored
/// as soon as every topic has moved past it, and nothing of it is kept.
#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include "auv/core/motion_fdi.hpp"
#include "auv/dds/conversion.hpp"
#include "auv/io/config.hpp"
#include "auv/io/run_folder.hpp"
#include "fdi_tracker.hpp"
#include "recorder.hpp"

namespace auv::monitor {

/// Joins controller status, state and thruster status by simulated time into timeseries rows (one per
/// control step), in time order, as the samples come. A step is complete once every topic has brought
/// a later one (samples of one writer come in order), or when more than kMaxPendingSteps are waiting.
/// Pure logic (no DDS, no files).
class RowJoiner {
 public:
  /// Steps held waiting for their parts before the oldest goes (complete or not): 40 s at 100 Hz.
  static constexpr std::size_t kMaxPendingSteps = 4096;

  /// The reference gives each row's ηd.
  explicit RowJoiner(const ReferenceParams& reference) : reference_(reference) {}
  /// Each sample: the newest of an instant wins (realtime may answer one state twice; the failsafe's zero-thrust
  /// steps are not control steps of the run and are left out). on_row(row) gets every step made complete.
  template <class OnRow>
  void add(const dds::StateSample& s, OnRow&& on_row) { put(time_key(s.state.t), &Pending::state, s, on_row); }
  template <class OnRow>
  void add(const dds::ThrusterStatusSample& s, OnRow&& on_row) { put(time_key(s.sim_time), &Pending::thruster, s, on_row); }
  template <class OnRow>
  void add(const dds::ControllerStatusSample& s, OnRow&& on_row) {
    if (!s.timing.zero_thrust_failsafe) put(time_key(s.sim_time), &Pending::controller, s, on_row);
  }
  /// Every step still waiting, in order (the end of the run).
  template <class OnRow>
  void finish(OnRow&& on_row) { emit_until(std::nullopt, on_row); }

  /// Control steps that lacked their state or thruster status and were left out.
  std::uint64_t incomplete() const { return incomplete_; }
  /// Samples of a step already written (a restarted plant's times, a controller status behind its step).
  std::uint64_t late() const { return late_; }
  /// Steps waiting now.
  std::size_t pending() const { return pending_.size(); }

 private:
  struct Pending {
    std::optional<dds::StateSample> state;
    std::optional<dds::ThrusterStatusSample> thruster;
    std::optional<dds::ControllerStatusSample> controller;
  };
  enum Topic { kState, kThruster, kController, kTopics };

  template <class Sample, class OnRow>
  void put(std::int64_t key, std::optional<Sample> Pending::*part, const Sample& s, OnRow& on_row) {
    if (last_emitted_ && key <= *last_emitted_) {
      ++late_;
      return;
    }
    pending_[key].*part = s;
    std::optional<std::int64_t>& newest = newest_[topic_of(part)];
    if (!newest || key > *newest) newest = key;
    // Every topic past a step: it is complete (or never will be).
    std::optional<std::int64_t> horizon;
    for (const auto& n : newest_) {
      if (!n) { horizon.reset(); break; }
      horizon = horizon ? std::min(*horizon, *n) : *n;
    }
    if (horizon) emit_until(horizon, on_row);
    while (pending_.size() > kMaxPendingSteps) emit_one(on_row);
  }
  static Topic topic_of(std::optional<dds::StateSample> Pending::*) { return kState; }
  static Topic topic_of(std::optional<dds::ThrusterStatusSample> Pending::*) { return kThruster; }
  static Topic topic_of(std::optional<dds::ControllerStatusSample> Pending::*) { return kController; }

  /// Emits the steps before `before` (all without it).
  template <class OnRow>
  void emit_until(std::optional<std::int64_t> before, OnRow& on_row) {
    while (!pending_.empty() && (!before || pending_.begin()->first < *before)) emit_one(on_row);
  }
  template <class OnRow>
  void emit_one(OnRow& on_row) {
    const auto it = pending_.begin();
    last_emitted_ = it->first;
    if (const std::optional<io::TimeseriesRow> row = make_row(it->second)) on_row(*row);
    pending_.erase(it);
  }
  /// The row of a step, when its controller status, state and thruster status are all there.
  std::optional<io::TimeseriesRow> make_row(const Pending& p);

  ReferenceParams reference_;
  std::map<std::int64_t, Pending> pending_;  // by time_key
  std::optional<std::int64_t> newest_[kTopics];
  std::optional<std::int64_t> last_emitted_;
  std::uint64_t incomplete_ = 0, late_ = 0;
};

/// One vehicle's run folder, written as the samples come: timeseries.csv (rows streamed into
/// timeseries.csv.partial, renamed at the end, so a killed monitor leaves no timeseries.csv), and at
/// finish() config.yaml (with the faults as recorded and the duration as run), its calibration and
/// metrics.json (the rows read back, under the faults as recorded; the motion estimator scored
/// against each row's true effectiveness). No method throws after construction: a write error is
/// logged once and makes finish() fail.
class RunResults {
 public:
  /// Where the motion estimates it scores (fdi.enabled) come from: its own estimator, fed the states and
  /// commands added, or the caller's (the monitor's live one), whose updates are added one by one.
  enum class Estimates { kOwn, kGiven };
  /// Creates dir and the partial timeseries file; throws std::runtime_error naming the file.
  RunResults(const io::RunConfig& config, std::string dir, Estimates estimates = Estimates::kOwn);
  RunResults(const RunResults&) = delete;
  RunResults& operator=(const RunResults&) = delete;
  void add(const dds::StateSample& s);              ///< a VehicleState sample
  void add(const dds::CommandSample& c);            ///< a ThrusterCommand sample (its own estimator's input)
  /// An update of the caller's estimator (Estimates::kGiven), scored against the truth of its step's row
  /// whichever comes first; ignored with kOwn, whose own updates are the ones scored.
  void add(const FdiUpdate& u);
  void add(const dds::ThrusterStatusSample& s);     ///< a ThrusterStatus sample
  void add(const dds::ControllerStatusSample& s);   ///< a ControllerStatus sample
  void add(const dds::FaultSample& f);              ///< a fault event (its latest content counts)
  /// Writes the rest. Returns 0, or 1 after logging why (nothing complete, a write failed).
  int finish();
  /// Rows written so far.
  std::uint64_t rows() const { return rows_; }

 private:
  void on_row(const io::TimeseriesRow& row);
  /// A state or command to the own estimator (Estimates::kOwn, fdi.enabled); its update, if it made one, scored.
  template <class Sample>
  void feed_own_tracker(const Sample& s) {
    if (own_tracker_)
      if (const std::optional<FdiUpdate> u = own_tracker_->observe(s)) on_update(*u);
  }
  /// Scores one update at its row (see add(FdiUpdate)).
  void on_update(const FdiUpdate& u);
  /// Adds one scored update (the scorer made with the onset known at the first).
  void score(double t, const FdiEstimate& est, const Vec8& truth);
  /// The scenario with the faults as recorded so far.
  ScenarioConfig recorded_scenario() const;

  io::RunConfig config_;
  std::string dir_;
  std::string partial_path_;
  std::optional<io::TimeseriesWriter> csv_;
  std::optional<std::string> error_;  // the first write error: finish() fails with it
  RowJoiner joiner_;
  std::map<int, FaultEvent> faults_;  // by event_id
  std::uint64_t rows_ = 0;
  double last_t_ = 0.0;
  // The motion estimator (--fdi, Estimates::kOwn): fed every state and command, each update scored at its row.
  std::optional<FdiTracker> own_tracker_;
  std::optional<FdiEstimate> last_estimate_;       // the newest update's, own or given (kGiven has no tracker)
  std::map<std::int64_t, FdiEstimate> estimates_;  // by time_key: waiting for their rows
  // The true effectiveness of the rows written lately, by time_key: an update whose command came after its
  // row was written (another topic, delivered later) is scored against it, in time order as before.
  std::map<std::int64_t, std::pair<double, Vec8>> truths_;
  std::optional<FdiScorer> scorer_;                // from the first scored update, with the onset known then
  std::optional<double> scored_onset_s_;
};

}  // namespace auv::monitor
