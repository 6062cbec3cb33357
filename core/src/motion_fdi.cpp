#include "auv/core/motion_fdi.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/SVD>

#include "auv/core/angles.hpp"
#include "auv/core/covariance.hpp"
#include "auv/core/thruster_response.hpp"
#include "auv/core/thrusters.hpp"

namespace auv {

namespace {

/// Each command of u once a dead band of half-width d (N) has taken its share (after_dead_band).
Vec8 outside_dead_band(const Vec8& u, double d) {
  return u.unaryExpr([d](double x) { return after_dead_band(x, d); });
}

constexpr int kNu = 0;                 // ν's rows in x
constexpr int kE = kDof;               // e's rows
constexpr int kD = kDof + kThrusters;  // d's rows
constexpr int kTheta = kD + kDof;      // θ's rows
constexpr int kW = kTheta + kDof;      // w's row
constexpr int kC = kW + 1;             // c's row
constexpr double kMaxCommonFactor = 1.0;  // effectiveness is a loss: c is clamped at 1, as each ê is
constexpr int kN = MotionFdi::kStates;
constexpr double kHealthyNis = kDof;   // mean of a χ²₆ normalised innovation squared
constexpr double kSecondFrequencyRatio = 1.41421356237309515;  // √2: the two tones never share a period
constexpr double kThirdFrequencyRatio = 1.73205080756887719;   // √3: the felt yaw moment's tone
constexpr double kInitialEffectivenessSigma = 0.0;              // a new vehicle's thrusters are known to ±2 %
constexpr double kInitialForceSigmaN = 200.0;     // d before the first samples: ODIN's 125 N trim error and more
constexpr double kInitialMomentSigmaNm = 50.0;
constexpr double kVelocityProcessSigma = 1e-4;    // per step (m/s, rad/s): integration error of the prediction
constexpr double kAlarmBelow = 0.95;              // ê_i under this keeps the alarm on
constexpr double kShadowFrom = 0.75;  // the unarmed detector runs over the settling's last quarter
constexpr int kPredictionSubsteps = 10;           // Euler steps per control period in the prediction

/// One step of the CUSUM of the NIS excess (NIS − 6 − κ, floored at 0); true, with the statistic reset, when it
/// crosses h. The armed detector and the settling's unarmed one both step this way.
bool cusum_fires(double& cusum, double nis, const MotionFdiParams& p) {
  cusum = std::max(0.0, cusum + nis - kHealthyNis - p.cusum_drift);
  if (cusum <= p.cusum_threshold) return false;
  cusum = 0.0;
  return true;
}

}  // namespace

Vec8 felt_yaw_thrust(const Mat68& b, double moment_nm) { return pseudo_inverse(b).col(5) * moment_nm; }

double felt_peak_n(const Mat68& b, double moment_nm) { return felt_yaw_thrust(b, moment_nm).cwiseAbs().maxCoeff(); }

NullSpaceDither::NullSpaceDither(const Mat68& b, const DitherParams& params) : params_(params) {
  const Eigen::JacobiSVD<Mat68> svd(b, Eigen::ComputeFullV);
  basis_ = svd.matrixV().rightCols<2>();
  // The felt yaw moment: B⁺'s yaw column. Yaw has no restoring moment, and its tone leaves roll and pitch alone (felt
  // roll and pitch moments of 0.5 N·m broke the paper's rate band on fault1-robust: recovery 124 s against 8.5 s).
  felt_ = felt_yaw_thrust(b, params_.felt_yaw_moment_nm);
  // All tones may peak together: scale the null-space ones so the sum of every magnitude stays within A on every
  // thruster (issue 12's 10 N), the felt moment's share first.
  const Vec8 felt_peak = felt_.cwiseAbs();
  const Vec8 null_peak = basis_.cwiseAbs().rowwise().sum();
  double scale = 0.0;
  if (null_peak.maxCoeff() > 0.0) {
    scale = std::numeric_limits<double>::infinity();
    for (int i = 0; i < kThrusters; ++i)
      if (null_peak(i) > 0.0) scale = std::min(scale, std::max(0.0, params_.amplitude_n - felt_peak(i)) / null_peak(i));
  }
  basis_ *= scale;
}

Vec8 NullSpaceDither::at(double t) const {
  if (params_.amplitude_n <= 0.0 && params_.felt_yaw_moment_nm <= 0.0) return Vec8::Zero();
  const double w = 2.0 * kPi * params_.frequency_hz;
  Vec8 u = basis_.col(0) * std::sin(w * t) + basis_.col(1) * std::sin(kSecondFrequencyRatio * w * t);
  if (params_.felt_yaw_moment_nm > 0.0) u += felt_ * std::sin(kThirdFrequencyRatio * w * t);
  return u;
}

MotionFdi::MotionFdi(const RigidBodyParams& nominal, const Mat68& b, const MotionFdiParams& params)
    : nominal_(nominal), b_(b), params_(params) {
  m_inv_ = mass_matrix(nominal_).inverse();
  x_.segment<kThrusters>(kE).setOnes();
  x_(kC) = 1.0;
}

void MotionFdi::update(const VehicleState& z, const Vec8& u, double dt) {
  if (!z.eta.allFinite() || !z.nu.allFinite() || !u.allFinite() || !(dt > 0.0) || !std::isfinite(z.t)) {
    predicted_ = false;
    return;
  }
  const double r = params_.sensor_noise * params_.sensor_noise;
  bool fired = false;  // the detector fired at this sample
  if (!t0_) {
    t0_ = z.t;
    thrust_ = outside_dead_band(u, params_.thrust_dead_band_n);
    x_.segment<kDof>(kNu) = z.nu;
    p_.setZero();
    p_.block<kDof, kDof>(kNu, kNu).diagonal().setConstant(r);
    p_.block<kThrusters, kThrusters>(kE, kE).diagonal().setConstant(kInitialEffectivenessSigma *
                                                                     kInitialEffectivenessSigma);
    for (int i = 0; i < kDof; ++i) {
      const double s = i < 3 ? kInitialForceSigmaN : kInitialMomentSigmaNm;
      p_(kD + i, kD + i) = s * s;
      // θ on the rotational axes only: there ODIN's damping dominates its inertia, so the response to the dither's
      // moments is the damping's; a translational θ has nothing to pin it and wanders off (to −1 on a helix).
      const double th = i < 3 ? 0.0 : params_.damping_error_sigma;
      p_(kTheta + i, kTheta + i) = th * th;
    }
    p_(kW, kW) = params_.weight_error_sigma_n * params_.weight_error_sigma_n;
  } else if (!predicted_) {
    x_.segment<kDof>(kNu) = z.nu;  // after a gap: restart the prediction from the measurement
  } else {
    // Correct with the measured ν.
    const Vec6 innovation = z.nu - x_.segment<kDof>(kNu);
    Mat6 s = p_.block<kDof, kDof>(kNu, kNu);
    s.diagonal().array() += r;
    const Eigen::LLT<Mat6> llt(s);
    const Eigen::Matrix<double, kN, kDof> k = llt.solve(p_.block<kDof, kN>(kNu, 0)).transpose();
    x_ += k * innovation;
    p_ -= k * p_.block<kDof, kN>(kNu, 0);
    p_ = 0.5 * (p_ + p_.transpose()).eval();
    const double nis = innovation.dot(llt.solve(innovation));

    // Detection: the CUSUM of the NIS excess arms once the start-up transient has settled.
    const bool learning = z.t < learn_until_;
    const double since_start = z.t - *t0_;
    if (since_start < params_.settle_s && since_start >= kShadowFrom * params_.settle_s) {
      // The settling's last quarter runs the detector unarmed: it raises nothing and learns nothing. A model that
      // cannot explain the healthy vehicle (an unknown lag) makes it fire on many of these steps, and its estimate
      // is refused as the detector arms, before the allocation has acted on anything it learnt. (Earlier in the
      // settling the pull-in's transient misleads it even with the lag told: 0.42 of the second half's steps with
      // 0.2 s told, against 0.12 of the last quarter's.)
      ++settle_steps_;
      if (cusum_fires(settle_cusum_, nis, params_)) ++settle_fires_;
      out_.settle_fire_share = static_cast<double>(settle_fires_) / static_cast<double>(settle_steps_);
    }
    if (since_start >= params_.settle_s) {
      if (!armed_) {
        armed_ = true;
        if (params_.freeze_damping) {
          // θ is taken as calibrated from here on: the felt yaw moment's response is c / (1 + θ_r) (yaw is damping-
          // dominated at its tone), and with both free c trades against the damping along their ratio (measured with
          // an earlier variant, 2 N·m about each axis: a healthy run's ê ended at 0.982 with θ free, 0.995 frozen).
          p_.block<kDof, kN>(kTheta, 0).setZero();
          p_.block<kN, kDof>(0, kTheta).setZero();
        }
        if (out_.settle_fire_share > params_.settle_fire_share) out_.consistent = false;
      }
      if (cusum_fires(out_.cusum, nis, params_)) {
        fired = true;
        if (!learning) {
          p_.block<kThrusters, kThrusters>(kE, kE).diagonal().array() += params_.onset_variance;
          hold_until_ = z.t + params_.hold_s;
        }
        out_.last_detection_s = z.t;
        learn_until_ = z.t + params_.learn_window_s;
      }
    }
  }
  if (learning_ && !(z.t < learn_until_)) {
    // The window has closed: ê is taken as known until the next detection. Left correlated with d, it would go on
    // drifting with the model error a passive filter cannot tell from a uniform loss.
    p_.block<kThrusters, kN>(kE, 0).setZero();
    p_.block<kN, kThrusters>(0, kE).setZero();
  }
  learning_ = z.t < learn_until_;
  Vec8 e = x_.segment<kThrusters>(kE).cwiseMax(0.0).cwiseMin(1.0);
  x_.segment<kThrusters>(kE) = e;
  const double c = std::clamp(x_(kC), 0.0, kMaxCommonFactor);
  x_(kC) = c;

  // Predict to the next sample with the command held over dt, in kPredictionSubsteps Euler steps: ODIN's angular
  // damping over its inertia (230 / 4.6 ≈ 50 /s) is faster than a 10 ms control period, so one Euler step would
  // misjudge the response to a moment by a quarter. Along the way: T = ∂ν⁺/∂ν and S = ∂ν⁺/∂(force).
  const bool learning = learning_;
  const Vec6 d = x_.segment<kDof>(kD);
  const double h = dt / kPredictionSubsteps;
  // The thrust each thruster delivers follows its command with the thrusters' known first-order lag (none: at once).
  const double lag_gain = params_.thrust_lag_s > 0.0 ? 1.0 - std::exp(-h / params_.thrust_lag_s) : 1.0;
  const Mat6 h_m_inv = h * m_inv_;
  const Vec6 theta = x_.segment<kDof>(kTheta);
  const double w = x_(kW);
  // r(η) = −R(η)ᵀ e_z, ḡ's force rows per newton of net weight: a vehicle w heavier in water than the nominal model
  // has w·r(η) more of ḡ.
  const EulerTrig trig(z.eta);
  const Vec6 r_w = (Vec6() << trig.sth, -trig.cth * trig.sphi, -trig.cth * trig.cphi, 0.0, 0.0, 0.0).finished();
  Vec6 nu = x_.segment<kDof>(kNu);
  Mat6 t_nu = Mat6::Identity();
  Mat6 s_force = Mat6::Zero();
  Mat6 r_theta = Mat6::Zero();
  Mat68 s_e = Mat68::Zero();  // ∂ν⁺/∂e
  Vec6 s_c = Vec6::Zero();    // ∂ν⁺/∂c
  const Vec8 ce = c * e;
  Vec6 s_w = Vec6::Zero();    // ∂ν⁺/∂w
  const Vec8 asked = outside_dead_band(u, params_.thrust_dead_band_n);
  const Mat68 h_m_inv_b = h_m_inv * b_;   // Δν per newton of each thruster over a substep: the same in all of them
  const Vec6 h_m_inv_r_w = h_m_inv * r_w;
  for (int j = 0; j < kPredictionSubsteps; ++j) {
    thrust_ += lag_gain * (asked - thrust_);
    // ∂(D̄(ν)ν)/∂ν_i = 2 d_quad |ν_i| + d_lin (C̄'s part is second order at ODIN's speeds).
    Vec6 dn;
    for (int i = 0; i < kDof; ++i) {
      const bool lin = i < 3;
      const double quad = lin ? nominal_.lin_quad_damping : nominal_.ang_quad_damping;
      dn(i) = (1.0 + theta(i)) * (2.0 * quad * std::abs(nu(i)) + (lin ? nominal_.lin_damping : nominal_.ang_damping));
    }
    const Mat6 g = Mat6::Identity() - h_m_inv * dn.asDiagonal();
    const Vec6 damping = damping_force(nominal_, nu);
    const Vec6 n = coriolis_force(nominal_, nu) + damping + theta.cwiseProduct(damping) +
                   restoring_force(nominal_, trig);
    const Mat68 hbu = h_m_inv_b * thrust_.asDiagonal();  // Δν per unit of each thruster's effectiveness
    nu += hbu * ce + h_m_inv * (d - n) - w * h_m_inv_r_w;
    t_nu = g * t_nu;
    s_force = g * s_force + h_m_inv;
    s_e = g * s_e + c * hbu;
    s_c = g * s_c + hbu * e;
    r_theta = g * r_theta - h_m_inv * damping.asDiagonal();
    s_w = g * s_w - h_m_inv_r_w;
  }
  x_.segment<kDof>(kNu) = nu;
  // P ← F P Fᵀ, where F is the identity but for ν's rows F_ν = [T S] (the other states keep their values over a
  // prediction): an eighth of the dense product's work, on the control thread in --active --fdi.
  static_assert(kNu == 0, "ν leads x");
  Eigen::Matrix<double, kDof, kN> f_nu;
  f_nu.block<kDof, kDof>(0, kNu) = t_nu;
  f_nu.block<kDof, kThrusters>(0, kE) = s_e;
  f_nu.block<kDof, kDof>(0, kD) = s_force;
  f_nu.block<kDof, kDof>(0, kTheta) = r_theta;
  f_nu.block<kDof, 1>(0, kW) = s_w;
  f_nu.block<kDof, 1>(0, kC) = s_c;
  predict_leading_rows(p_, f_nu);
  p_.block<kDof, kDof>(kNu, kNu).diagonal().array() += kVelocityProcessSigma * kVelocityProcessSigma;
  // Outside a window ê does not move at all: a filter that learns all the time drifts with the model error
  // (measured: a healthy run's ê sank to 0.93 in 100 s with a walk of 0.003/√s).
  if (learning) p_.block<kThrusters, kThrusters>(kE, kE).diagonal().array() += params_.learn_rate * params_.learn_rate * dt;
  // The common factor walks once armed, outside the windows too: a uniform loss (fault2's ramp) has no onset to
  // detect, and the felt moment makes c observable where e's pattern is not.
  if (params_.common_rate > 0.0 && armed_) p_(kC, kC) += params_.common_rate * params_.common_rate * dt;
  if (z.t >= hold_until_) {
    const double qf = params_.disturbance_rate * params_.disturbance_rate * dt;
    const double qm = params_.disturbance_moment_rate * params_.disturbance_moment_rate * dt;
    p_.block<kDof, kDof>(kD, kD).diagonal() += (Vec6() << qf, qf, qf, qm, qm, qm).finished();
  }
  predicted_ = true;

  out_.effectiveness = ce.cwiseMin(1.0);
  out_.common_factor = c;
  out_.damping_error = x_.segment<kDof>(kTheta);
  out_.model_error = x_.segment<kDof>(kD);
  out_.weight_error_n = x_(kW);
  // σ of c·ê_i to first order: c² P_ee + ê² P_cc + 2 c ê P_ec.
  out_.sigma = (c * c * p_.block<kThrusters, kThrusters>(kE, kE).diagonal() + p_(kC, kC) * e.cwiseAbs2() +
                2.0 * c * e.cwiseProduct(p_.block<kThrusters, 1>(kE, kC)))
                   .cwiseMax(0.0)
                   .cwiseSqrt();
  out_.alarm = learning || (out_.effectiveness.array() < kAlarmBelow).any();
  // The consistency guard: a detector that keeps firing says the model cannot explain the motion, whatever ê. It
  // latches: released, the allocation would act on ê again, break the motion and trip it again (measured: with an
  // unknown 0.2 s lag it flipped five times in 150 s and ended at 0.2 m of error).
  out_.fire_rate += ((fired ? 1.0 : 0.0) - out_.fire_rate) * (1.0 - std::exp(-dt / kFireRateTimeConstantS));
  if (out_.fire_rate > params_.inconsistent_fire_share) out_.consistent = false;
}

void FdiScorer::add(double t, const FdiEstimate& est, const Vec8& truth) {
  m_.final_estimate = est.effectiveness;
  m_.settle_fire_share = est.settle_fire_share;
  if (!est.consistent && !m_.inconsistent_s) m_.inconsistent_s = t;
  if (est.last_detection_s) {
    const double a = *est.last_detection_s;
    if (onset_ && a >= *onset_) {
      if (!m_.detection_time_s) m_.detection_time_s = a - *onset_;
    } else if (!m_.false_alarm_s) {
      m_.false_alarm_s = a;
    }
  }
  if (!onset_ || t < *onset_) return;
  const double err = (est.effectiveness - truth).cwiseAbs().maxCoeff();
  m_.max_error_after_onset = std::max(m_.max_error_after_onset.value_or(0.0), err);
  if (err > kIsolationTolerance) {
    good_since_.reset();
  } else if (!good_since_) {
    good_since_ = t;
    max_error_since_good_ = 0.0;
  }
  if (good_since_) max_error_since_good_ = std::max(max_error_since_good_, err);
  if (err > kIsolationTightTolerance) {
    tight_good_since_.reset();
  } else if (!tight_good_since_) {
    tight_good_since_ = t;
  }
}

FdiMetrics FdiScorer::finish() const {
  FdiMetrics m = m_;
  if (onset_ && good_since_) {
    m.isolation_time_s = *good_since_ - *onset_;
    m.max_error_after_isolation = max_error_since_good_;
  }
  if (onset_ && tight_good_since_) m.isolation_tight_time_s = *tight_good_since_ - *onset_;
  return m;
}

}  // namespace auv
