#include "auv/core/rbf.hpp"

#include <cmath>

namespace auv {
namespace {

/// splitmix64: a tiny generator whose stream is the same on every platform.
std::uint64_t next_random(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

double uniform01(std::uint64_t& state) { return static_cast<double>(next_random(state) >> 11) * 0x1.0p-53; }

}  // namespace

RbfEvaluation evaluate_rbf(const RbfWeights& wt, const Vec6& s) {
  RbfEvaluation e;
  e.z = wt.h * s;
  for (int j = 0; j < kRbfNodes; ++j) {
    const double d = e.z(j) - wt.c(j);
    const double b = wt.b(j);
    const double b2 = b * b;
    const double phi = std::exp(-d * d / (2.0 * b2));
    e.phi(j) = phi;
    e.phi_z(j) = -phi * d / b2;
    e.phi_c(j) = phi * d / b2;
    e.phi_b(j) = phi * d * d / (b2 * b);
  }
  return e;
}

RbfWeights initial_rbf_weights(std::uint64_t seed, double max_weight) {
  RbfWeights w;
  std::uint64_t st = seed;
  for (int i = 0; i < kDof; ++i)
    for (int j = 0; j < kRbfNodes; ++j) w.w(i, j) = max_weight * uniform01(st);
  for (int j = 0; j < kRbfNodes; ++j)
    for (int i = 0; i < kDof; ++i) w.h(j, i) = max_weight * uniform01(st);
  for (int j = 0; j < kRbfNodes; ++j) w.c(j) = -1.0 + 2.0 * j / (kRbfNodes - 1);
  w.b.setOnes();
  return w;
}

}  // namespace auv
