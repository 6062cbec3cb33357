#include "auv/core/controller.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>

#include "auv/core/angles.hpp"
#include "auv/core/kinematics.hpp"
#include "auv/core/thrusters.hpp"

namespace auv {

Vec6 pose_error(const Vec6& eta, const Vec6& eta_d) {
  Vec6 e = eta - eta_d;
  for (int i = 3; i < 6; ++i) e(i) = wrap_angle(e(i));
  return e;
}

namespace {

/// ν_c (12) and its analytic derivative from one evaluation of the Euler-angle trigonometry.
struct VirtualVelocity {
  Vec6 nu_c;
  Vec6 nu_c_dot;
  Mat6 j;  ///< J(η) they were built with, kept for depth_first()
};

VirtualVelocity virtual_velocity_and_rate(const EulerTrig& trig, const Vec6& nu, const ReferenceSample& ref,
                                          const Vec6& eta_err, const Vec6& eta_err_int, const Vec6& k1,
                                          const Vec6& k2) {
  VirtualVelocity v;
  v.j = kinematics_matrix(trig);  // built where it is kept: the control step copies no matrix
  const Mat6& j = v.j;
  const Mat6 j_inv = kinematics_matrix_inverse(trig);
  const Mat6 j_dot = kinematics_matrix_derivative(trig, nu);
  // a = η̇d − K1η̃ − K2∫η̃, so ν_c = J⁻¹a (12)
  const Vec6 a = ref.eta_dot - k1.cwiseProduct(eta_err) - k2.cwiseProduct(eta_err_int);
  // ȧ = η̈d − K1(Jν − η̇d) − K2η̃, since dη̃/dt = Jν − η̇d
  const Vec6 a_dot = ref.eta_ddot - k1.cwiseProduct(j * nu - ref.eta_dot) - k2.cwiseProduct(eta_err);
  v.nu_c = j_inv * a;
  // d/dt(J⁻¹a) = −J⁻¹J̇J⁻¹a + J⁻¹ȧ
  v.nu_c_dot = j_inv * (a_dot - j_dot * v.nu_c);
  return v;
}

/// The least share of ż a heave velocity must have (cos θ cos φ, 60° of tilt) for heave to take up a lost surge's.
constexpr double kHeaveReachMin = 0.5;

/// Depth first, when the rank guard gave surge or sway up (mask(i) = 0): a lost velocity moves as it will, and on a
/// pitched or rolled vehicle it moves the depth (ż = J(2,0)u + J(2,1)v + J(2,2)w; along the helix θ ≈ −0.31 rad,
/// so ż gets −sin θ·u). Heave takes up what the lost velocities' departure from ν_c adds to ż, in ν_c(2); without
/// it only the depth error's feedback answers. Nothing changes with every axis kept.
void depth_first(const Vec6& nu, const Vec6& mask, VirtualVelocity& vc) {
  if (mask(2) == 0.0 || (mask(0) != 0.0 && mask(1) != 0.0)) return;
  const Mat6& j = vc.j;
  double dz = 0.0;
  for (int l = 0; l < 2; ++l)
    if (mask(l) == 0.0) dz += j(2, l) * (nu(l) - vc.nu_c(l));
  // Heave's share of ż is cos θ cos φ: beyond 60° of tilt it is too small to take anything up.
  if (std::abs(j(2, 2)) >= kHeaveReachMin) vc.nu_c(2) -= dz / j(2, 2);
}

}  // namespace

Vec6 virtual_velocity(const Vec6& eta, const ReferenceSample& ref, const Vec6& eta_err, const Vec6& eta_err_int,
                      const Vec6& k1, const Vec6& k2) {
  const Vec6 a = ref.eta_dot - k1.cwiseProduct(eta_err) - k2.cwiseProduct(eta_err_int);
  return kinematics_matrix_inverse(eta) * a;
}

Vec6 virtual_velocity_rate(const Vec6& eta, const Vec6& nu, const ReferenceSample& ref, const Vec6& eta_err,
                           const Vec6& eta_err_int, const Vec6& k1, const Vec6& k2) {
  return virtual_velocity_and_rate(EulerTrig(eta), nu, ref, eta_err, eta_err_int, k1, k2).nu_c_dot;
}

ApismController::ApismController(const RigidBodyParams& nominal, const Mat68& b, const ApismParams& params)
    : nominal_(nominal),
      params_(params),
      allocator_(b),
      dither_(b, params.dither),
      lag_compensator_(params.lag_compensation.enabled ? params.thrust_lag_s : 0.0,
                       params.lag_compensation.lead_ratio) {
  allocator_.set_limit(params_.umax_n);
  m_ = mass_matrix(nominal_);
  m_inv_ = m_.inverse();
  m_k3_inv_ = m_ * params_.k3.cwiseInverse().asDiagonal();
  reset();
}

void ApismController::reset() {
  eta_err_int_.setZero();
  nu_err_int_.setZero();
  weights_ = initial_rbf_weights(params_.seed, params_.initial_weight_max);
  beta_hat_ = 0.0;
  lag_compensator_.reset();
  beyond_for_s_ = 0.0;
  fit_for_s_ = 0.0;
  named_for_s_ = 0.0;
  short_declared_ = 0;
  given_up_ = 0;
  first_t_.reset();
}

void ApismController::set_effectiveness_estimate(const std::optional<Vec8>& e_hat) {
  allocator_.set_effectiveness(e_hat);
}

ControlOutput ApismController::step(double dt, const VehicleState& x, const ReferenceSample& ref) {
  ControlOutput out;
  out.beta_hat = beta_hat_;
  t_ = x.t;
  dt_ = dt;
  if (!x.eta.allFinite() || !x.nu.allFinite() || !ref.eta.allFinite() || !ref.eta_dot.allFinite() ||
      !ref.eta_ddot.allFinite() || !std::isfinite(dt) || dt <= 0.0) {
    out.status = ControlStatus::kNonFiniteInput;
    return out;
  }
  if (!attitude_is_regular(x.eta)) {
    out.status = ControlStatus::kSingularAttitude;
    return out;
  }
  if (params_.mode == ControllerMode::kPid) {
    pid_law(x, ref, out);
    if (!allocate(out)) return out;  // the integral frozen as well
    // Conditional integration: while a thruster is clipped the vehicle cannot follow the integral, so it only
    // integrates an error that shrinks it; and its acceleration stays within max_integral_accel.
    bool clipped = false;
    for (bool c : out.clipped) clipped = clipped || c;
    const PidParams& pid = params_.pid;
    const Vec6 e = out.eta_err.cwiseProduct(law_mask()).cwiseProduct(kept_mask());
    for (int i = 0; i < 6; ++i) {
      if (!clipped || e(i) * eta_err_int_(i) < 0.0) eta_err_int_(i) += dt * e(i);
      const double w3 = pid.omega(i) * pid.omega(i) * pid.omega(i);
      const double bound = pid.max_integral_accel(i) / w3;
      eta_err_int_(i) = std::clamp(eta_err_int_(i), -bound, bound);
    }
    return out;
  }
  if (params_.mode == ControllerMode::kSmc) {
    smc_law(x, ref, out);
    (void)allocate(out);  // no state to advance
    return out;
  }

  // APISM-FTC and its variants.
  const bool paper = params_.mode == ControllerMode::kApismPaper || params_.mode == ControllerMode::kApismNoRbf;
  const bool rbf_on = params_.mode != ControllerMode::kApismNoRbf;
  const Vec6& k1 = params_.k1;
  const Vec6& k2 = params_.k2;
  const Vec6& k3 = params_.k3;

  out.eta_err = pose_error(x.eta, ref.eta);
  const EulerTrig trig(x.eta);
  // Axes the rank guard gave up are taken out of the pose errors the law corrects (all ones otherwise: exact).
  const Vec6 mask = law_mask();
  const Vec6 eta_err = out.eta_err.cwiseProduct(mask);
  VirtualVelocity vc = virtual_velocity_and_rate(trig, x.nu, ref, eta_err, eta_err_int_.cwiseProduct(mask), k1, k2);
  depth_first(x.nu, mask, vc);
  out.nu_c = vc.nu_c;  // (12)
  out.nu_c_dot = vc.nu_c_dot;

  out.nu_err = x.nu - out.nu_c;  // (13)
  // The velocity errors of the axes given up stay: the lost wrench direction mixes them (x and yaw for T1 and T2
  // dead), and the allocator's truncated inverse still delivers the rest of them. Dropping them too left dead-pair's
  // sway at 14 cm and its x drifting 8.4 m; kept, sway holds 6.2 mm and x 12.9 cm.
  const Vec6& nu_err = out.nu_err;
  out.s = nu_err_int_ + k3.cwiseProduct(nu_err);  // (14)

  // Ξᵀ = (sᵀK3M̄⁻¹)ᵀ = M̄⁻¹K3 s (M̄ symmetric, K3 diagonal). Directions the rank guard gave up are taken out
  // of Ξ: the switching gain and the network would otherwise grow without end on an error nothing can correct.
  const Vec6 xi_full = m_inv_ * k3.cwiseProduct(out.s);
  Vec6 xi = allocator_.unreachable_axes() != 0 ? Vec6(allocator_.reachable() * xi_full) : xi_full;
  // So are the axes given up for lack of authority: their error, which no command can undo, would wind β̂ up and,
  // through the network's shared centres and widths, spoil what it learnt for the axes kept.
  const Vec6 kept = kept_mask();
  if (given_up_ != 0) xi = xi.cwiseProduct(kept);
  const double xi_norm = xi.norm();
  out.xi_norm = xi_norm;
  const double delta = paper ? 0.0 : params_.boundary_layer;
  const double denom = std::max(xi_norm, delta);
  const Vec6 xi_dir = denom < 1e-12 ? Vec6::Zero() : Vec6(xi / denom);

  const RbfEvaluation rbf = evaluate_rbf(weights_, out.s);
  out.tau_model = m_ * out.nu_c_dot + coriolis_force(nominal_, x.nu) + damping_force(nominal_, x.nu) +
                  restoring_force(nominal_, trig);  // τ1
  out.tau_pi = -m_k3_inv_ * nu_err;                // τ2
  out.tau_switch = -xi_dir * beta_hat_;            // τ3
  out.tau_nn = rbf_on ? Vec6(-weights_.w * rbf.phi) : Vec6::Zero();  // τ4 = −f̂
  out.tau_reach = paper ? Vec6::Zero() : Vec6(-m_k3_inv_ * params_.ks.cwiseProduct(out.s));  // τ5
  out.tau = out.tau_model + out.tau_pi + out.tau_switch + out.tau_nn + out.tau_reach;        // (20)

  if (!allocate(out)) return out;  // adaptation frozen: no update from a diverged step

  // Adaptive laws (25)–(26), forward Euler at the controller rate.
  const auto& a = params_.alpha;
  if (rbf_on) {
    const Eigen::Matrix<double, 1, kRbfNodes> xi_w = xi.transpose() * weights_.w;  // Ξ Ŵ
    weights_.w += dt * a[0] * xi * rbf.phi.transpose();
    weights_.h += dt * a[1] * xi_w.transpose().cwiseProduct(rbf.phi_z) * out.s.transpose();
    weights_.c += dt * a[2] * xi_w.transpose().cwiseProduct(rbf.phi_c);
    weights_.b += dt * a[3] * xi_w.transpose().cwiseProduct(rbf.phi_b);
    weights_.b = weights_.b.cwiseMax(params_.min_width);  // projection keeps b̂j ≥ b_min
  }
  const double sigma = paper ? 0.0 : params_.leakage;
  beta_hat_ += dt * a[4] * (xi_norm - sigma * beta_hat_);
  if (beta_hat_ < 0.0) beta_hat_ = 0.0;
  out.beta_hat = beta_hat_;

  // Anti-windup on the axes given up: they keep their proportional push, but no integral grows on them.
  eta_err_int_ += dt * eta_err.cwiseProduct(kept);
  // The velocity error's integral grows only with what its wrench (M̄ν̃) can undo: the part along a direction the rank
  // guard gave up would wind up without end (dead-pair over 150 s: x within 12.9 cm with it, 68 cm without).
  const Vec6 nu_err_reach =
      allocator_.unreachable_axes() != 0 ? Vec6(m_inv_ * (allocator_.reachable() * (m_ * nu_err))) : nu_err;
  nu_err_int_ += dt * nu_err_reach.cwiseProduct(kept);
  return out;
}

Vec6 ApismController::law_mask() const {
  Vec6 m = Vec6::Ones();
  const std::uint8_t lost = allocator_.unreachable_axes();
  for (int i = 0; i < kDof; ++i)
    if ((lost & (1u << i)) != 0) m(i) = 0.0;
  return m;
}

Vec6 ApismController::kept_mask() const {
  Vec6 m = Vec6::Ones();
  for (int i = 0; i < kDof; ++i)
    if ((given_up_ & (1u << i)) != 0) m(i) = 0.0;
  return m;
}

void ApismController::check_authority(const Vec6& tau) {
  if (!first_t_) first_t_ = t_;
  if (t_ - *first_t_ < kShortArmS) return;
  if (allocator_.fits(tau)) {
    beyond_for_s_ = 0.0;
    fit_for_s_ += dt_;
    if (fit_for_s_ >= kShortClearS - 1e-9) short_declared_ = given_up_ = 0;
    return;
  }
  fit_for_s_ = 0.0;
  beyond_for_s_ += dt_;
  named_for_s_ += dt_;
  const bool due = short_declared_ == 0 || named_for_s_ >= kShortDeclareS - 1e-9;
  if (beyond_for_s_ >= kShortDeclareS - 1e-9 && due) {
    const ShortAxes v = allocator_.short_axes(tau);
    short_declared_ = v.beside;
    // Active FTC gives up only what is lost whatever the others yield: an axis short beside the more important
    // ones still gets its clipped share (freezing its integral there lost fault2's pose band 37 s sooner, with B⁺).
    // A passive law only declares: judged on B alone, "short" says its demand ran away, not what the thrusters lack.
    given_up_ = allocator_.weighted() && params_.give_up_lost_axes ? v.alone : 0;
    named_for_s_ = 0.0;
  }
}

bool ApismController::allocate(ControlOutput& out) {
  out.unreachable_axes = allocator_.unreachable_axes();
  // The authority check: with full rank, a demand no command within ±umax delivers, for long enough, is a
  // reference the vehicle cannot follow there. Declared, not hidden: the command is still clipped as before.
  check_authority(out.tau);
  out.short_axes = short_declared_;
  out.given_up_axes = given_up_;
  // The dither lies in B's null space: a healthy vehicle feels nothing, a weakened thruster makes it felt.
  // The lead-lag undoes most of the thrusters' lag (issue 12 item 4), on the dither too: it is felt as commanded.
  out.u_raw = lag_compensator_.apply(allocator_.allocate(out.tau) + dither_.at(t_), dt_, params_.umax_n);
  out.u = saturate(out.u_raw, params_.umax_n);
  out.clipped = saturated_flags(out.u_raw, params_.umax_n);
  if (out.u_raw.allFinite()) return true;
  out.status = ControlStatus::kNonFiniteOutput;
  out.u.setZero();
  out.u_raw.setZero();
  return false;
}

void ApismController::pid_law(const VehicleState& x, const ReferenceSample& ref, ControlOutput& out) const {
  out.eta_err = pose_error(x.eta, ref.eta);
  const EulerTrig trig(x.eta);
  const Vec6 mask = law_mask();
  const Vec6 eta_err = out.eta_err.cwiseProduct(mask);
  const Vec6 eta_err_dot = (kinematics_matrix(trig) * x.nu - ref.eta_dot).cwiseProduct(mask);  // dη̃/dt = Jν − η̇d
  const Vec6& w = params_.pid.omega;
  const Vec6 w2 = w.cwiseProduct(w);
  const Vec6 w3 = w2.cwiseProduct(w);
  // (s + ω)³ = s³ + 3ωs² + 3ω²s + ω³: Kd = 3ω, Kp = 3ω², Ki = ω³ per axis, scaled by M̄J⁻¹ into body forces.
  const Vec6 feedback = -3.0 * w.cwiseProduct(eta_err_dot) - 3.0 * w2.cwiseProduct(eta_err) -
                        w3.cwiseProduct(eta_err_int_.cwiseProduct(mask));
  // Computed torque on the nominal model (APISM's τ1 model): without C̄ν and D̄ν the PID would fight the
  // damping that dominates ODIN's rotations (d2 = 230 N·m·s against I ≈ 4.6 kg·m²) with its gains alone.
  const Mat6 m_j_inv = m_ * kinematics_matrix_inverse(trig);
  out.tau_model = m_j_inv * (ref.eta_ddot - kinematics_matrix_derivative(trig, x.nu) * x.nu) +
                  coriolis_force(nominal_, x.nu) + damping_force(nominal_, x.nu) + restoring_force(nominal_, trig);
  out.tau_pi = m_j_inv * feedback;
  out.tau = out.tau_model + out.tau_pi;
}

void ApismController::smc_law(const VehicleState& x, const ReferenceSample& ref, ControlOutput& out) const {
  const SmcParams& smc = params_.smc;
  out.eta_err = pose_error(x.eta, ref.eta);
  const EulerTrig trig(x.eta);
  // ν_r = J⁻¹(η̇d − Λη̃) is the APISM virtual velocity (12) with K1 = Λ and K2 = 0.
  const Vec6 mask = law_mask();
  VirtualVelocity vr = virtual_velocity_and_rate(trig, x.nu, ref, out.eta_err.cwiseProduct(mask), Vec6::Zero(),
                                                 smc.lambda, Vec6::Zero());
  depth_first(x.nu, mask, vr);
  out.nu_c = vr.nu_c;
  out.nu_c_dot = vr.nu_c_dot;
  out.nu_err = x.nu - vr.nu_c;
  // The axes given up keep their velocity errors, as APISM's (dead-pair over 150 s: sway within 6.6 mm, was 99 cm).
  out.s = out.nu_err;
  out.tau_model = m_ * vr.nu_c_dot + coriolis_force(nominal_, x.nu) + damping_force(nominal_, x.nu) +
                  restoring_force(nominal_, trig);
  const Vec6 layer = out.s.cwiseQuotient(smc.boundary).cwiseMax(-1.0).cwiseMin(1.0);  // sat(s/φ)
  out.tau_switch = -m_ * smc.gain.cwiseProduct(layer);
  out.tau = out.tau_model + out.tau_switch;
}

}  // namespace auv
