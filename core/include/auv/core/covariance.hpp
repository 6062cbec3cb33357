#pragma once
/// [project] Covariance prediction P ← F P Fᵀ for a transition F that is the identity but for its leading R rows,
/// as the motion estimator's (only ν moves over a prediction; ê, d, θ, w and c keep their values).
/// Pure math: fixed size, no allocation or exceptions.
#include <Eigen/Dense>

namespace auv {

/// P ← F P Fᵀ with F = [F_r; 0 I], F_r = f_rows (R × N, its leading R × R block the rows' own part). With P
/// symmetric: P_rr ← F_r P F_rᵀ (symmetrised), P_r· ← F_r P_·(rest), P_rest,rest unchanged. R·N·(N + R)
/// multiply-adds against the dense product's 2·N³: an eighth for the estimator (R = 6, N = 28).
template <int R, int N>
void predict_leading_rows(Eigen::Matrix<double, N, N>& p, const Eigen::Matrix<double, R, N>& f_rows) {
  static_assert(R > 0 && R < N, "the transition moves some states, not all");
  const Eigen::Matrix<double, R, N> fp = f_rows * p;
  const Eigen::Matrix<double, R, R> p_rr = fp * f_rows.transpose();
  p.template topLeftCorner<R, R>() = 0.5 * (p_rr + p_rr.transpose());
  p.template topRightCorner<R, N - R>() = fp.template rightCols<N - R>();
  p.template bottomLeftCorner<N - R, R>() = fp.template rightCols<N - R>().transpose();
}

}  // namespace auv
