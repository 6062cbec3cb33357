#pragma once
/// The controller's timing figures (`auv-controller --timing-out FILE`): period error, compute
/// time, misses and states answered, in fixed-size histograms (nothing allocates in a step). No
/// DDS, no clock: the loop and the node hand in durations.
#include <array>
#include <cstdint>
#include <string>

namespace auv::controller {

/// Non-negative durations (ns) in 32 bins per power of two: exact below 32 ns, within 1/64
/// (1.6 %) of the value above, up to 2^40 ns (18 min; longer ones land in the last bin).
class DurationHistogram {
 public:
  /// Adds one duration (ns; negative counts as 0).
  void add(std::int64_t ns);
  /// How many were added.
  std::uint64_t count() const { return n_; }
  /// The largest added (ns, exact); 0 when empty.
  std::int64_t max_ns() const { return max_; }
  /// The q-quantile (0 < q ≤ 1) in ns: the middle of the bin holding the ⌈q·n⌉-th smallest,
  /// never above max_ns(); 0 when empty.
  double quantile_ns(double q) const;

 private:
  static constexpr int kSubBits = 5;                   // 32 bins per octave
  static constexpr int kSub = 1 << kSubBits;
  static constexpr int kOctaves = 40 - kSubBits;       // octaves 2^5 .. 2^40 ns
  static std::size_t index(std::uint64_t v);
  static double middle(std::size_t i);
  std::array<std::uint64_t, kSub + kOctaves * kSub> bins_{};
  std::uint64_t n_ = 0;
  std::int64_t max_ = 0;
};

/// The figures of one run against the nominal control period.
class TimingFigures {
 public:
  /// nominal_period_ns: 1 / rates.controller_hz.
  explicit TimingFigures(std::int64_t nominal_period_ns) : nominal_ns_(nominal_period_ns) {}
  /// One period between law steps (ns): its error |p − nominal|; a miss when the error exceeds
  /// one nominal period.
  void add_period(std::int64_t period_ns);
  /// One law step's compute time (ns).
  void add_compute(std::int64_t ns) { compute_.add(ns); }
  /// A state the law ran on: the writer's seq span gives the states seen (gaps included: a state
  /// the reader overwrote or DDS lost was seen by no one, and counts as not answered).
  void add_state_used(std::uint64_t writer, std::uint64_t seq);
  /// A command answered a state `delay_ns` after the state's publication: answered when within
  /// one nominal period.
  void add_answer(std::int64_t delay_ns) { if (delay_ns <= nominal_ns_) ++answered_; }

  std::uint64_t periods() const { return period_error_.count(); }  ///< periods measured
  std::uint64_t misses() const { return misses_; }                  ///< periods with error > nominal
  std::uint64_t states_seen() const;                                ///< by seq span, per writer used
  std::uint64_t states_answered() const { return answered_; }       ///< within one period
  /// states_answered / states_seen (0 before any state).
  double states_answered_fraction() const;
  const DurationHistogram& period_error() const { return period_error_; }  ///< |p − nominal| (ns)
  const DurationHistogram& compute() const { return compute_; }            ///< compute time (ns)
  /// The one JSON object of --timing-out (µs figures; allocates: call at exit).
  std::string to_json() const;

 private:
  std::int64_t nominal_ns_;
  DurationHistogram period_error_, compute_;
  std::uint64_t misses_ = 0;
  std::uint64_t answered_ = 0;
  bool any_state_ = false;
  std::uint64_t span_writer_ = 0, span_first_ = 0, span_last_ = 0;  // the writer in use's seq span
  std::uint64_t closed_seen_ = 0;  // spans of the writers used before it
};

}  // namespace auv::controller
