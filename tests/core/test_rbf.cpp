// RBF network (spec §3): Φ and its Jacobians Φ_H, Φ_c, Φ_b against finite differences; initial weights.
#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include "auv/core/rbf.hpp"
#include "test_helpers.hpp"

using namespace auv;
using auv::test::random_vec;

namespace {

/// |a − b| ≤ atol + rtol·|b| (the manif style of comparison).
bool near(double a, double b, double rtol = 1e-6, double atol = 1e-6) {
  return std::abs(a - b) <= atol + rtol * std::abs(b);
}

RbfWeights random_weights(std::mt19937_64& g) {
  RbfWeights w = initial_rbf_weights(17);
  w.h = MatK6::NullaryExpr([&] { return std::uniform_real_distribution<double>(-1.0, 1.0)(g); });
  w.c = random_vec<kRbfNodes>(g, -1.0, 1.0);
  w.b = random_vec<kRbfNodes>(g, 0.3, 2.0);
  return w;
}

std::vector<Vec6> inputs(std::mt19937_64& g) {
  std::vector<Vec6> v{Vec6::Zero(), Vec6::Constant(1e-8)};
  Vec6 tiny;
  tiny << 1e-8, -1e-8, 0, 2e-8, 0, -1e-8;
  v.push_back(tiny);
  for (int k = 0; k < 10; ++k) v.push_back(random_vec<6>(g, -1.5, 1.5));
  return v;
}

}  // namespace

TEST_CASE("Phi matches the Gaussian formula", "[rbf]") {
  std::mt19937_64 g(1);
  const RbfWeights w = random_weights(g);
  const Vec6 s = random_vec<6>(g, -1, 1);
  const RbfEvaluation e = evaluate_rbf(w, s);
  const VecK z = w.h * s;
  for (int j = 0; j < kRbfNodes; ++j) {
    CHECK(e.z(j) == Approx(z(j)).margin(1e-15));
    const double d = z(j) - w.c(j);
    CHECK(e.phi(j) == Approx(std::exp(-d * d / (2 * w.b(j) * w.b(j)))).epsilon(1e-14));
    CHECK(e.phi(j) > 0.0);
    CHECK(e.phi(j) <= 1.0);
  }
}

TEST_CASE("Phi_H, Phi_c, Phi_b agree with central finite differences", "[rbf]") {
  std::mt19937_64 g(2024);
  const double h = 1e-6;
  for (int trial = 0; trial < 3; ++trial) {
    RbfWeights base = trial == 0 ? initial_rbf_weights(1) : random_weights(g);
    for (const Vec6& s : inputs(g)) {
      const RbfEvaluation e = evaluate_rbf(base, s);
      INFO("trial " << trial << " s = " << s.transpose());

      // Φ_H = ∂Φ/∂z: drive every z_j through s₀ with Ĥ = [1 0 … 0] + Ĥ's other columns (z_j = s₀ + …).
      {
        RbfWeights w = base;
        w.h.col(0).setOnes();
        const RbfEvaluation e0 = evaluate_rbf(w, s);
        Vec6 sp = s, sm = s;
        sp(0) += h;
        sm(0) -= h;
        const VecK fd = (evaluate_rbf(w, sp).phi - evaluate_rbf(w, sm).phi) / (2 * h);
        for (int j = 0; j < kRbfNodes; ++j) CHECK(near(e0.phi_z(j), fd(j)));
      }
      // The chain rule with the actual Ĥ: ∂Φ/∂s = diag(Φ_H) Ĥ.
      for (int i = 0; i < 6; ++i) {
        Vec6 sp = s, sm = s;
        sp(i) += h;
        sm(i) -= h;
        const VecK fd = (evaluate_rbf(base, sp).phi - evaluate_rbf(base, sm).phi) / (2 * h);
        const VecK an = e.phi_z.cwiseProduct(base.h.col(i));
        for (int j = 0; j < kRbfNodes; ++j) CHECK(near(an(j), fd(j)));
      }
      // Φ_c and Φ_b, node by node (the Jacobians are diagonal: other nodes do not move).
      for (int j = 0; j < kRbfNodes; ++j) {
        RbfWeights wp = base, wm = base;
        wp.c(j) += h;
        wm.c(j) -= h;
        const VecK fdc = (evaluate_rbf(wp, s).phi - evaluate_rbf(wm, s).phi) / (2 * h);
        CHECK(near(e.phi_c(j), fdc(j)));
        CHECK(fdc.norm() == Approx(std::abs(fdc(j))).margin(1e-12));
        wp = base;
        wm = base;
        wp.b(j) += h;
        wm.b(j) -= h;
        const VecK fdb = (evaluate_rbf(wp, s).phi - evaluate_rbf(wm, s).phi) / (2 * h);
        CHECK(near(e.phi_b(j), fdb(j)));
        CHECK(fdb.norm() == Approx(std::abs(fdb(j))).margin(1e-12));
      }
    }
  }
}

TEST_CASE("the Jacobians vanish at the centre and have the spec's signs", "[rbf]") {
  RbfWeights w = initial_rbf_weights(3);
  const Vec6 s = Vec6::Constant(0.2);
  w.c = w.h * s;  // every node exactly at its centre
  const RbfEvaluation e = evaluate_rbf(w, s);
  CHECK(e.phi.minCoeff() == Approx(1.0));
  CHECK(e.phi_z.cwiseAbs().maxCoeff() == 0.0);
  CHECK(e.phi_c.cwiseAbs().maxCoeff() == 0.0);
  CHECK(e.phi_b.cwiseAbs().maxCoeff() == 0.0);
  w.c.setConstant(-5.0);  // z > c: Φ falls with z, rises with c and b
  const RbfEvaluation f = evaluate_rbf(w, s);
  CHECK(f.phi_z.maxCoeff() < 0.0);
  CHECK(f.phi_c.minCoeff() > 0.0);
  CHECK(f.phi_b.minCoeff() > 0.0);
  CHECK((f.phi_z + f.phi_c).cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("initial weights: uniform in 0..0.1, seeded, centres evenly on -1..1, widths 1", "[rbf]") {
  const RbfWeights a = initial_rbf_weights(1);
  const RbfWeights b = initial_rbf_weights(1);
  const RbfWeights c = initial_rbf_weights(2);
  CHECK(a.w.minCoeff() >= 0.0);
  CHECK(a.w.maxCoeff() <= 0.1);
  CHECK(a.h.minCoeff() >= 0.0);
  CHECK(a.h.maxCoeff() <= 0.1);
  // Not degenerate: the 240 draws spread over the interval.
  CHECK(a.w.maxCoeff() > 0.09);
  CHECK(a.w.minCoeff() < 0.01);
  CHECK(a.w.mean() > 0.035);
  CHECK(a.w.mean() < 0.065);
  CHECK(a.h.mean() > 0.035);
  CHECK(a.h.mean() < 0.065);
  // Ŵ and Ĥ are not the same draws.
  CHECK((a.w.transpose() - a.h).cwiseAbs().maxCoeff() > 0.0);
  // Deterministic for a seed, different for another.
  CHECK((a.w - b.w).cwiseAbs().maxCoeff() == 0.0);
  CHECK((a.h - b.h).cwiseAbs().maxCoeff() == 0.0);
  CHECK((a.w - c.w).cwiseAbs().maxCoeff() > 1e-3);
  CHECK((a.h - c.h).cwiseAbs().maxCoeff() > 1e-3);
  // Scale.
  const RbfWeights d = initial_rbf_weights(1, 0.5);
  CHECK((d.w - 5.0 * a.w).cwiseAbs().maxCoeff() < 1e-15);
  CHECK(d.w.maxCoeff() <= 0.5);
  // Centres and widths.
  CHECK(a.c(0) == -1.0);
  CHECK(a.c(kRbfNodes - 1) == Approx(1.0).margin(1e-15));
  for (int j = 1; j < kRbfNodes; ++j) CHECK(a.c(j) - a.c(j - 1) == Approx(2.0 / (kRbfNodes - 1)).epsilon(1e-12));
  CHECK((a.b.array() == 1.0).all());
  CHECK((a.c - c.c).cwiseAbs().maxCoeff() == 0.0);
}
