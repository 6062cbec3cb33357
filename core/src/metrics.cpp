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

void MetricsAccumulator::Window::add(const MetricsSample& s) {
  for (int i = 0; i < 6; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    max_eta[ii] = std::max(max_eta[ii], std::abs(s.eta_err(i)));
    max_nu[ii] = std::max(max_nu[ii], std::abs(s.nu_err(i)));
  }
  sum_pos += s.eta_err.head<3>().squaredNorm();
  sum_att += s.eta_err.tail<3>().squaredNorm();
  ++count;
}

MetricsAccumulator::MetricsAccumulator(std::optional<double> onset, const MetricsParams& p) : onset_(onset), p_(p) {}

void MetricsAccumulator::add(const MetricsSample& s) {
  ++n_;
  t_last_ = s.t;
  beta_last_ = s.beta_hat;
  const bool pose = pose_in_band(s, p_);

  // Settle: the first in-band streak that lasts settle_hold_s; then the hold until it first breaks.
  if (!settle_t_) {
    if (!pose) {
      streak_t_.reset();
    } else {
      if (!streak_t_) {
        streak_t_ = s.t;
        settle_window_.reset();
      }
      settle_window_.add(s);
      if (s.t - *streak_t_ >= p_.settle_hold_s) {
        settle_t_ = streak_t_;
        hold_until_t_ = s.t;
        holding_ = true;
      }
    }
  } else {
    settle_window_.add(s);
    if (holding_) {
      if (pose)
        hold_until_t_ = s.t;
      else
        holding_ = false;
    }
  }

  // Recovery: both bands hold from the sample after the last violation to the end.
  if (onset_ && s.t >= *onset_) {
    seen_onset_ = true;
    if (!(pose && velocity_in_band(s, p_))) {
      broken_ = true;
      from_t_.reset();
      recovery_window_.reset();
    } else {
      if (!from_t_) from_t_ = s.t;
      recovery_window_.add(s);
    }
    if (!pose) {
      pose_broken_ = true;
      pose_from_t_.reset();
    } else if (!pose_from_t_) {
      pose_from_t_ = s.t;
    }
  }
  if (s.t >= p_.rms_fallback_start_s) fallback_window_.add(s);

  // Saturation share and the busiest thruster's sign changes.
  for (int i = 0; i < kThrusters; ++i) {
    if (std::abs(s.u_cmd(i)) >= p_.umax_n - 1e-9) ++saturated_;
    if (s.t < p_.chatter_after_s) continue;
    const double sg = s.u_cmd(i) > 0.0 ? 1.0 : (s.u_cmd(i) < 0.0 ? -1.0 : 0.0);
    const auto ii = static_cast<std::size_t>(i);
    if (sg != 0.0) {
      if (last_sign_[ii] != 0.0 && sg != last_sign_[ii]) ++changes_[ii];
      last_sign_[ii] = sg;
    }
  }
  if (s.t >= p_.chatter_after_s && t_first_chatter_ < 0.0) t_first_chatter_ = s.t;
}

RunMetrics MetricsAccumulator::result() const {
  RunMetrics m;
  if (n_ == 0) return m;
  if (settle_t_) {
    m.settle_time_s = settle_t_;
    m.hold_until_s = hold_until_t_;
  }

  const Window* after = nullptr;  // the "after recovery" window
  if (onset_) {
    if (!seen_onset_) {
      m.recovery_note = RecoveryNote::kFaultAfterEnd;  // no sample at or after the onset
    } else if (!broken_) {
      m.recovery_time_s = 0.0;
      after = &recovery_window_;
    } else if (from_t_) {
      m.recovery_time_s = *from_t_ - *onset_;
      after = &recovery_window_;
    }
    if (seen_onset_ && !pose_broken_)
      m.pose_recovery_time_s = 0.0;
    else if (pose_from_t_)
      m.pose_recovery_time_s = *pose_from_t_ - *onset_;
  } else if (settle_t_) {
    after = &settle_window_;
  }
  if (after) {
    m.max_abs_eta_error_after_recovery = after->max_eta;
    m.max_abs_nu_error_after_recovery = after->max_nu;
  }

  // RMS from settling (or the fallback start) to the end.
  const Window& rms = settle_t_ ? settle_window_ : fallback_window_;
  if (rms.count > 0) {
    m.rms_position_error_m = std::sqrt(rms.sum_pos / static_cast<double>(rms.count));
    m.rms_attitude_error_rad = std::sqrt(rms.sum_att / static_cast<double>(rms.count));
  }

  m.saturation_fraction = static_cast<double>(saturated_) / static_cast<double>(n_ * kThrusters);
  const double span = t_first_chatter_ >= 0.0 ? t_last_ - t_first_chatter_ : 0.0;
  int busiest = 0;
  for (int c : changes_) busiest = std::max(busiest, c);
  m.chatter_sign_changes_per_s = span > 0.0 ? busiest / span : 0.0;
  m.beta_hat_end = beta_last_;
  return m;
}

RunMetrics compute_metrics(const std::vector<MetricsSample>& x, std::optional<double> onset,
                           const MetricsParams& p) {
  MetricsAccumulator acc(onset, p);
  for (const auto& s : x) acc.add(s);
  return acc.result();
}

std::optional<Divergence> check_divergence(double t, const Vec6& eta, const Vec6& nu, const DivergenceBounds& b) {
  for (int i = 0; i < 6; ++i)
    if (!std::isfinite(eta(i))) return Divergence{t, true, false, i, eta(i), 0.0};
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(nu(i))) return Divergence{t, true, true, i, nu(i), 0.0};
    if (std::abs(nu(i)) > b.max_abs_nu) return Divergence{t, false, true, i, nu(i), b.max_abs_nu};
  }
  return std::nullopt;
}

}  // namespace auv
