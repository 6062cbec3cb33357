#include "auv/core/limits.hpp"

#include <Eigen/LU>

#include "auv/core/kinematics.hpp"
#include "auv/core/thrusters.hpp"

namespace auv {

Vec6 reference_force(const PlantModel& plant, const ReferenceSample& ref, double t) {
  const Mat6 j_inv = kinematics_matrix_inverse(ref.eta);
  const Vec6 nu_d = j_inv * ref.eta_dot;
  const Mat6 j_dot = kinematics_matrix_derivative(ref.eta, nu_d);
  const Vec6 nu_d_dot = -j_inv * (j_dot * nu_d) + j_inv * ref.eta_ddot;
  const Mat6 m = mass_matrix(plant.body);
  return m * nu_d_dot + coriolis_force(plant.body, nu_d) + damping_force(plant.body, nu_d) +
         restoring_force(plant.body, ref.eta) + plant.disturbance.at(t);
}

std::optional<double> thrust_need(const Mat68& b, const Vec8& e, const Vec6& tau, AllocationStrategy strategy) {
  const Mat68 be = b * e.asDiagonal();
  const Eigen::FullPivLU<Mat6> lu(be * be.transpose());
  if (lu.rank() < kDof) return std::nullopt;
  if (uses_minmax(strategy)) {
    const Vec8 u = minmax_allocate(pseudo_inverse(be), null_space_basis(be), tau);
    return u.cwiseAbs().maxCoeff();
  }
  const Mat86 b_pinv = pseudo_inverse(b);
  const Eigen::FullPivLU<Mat6> lu2(be * b_pinv);
  if (lu2.rank() < kDof) return std::nullopt;
  const Vec8 u = b_pinv * lu2.solve(tau);
  return u.cwiseAbs().maxCoeff();
}

namespace {

/// Caches the allocation matrices of the last fault state: they change only at fault events
/// (or, for a uniform loss e·I, scale by 1/e), so a long horizon costs little.
class NeedEvaluator {
 public:
  NeedEvaluator(const Mat68& b, AllocationStrategy strategy)
      : b_(b),
        strategy_(strategy),
        healthy_pinv_(pseudo_inverse(b)),
        healthy_null_(null_space_basis(b)),
        healthy_sep_(b, healthy_null_) {}

  static Vec8 minmax(const SeparableMinMax& sep, const Mat86& pinv, const Mat82& null, const Vec6& tau) {
    return sep.valid() ? sep.solve(pinv * tau) : minmax_allocate(pinv, null, tau);
  }

  std::optional<double> need(const Vec8& e, const Vec6& tau) {
    const double e0 = e(0);
    if (e0 > 0.0 && (e.array() == e0).all()) {
      // Uniform loss: B(eI)u = τ ⇔ Bu = τ/e for either allocation.
      const Vec8 u = uses_minmax(strategy_) ? minmax(healthy_sep_, healthy_pinv_, healthy_null_, tau)
                                                              : Vec8(healthy_pinv_ * tau);
      return u.cwiseAbs().maxCoeff() / e0;
    }
    if (!cached_ || e != cached_e_) {
      cached_ = true;
      cached_e_ = e;
      const Mat68 be = b_ * e.asDiagonal();
      const Eigen::FullPivLU<Mat6> lu(be * be.transpose());
      rank_ok_ = lu.rank() == kDof;
      if (rank_ok_) {
        if (uses_minmax(strategy_)) {
          pinv_ = pseudo_inverse(be);
          null_ = null_space_basis(be);
          sep_ = SeparableMinMax(be, null_);
        } else {
          const Eigen::FullPivLU<Mat6> lu2(be * healthy_pinv_);
          rank_ok_ = lu2.rank() == kDof;
          if (rank_ok_) pinv_ = healthy_pinv_ * lu2.inverse();  // u = B⁺(BEB⁺)⁻¹τ
        }
      }
    }
    if (!rank_ok_) return std::nullopt;
    const Vec8 u = uses_minmax(strategy_) ? minmax(sep_, pinv_, null_, tau) : Vec8(pinv_ * tau);
    return u.cwiseAbs().maxCoeff();
  }

 private:
  Mat68 b_;
  AllocationStrategy strategy_;
  Mat86 healthy_pinv_;
  Mat82 healthy_null_;
  SeparableMinMax healthy_sep_;
  SeparableMinMax sep_;
  bool cached_ = false;
  bool rank_ok_ = false;
  Vec8 cached_e_ = Vec8::Zero();
  Mat86 pinv_ = Mat86::Zero();
  Mat82 null_ = Mat82::Zero();
};

}  // namespace

std::optional<double> physical_limit_time(const PlantModel& plant, const ReferenceParams& reference,
                                          const FaultSchedule& faults, AllocationStrategy strategy, double t_end,
                                          double dt) {
  NeedEvaluator eval(plant.b, strategy);
  const long steps = static_cast<long>(t_end / dt + 0.5);
  for (long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    const ThrusterFaultState f = faults.evaluate(t);
    const Vec6 tau = reference_force(plant, sample_reference(reference, t), t);
    // Stuck thrusters deliver their frozen value; the rest must make up the difference.
    Vec8 e = f.effectiveness;
    Vec6 residual = tau;
    for (int i = 0; i < kThrusters; ++i)
      if (f.stuck[static_cast<std::size_t>(i)]) {
        residual -= plant.b.col(i) * f.stuck_n(i);
        e(i) = 0.0;
      }
    // Bias adds e·Δu on top of the command.
    residual -= plant.b * e.cwiseProduct(f.bias_n);
    const std::optional<double> need = eval.need(e, residual);
    if (!need || *need > plant.umax_n) return t;
  }
  return std::nullopt;
}

}  // namespace auv
