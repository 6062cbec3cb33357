#include "timing_figures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace auv::controller {

std::size_t DurationHistogram::index(std::uint64_t v) {
  if (v < static_cast<std::uint64_t>(kSub)) return static_cast<std::size_t>(v);
  const int e = 63 - __builtin_clzll(v);  // 2^e ≤ v < 2^(e+1), e ≥ kSubBits
  const int octave = std::min(e - kSubBits, kOctaves - 1);
  const std::uint64_t sub = octave == e - kSubBits ? (v >> (e - kSubBits)) - kSub : kSub - 1;
  return static_cast<std::size_t>(kSub + octave * kSub) + static_cast<std::size_t>(sub);
}

double DurationHistogram::middle(std::size_t i) {
  if (i < static_cast<std::size_t>(kSub)) return static_cast<double>(i);
  const std::size_t octave = (i - kSub) / kSub, sub = (i - kSub) % kSub;
  const double width = std::ldexp(1.0, static_cast<int>(octave));
  return (static_cast<double>(kSub + sub) + 0.5) * width - 0.5;  // the integers lo..lo+width−1
}

void DurationHistogram::add(std::int64_t ns) {
  const std::uint64_t v = ns > 0 ? static_cast<std::uint64_t>(ns) : 0;
  ++bins_[index(v)];
  ++n_;
  max_ = std::max(max_, static_cast<std::int64_t>(v));
}

double DurationHistogram::quantile_ns(double q) const {
  if (n_ == 0) return 0.0;
  const auto rank = static_cast<std::uint64_t>(std::max(1.0, std::ceil(q * static_cast<double>(n_))));
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < bins_.size(); ++i) {
    seen += bins_[i];
    if (seen >= rank) return std::min(middle(i), static_cast<double>(max_));
  }
  return static_cast<double>(max_);
}

void TimingFigures::add_period(std::int64_t period_ns) {
  const std::int64_t error = period_ns > nominal_ns_ ? period_ns - nominal_ns_ : nominal_ns_ - period_ns;
  period_error_.add(error);
  if (error > nominal_ns_) ++misses_;
}

void TimingFigures::add_state_used(std::uint64_t writer, std::uint64_t seq) {
  if (!any_state_ || writer != span_writer_) {
    if (any_state_) closed_seen_ += span_last_ - span_first_ + 1;
    any_state_ = true;
    span_writer_ = writer;
    span_first_ = span_last_ = seq;
    return;
  }
  span_last_ = std::max(span_last_, seq);
}

std::uint64_t TimingFigures::states_seen() const {
  return any_state_ ? closed_seen_ + span_last_ - span_first_ + 1 : 0;
}

double TimingFigures::states_answered_fraction() const {
  const std::uint64_t seen = states_seen();
  return seen ? static_cast<double>(answered_) / static_cast<double>(seen) : 0.0;
}

std::string TimingFigures::to_json() const {
  auto us = [](double ns) { return ns * 1e-3; };
  auto figures = [&](const DurationHistogram& h) {
    char b[160];
    std::snprintf(b, sizeof b, "{\"p50\": %.3f, \"p99\": %.3f, \"max\": %.3f}", us(h.quantile_ns(0.5)),
                  us(h.quantile_ns(0.99)), us(static_cast<double>(h.max_ns())));
    return std::string(b);
  };
  char tail[240];
  std::snprintf(tail, sizeof tail,
                ", \"misses\": %llu, \"states_seen\": %llu, \"states_answered\": %llu, "
                "\"states_answered_fraction\": %.6f}\n",
                static_cast<unsigned long long>(misses_), static_cast<unsigned long long>(states_seen()),
                static_cast<unsigned long long>(answered_), states_answered_fraction());
  return "{\"periods\": " + std::to_string(periods()) + ", \"period_error_us\": " + figures(period_error_) +
         ", \"compute_us\": " + figures(compute_) + tail;
}

}  // namespace auv::controller
