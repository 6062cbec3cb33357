#include "rate_meter.hpp"

#include <algorithm>
#include <cmath>

namespace auv::tap {

void RateMeter::add(std::int64_t t_ns) {
  times_.push_back(t_ns);
  if (times_.size() > kMaxSamples) times_.pop_front();
  ++total_;
}

std::optional<RateMeter::Stats> RateMeter::stats(std::int64_t now_ns) {
  while (!times_.empty() && times_.front() < now_ns - window_ns_) times_.pop_front();
  if (times_.size() < 2) return std::nullopt;
  Stats s;
  s.samples = times_.size();
  const double span_s = static_cast<double>(times_.back() - times_.front()) / 1e9;
  // A burst with one timestamp (e.g. transient-local history delivered at once) has no rate.
  if (span_s <= 0.0) return std::nullopt;
  s.rate_hz = static_cast<double>(s.samples - 1) / span_s;
  // Welford over the gaps: one pass, numerically stable.
  double mean = 0.0, m2 = 0.0;
  s.min_period_s = INFINITY;
  s.max_period_s = -INFINITY;
  for (std::size_t i = 1; i < times_.size(); ++i) {
    const double gap = static_cast<double>(times_[i] - times_[i - 1]) / 1e9;
    const double d = gap - mean;
    mean += d / static_cast<double>(i);
    m2 += d * (gap - mean);
    s.min_period_s = std::min(s.min_period_s, gap);
    s.max_period_s = std::max(s.max_period_s, gap);
  }
  const std::size_t gaps = times_.size() - 1;
  s.jitter_s = gaps > 1 ? std::sqrt(m2 / static_cast<double>(gaps - 1)) : 0.0;
  return s;
}

}  // namespace auv::tap
