#pragma once
/// Kinematics η̇ = J(η) ν with ZYX Euler angles (spec §1).
#include "auv/core/types.hpp"

namespace auv {

/// Smallest |cos θ| accepted: J2 is singular at θ = ±π/2.
inline constexpr double kMinCosPitch = 1e-3;

/// Sines and cosines of the three Euler angles, computed once and shared by J, J⁻¹, J̇ and g(η).
struct EulerTrig {
  double cphi, sphi, cth, sth, cpsi, spsi;  ///< cos/sin of φ, θ, ψ
  /// Evaluates the six functions of η's angles (three sincos).
  explicit EulerTrig(const Vec6& eta);
  /// The functions at the angles + δ (rad) by the angle-addition formulas, with sin δ and cos δ
  /// from their Taylor series when every |δᵢ| ≤ kSmallAngleShift (error below 1e-19 there, i.e.
  /// rounding level); exact sincos otherwise. Lets RK4's later stages skip the libm calls.
  EulerTrig shifted(const Vec3& delta) const;

 private:
  EulerTrig() = default;
};

/// Largest angle shift (rad) for which EulerTrig::shifted uses series instead of libm.
inline constexpr double kSmallAngleShift = 2e-3;

/// True when the pitch angle keeps J(η) invertible (|cos θ| ≥ kMinCosPitch).
bool attitude_is_regular(const Vec6& eta);

/// J(η) = blkdiag(J1, J2): body velocity → NED pose rate.
Mat6 kinematics_matrix(const Vec6& eta);

/// J⁻¹(η) in closed form (J1ᵀ and the analytic J2⁻¹); requires attitude_is_regular(η).
Mat6 kinematics_matrix_inverse(const Vec6& eta);

/// J̇(η, ν): time derivative of J along η̇ = J(η)ν (J̇1 = J1 S(ω), J̇2 by the chain rule).
Mat6 kinematics_matrix_derivative(const Vec6& eta, const Vec6& nu);

/// η̇ = J(η) ν computed without forming J (the plant's hot path).
Vec6 pose_rate(const Vec6& eta, const Vec6& nu);

/// The same from precomputed trigonometry.
Vec6 pose_rate(const EulerTrig& trig, const Vec6& nu);
/// J from precomputed trigonometry.
Mat6 kinematics_matrix(const EulerTrig& trig);
/// J⁻¹ from precomputed trigonometry.
Mat6 kinematics_matrix_inverse(const EulerTrig& trig);
/// J̇ from precomputed trigonometry.
Mat6 kinematics_matrix_derivative(const EulerTrig& trig, const Vec6& nu);

}  // namespace auv
