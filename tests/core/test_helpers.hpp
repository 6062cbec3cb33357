#pragma once
// Small helpers shared by the core tests: seeded random vectors and matrix comparisons.
#include <random>

#include <catch2/catch.hpp>

#include "auv/core/types.hpp"

namespace auv::test {

/// A uniform random vector in [lo, hi]^N from a caller-owned generator (deterministic).
template <int N>
Eigen::Matrix<double, N, 1> random_vec(std::mt19937_64& g, double lo, double hi) {
  std::uniform_real_distribution<double> d(lo, hi);
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v(i) = d(g);
  return v;
}

/// max |a − b| over all entries.
template <typename A, typename B>
double max_abs_diff(const A& a, const B& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

/// A random pose with |θ| ≤ 1.2 rad (away from ±π/2).
inline Vec6 random_pose(std::mt19937_64& g) {
  Vec6 eta = random_vec<6>(g, -3.0, 3.0);
  std::uniform_real_distribution<double> th(-1.2, 1.2);
  eta(4) = th(g);
  return eta;
}

}  // namespace auv::test
