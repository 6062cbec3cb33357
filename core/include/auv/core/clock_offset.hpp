#pragma once
/// How far another computer's wall clock is from ours, from one-way stamps alone. Each sample gives
/// d = (our wall clock at receipt) − (the writer's stamp) = latency − offset, where offset is how
/// far the writer's clock runs ahead of ours. The smallest d over a sliding window is the offset
/// (negated) plus the network's least latency: a lower bound that a queue, a stall or a burst can
/// only raise, never lower. No allocation; plain integers (ns).
#include <algorithm>
#include <cstdint>
#include <limits>
#include <optional>

namespace auv {

/// Sliding minimum of one-way delays over the last one to two blocks of samples.
class ClockOffsetEstimator {
 public:
  /// block_samples per block (the window is one to two blocks); min_samples before an estimate.
  ClockOffsetEstimator(int block_samples, int min_samples) : block_(block_samples), min_samples_(min_samples) {}

  /// Forgets everything (a new writer: possibly another computer, another clock).
  void reset() { *this = ClockOffsetEstimator(block_, min_samples_); }

  /// Adds one sample's d = receipt wall time − the writer's stamp (ns).
  void add(std::int64_t delay_ns) {
    current_min_ = std::min(current_min_, delay_ns);
    ++count_;
    if (++in_block_ >= block_) {
      previous_min_ = current_min_;
      current_min_ = kNone;
      in_block_ = 0;
    }
  }

  /// The smallest d in the window (ns); empty before min_samples samples.
  std::optional<std::int64_t> min_delay_ns() const {
    if (count_ < min_samples_) return std::nullopt;
    return std::min(previous_min_, current_min_);
  }

  /// How far the writer's clock runs ahead of ours, less the least latency (ns): −min d.
  std::optional<std::int64_t> offset_ns() const {
    const auto d = min_delay_ns();
    if (!d) return std::nullopt;
    return -*d;
  }

 private:
  static constexpr std::int64_t kNone = std::numeric_limits<std::int64_t>::max();
  int block_;
  int min_samples_;
  std::int64_t current_min_ = kNone;
  std::int64_t previous_min_ = kNone;
  int in_block_ = 0;
  std::int64_t count_ = 0;
};

}  // namespace auv
