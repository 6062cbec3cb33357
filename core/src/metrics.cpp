#include "auv/core/metrics.hpp"

#include <cmath>

namespace auv {

bool pose_in_band(const MetricsSample& s, const MetricsParams& p) {
  return s.eta_err.allFinite() && s.eta_err.cwiseAbs().maxCoeff() <= p.epsilon;
}

bool velocity_in_band(const MetricsSample& s, const MetricsParams& p) {
  if (!s.nu_err.allFinite()) return false;
  for (int i = 0; i < 5; ++i)
    if (std::abs(s.nu_err(i)) > p.epsilon) return false;
  return std::abs(s.nu_err(5)) <= p.yaw_rate_band;
}

RunMetrics compute_metrics(const std::vector<MetricsSample>& x, std::optional<double> onset,
                           const MetricsParams& p) {
  RunMetrics m;
  if (x.empty()) return m;
  const std::size_t n = x.size();

  // Settle: the first in-band streak that lasts settle_hold_s.
  std::optional<std::size_t> streak;
  std::optional<std::size_t> settle_idx;
  for (std::size_t k = 0; k < n && !settle_idx; ++k) {
    if (!pose_in_band(x[k], p)) {
      streak.reset();
      continue;
    }
    if (!streak) streak = k;
    if (x[k].t - x[*streak].t >= p.settle_hold_s) settle_idx = streak;
  }
  if (settle_idx) {
    m.settle_time_s = x[*settle_idx].t;
    std::size_t k = *settle_idx;
    while (k + 1 < n && pose_in_band(x[k + 1], p)) ++k;
    m.hold_until_s = x[k].t;
  }

  // Recovery: the first sample from which both bands hold to the end.
  std::optional<std::size_t> from_idx;
  if (onset) {
    std::optional<std::size_t> last_break;
    for (std::size_t k = 0; k < n; ++k)
      if (x[k].t >= *onset && !(pose_in_band(x[k], p) && velocity_in_band(x[k], p))) last_break = k;
    if (!last_break) {
      m.recovery_time_s = 0.0;
      std::size_t k = 0;
      while (k < n && x[k].t < *onset) ++k;
      if (k < n) from_idx = k;
    } else if (*last_break + 1 < n) {
      from_idx = *last_break + 1;
      m.recovery_time_s = x[*from_idx].t - *onset;
    }
  } else if (settle_idx) {
    from_idx = settle_idx;
  }
  if (from_idx) {
    std::array<double, 6> me{}, mn{};
    for (std::size_t k = *from_idx; k < n; ++k)
      for (int i = 0; i < 6; ++i) {
        me[static_cast<std::size_t>(i)] = std::max(me[static_cast<std::size_t>(i)], std::abs(x[k].eta_err(i)));
        mn[static_cast<std::size_t>(i)] = std::max(mn[static_cast<std::size_t>(i)], std::abs(x[k].nu_err(i)));
      }
    m.max_abs_eta_error_after_recovery = me;
    m.max_abs_nu_error_after_recovery = mn;
  }

  // RMS from settling (or the fallback start) to the end.
  const double rms_start = m.settle_time_s ? *m.settle_time_s : p.rms_fallback_start_s;
  double sp = 0.0, sa = 0.0;
  std::size_t cnt = 0;
  for (const auto& s : x) {
    if (s.t < rms_start) continue;
    sp += s.eta_err.head<3>().squaredNorm();
    sa += s.eta_err.tail<3>().squaredNorm();
    ++cnt;
  }
  if (cnt > 0) {
    m.rms_position_error_m = std::sqrt(sp / static_cast<double>(cnt));
    m.rms_attitude_error_rad = std::sqrt(sa / static_cast<double>(cnt));
  }

  // Saturation share and the busiest thruster's sign changes.
  std::size_t sat = 0;
  std::array<int, kThrusters> changes{};
  std::array<double, kThrusters> last_sign{};
  double t_first = -1.0;
  for (const auto& s : x) {
    for (int i = 0; i < kThrusters; ++i) {
      if (std::abs(s.u_cmd(i)) >= p.umax_n - 1e-9) ++sat;
      if (s.t < p.chatter_after_s) continue;
      const double sg = s.u_cmd(i) > 0.0 ? 1.0 : (s.u_cmd(i) < 0.0 ? -1.0 : 0.0);
      const auto ii = static_cast<std::size_t>(i);
      if (sg != 0.0) {
        if (last_sign[ii] != 0.0 && sg != last_sign[ii]) ++changes[ii];
        last_sign[ii] = sg;
      }
    }
    if (s.t >= p.chatter_after_s && t_first < 0.0) t_first = s.t;
  }
  m.saturation_fraction = static_cast<double>(sat) / static_cast<double>(n * kThrusters);
  const double span = t_first >= 0.0 ? x.back().t - t_first : 0.0;
  int busiest = 0;
  for (int c : changes) busiest = std::max(busiest, c);
  m.chatter_sign_changes_per_s = span > 0.0 ? busiest / span : 0.0;
  m.beta_hat_end = x.back().beta_hat;
  return m;
}

}  // namespace auv
