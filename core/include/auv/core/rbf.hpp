#pragma once
/// The RBF network f̂ = Ŵ Φ(Ĥ s) that estimates the lumped uncertainty (spec §3).
#include <cstdint>

#include "auv/core/types.hpp"

namespace auv {

using VecK = Eigen::Matrix<double, kRbfNodes, 1>;       ///< one value per hidden node
using Mat6K = Eigen::Matrix<double, kDof, kRbfNodes>;   ///< Ŵ (output weights)
using MatK6 = Eigen::Matrix<double, kRbfNodes, kDof>;   ///< Ĥ (input weights)

/// The network's adaptive parameters.
struct RbfWeights {
  Mat6K w = Mat6K::Zero();  ///< Ŵ
  MatK6 h = MatK6::Zero();  ///< Ĥ
  VecK c = VecK::Zero();    ///< centres ĉ
  VecK b = VecK::Ones();    ///< widths b̂
};

/// Φ and the diagonals of its Jacobians at z = Ĥ s.
struct RbfEvaluation {
  VecK z = VecK::Zero();      ///< Ĥ s
  VecK phi = VecK::Zero();    ///< Φj = exp(−(zj−ĉj)²/(2b̂j²))
  VecK phi_z = VecK::Zero();  ///< diag of Φ_H = ∂Φ/∂z: −Φj (zj−ĉj)/b̂j²
  VecK phi_c = VecK::Zero();  ///< diag of Φ_c = ∂Φ/∂ĉ: Φj (zj−ĉj)/b̂j²
  VecK phi_b = VecK::Zero();  ///< diag of Φ_b = ∂Φ/∂b̂: Φj (zj−ĉj)²/b̂j³
};

/// Evaluates Φ and its Jacobians at the network's input s.
RbfEvaluation evaluate_rbf(const RbfWeights& weights, const Vec6& s);

/// The [project] initial weights: Ŵ, Ĥ uniform in [0, max_weight] from a fixed seed, ĉ evenly on
/// [−1, 1], b̂ = 1. Deterministic across platforms (own generator, not std distributions).
RbfWeights initial_rbf_weights(std::uint64_t seed, double max_weight = 0.1);

}  // namespace auv
