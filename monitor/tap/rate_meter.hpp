#pragma once
/// Arrival-rate statistics over a sliding time window (auv-tap hz, in the manner of `ros2 topic hz`).
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>

namespace auv::tap {

/// Keeps the arrival times of the last window_ns and derives rate, period extremes and jitter from them.
class RateMeter {
 public:
  /// Statistics of the arrivals inside the window.
  struct Stats {
    std::size_t samples = 0;    ///< arrivals in the window
    double rate_hz = 0.0;       ///< (samples - 1) / (last - first)
    double min_period_s = 0.0;  ///< shortest gap between consecutive arrivals
    double max_period_s = 0.0;  ///< longest gap
    double jitter_s = 0.0;      ///< standard deviation of the gaps
  };

  /// Most arrivals kept whatever the window, so a flood cannot grow memory without bound.
  static constexpr std::size_t kMaxSamples = 100000;

  /// window_ns > 0.
  explicit RateMeter(std::int64_t window_ns) : window_ns_(window_ns) {}
  /// Records one arrival (ns, any monotonic-ish clock).
  void add(std::int64_t t_ns);
  /// Drops arrivals older than now_ns - window and returns the statistics; nullopt with fewer than 2 arrivals or
  /// a zero time span.
  std::optional<Stats> stats(std::int64_t now_ns);
  /// Arrivals recorded since construction.
  std::uint64_t total() const { return total_; }

 private:
  std::int64_t window_ns_;
  std::deque<std::int64_t> times_;
  std::uint64_t total_ = 0;
};

}  // namespace auv::tap
