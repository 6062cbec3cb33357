// Rigid-body model (spec §1): M̄ SPD, C̄ skew-symmetric, D̄ dissipative, ḡ signs, nominal/true params.
#include <cmath>
#include <random>

#include <catch2/catch.hpp>
#include <Eigen/Eigenvalues>

#include "auv/core/angles.hpp"
#include "auv/core/rigid_body.hpp"
#include "test_helpers.hpp"

using namespace auv;
using auv::test::max_abs_diff;
using auv::test::random_pose;
using auv::test::random_vec;

namespace {
RigidBodyParams nominal() { return nominal_params(OdinHull{}); }
RigidBodyParams truth() { return scaled_params(nominal(), PlantScaling{}); }
}  // namespace

TEST_CASE("nominal parameters follow spec formulas", "[model]") {
  const RigidBodyParams p = nominal();
  const double r0 = 0.31;
  CHECK(p.mass_kg == 125.0);
  CHECK(p.added_mass_kg == Approx(2.0 * kPi * 1000.0 * r0 * r0 * r0 / 3.0).epsilon(1e-14));
  CHECK(p.inertia_kgm2 == Approx(8.0 * kPi * 965.0 * std::pow(r0, 5) / 15.0).epsilon(1e-14));
  CHECK(p.buoyancy_n == Approx(4.0 * kPi * 1000.0 * r0 * r0 * r0 * 9.81 / 3.0).epsilon(1e-14));
  CHECK(p.cg_below_centre_m == 0.05);
  CHECK(p.lin_quad_damping == 148.0);
  CHECK(p.lin_damping == 100.0);
  CHECK(p.ang_quad_damping == 280.0);
  CHECK(p.ang_damping == 230.0);
}

TEST_CASE("the true plant scales mass, inertia and damping but not added mass or buoyancy", "[model]") {
  const RigidBodyParams n = nominal();
  const RigidBodyParams t = truth();
  CHECK(t.mass_kg == Approx(137.5));
  CHECK(t.added_mass_kg == n.added_mass_kg);
  CHECK(t.buoyancy_n == n.buoyancy_n);
  CHECK(t.inertia_kgm2 == Approx(1.1 * n.inertia_kgm2));
  CHECK(t.lin_quad_damping == Approx(1.2 * 148.0));
  CHECK(t.lin_damping == Approx(1.2 * 100.0));
  CHECK(t.ang_quad_damping == Approx(1.2 * 280.0));
  CHECK(t.ang_damping == Approx(1.2 * 230.0));
  // M uses the scaled mass on the diagonal and in the m·zd couplings.
  const Mat6 m = mass_matrix(t);
  CHECK(m(0, 0) == Approx(137.5 + n.added_mass_kg));
  CHECK(m(0, 4) == Approx(137.5 * 0.05));
  CHECK(m(1, 3) == Approx(-137.5 * 0.05));
}

TEST_CASE("M is symmetric positive definite (nominal and true plant)", "[model]") {
  for (const RigidBodyParams& p : {nominal(), truth()}) {
    const Mat6 m = mass_matrix(p);
    CHECK(max_abs_diff(m, Mat6(m.transpose())) == 0.0);
    const Eigen::SelfAdjointEigenSolver<Mat6> es(m);
    CHECK(es.eigenvalues().minCoeff() > 0.0);
    // The spec's layout.
    CHECK(m(0, 4) == Approx(p.mass_kg * p.cg_below_centre_m));
    CHECK(m(4, 0) == Approx(p.mass_kg * p.cg_below_centre_m));
    CHECK(m(1, 3) == Approx(-p.mass_kg * p.cg_below_centre_m));
    CHECK(m(3, 1) == Approx(-p.mass_kg * p.cg_below_centre_m));
    CHECK(m(5, 5) == p.inertia_kgm2);
    CHECK(m(2, 2) == Approx(p.mass_kg + p.added_mass_kg));
  }
}

TEST_CASE("C(nu) is skew-symmetric, nu^T C nu = 0, and coriolis_force == C nu", "[model]") {
  std::mt19937_64 g(1234);
  for (const RigidBodyParams& p : {nominal(), truth()}) {
    for (int k = 0; k < 200; ++k) {
      const Vec6 nu = random_vec<6>(g, -3.0, 3.0);
      const Mat6 c = coriolis_matrix(p, nu);
      INFO("nu = " << nu.transpose());
      CHECK(max_abs_diff(c, Mat6(-c.transpose())) < 1e-12);
      CHECK(std::abs(nu.dot(c * nu)) < 1e-9);
      CHECK(max_abs_diff(coriolis_force(p, nu), Vec6(c * nu)) < 1e-10);
      // And for a different vector x: xᵀ C x = 0 holds for any x, C = C(ν).
      const Vec6 x = random_vec<6>(g, -3.0, 3.0);
      CHECK(std::abs(x.dot(c * x)) < 1e-9);
    }
  }
  // Spot-check the paper's 2m̄ factors against the spec's entries.
  const RigidBodyParams p = nominal();
  Vec6 nu;
  nu << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  const Mat6 c = coriolis_matrix(p, nu);
  const double m = p.mass_kg, mz = m * p.cg_below_centre_m, I = p.inertia_kgm2;
  CHECK(c(0, 3) == Approx(mz * 0.6));
  CHECK(c(0, 4) == Approx(2 * m * 0.3));
  CHECK(c(0, 5) == Approx(-2 * m * 0.2));
  CHECK(c(2, 3) == Approx(2 * m * 0.2 - mz * 0.4));
  CHECK(c(2, 4) == Approx(-2 * m * 0.1 - mz * 0.5));
  CHECK(c(3, 4) == Approx(I * 0.6));
  CHECK(c(4, 5) == Approx(I * 0.4));
  CHECK(c(5, 3) == Approx(I * 0.5));
}

TEST_CASE("D(nu) is dissipative and damping_force == D nu", "[model]") {
  std::mt19937_64 g(99);
  for (const RigidBodyParams& p : {nominal(), truth()}) {
    for (int k = 0; k < 200; ++k) {
      const Vec6 nu = random_vec<6>(g, -2.0, 2.0);
      const Mat6 d = damping_matrix(p, nu);
      CHECK(nu.dot(d * nu) > 0.0);
      CHECK(max_abs_diff(damping_force(p, nu), Vec6(d * nu)) < 1e-12);
      CHECK(max_abs_diff(d, Mat6(Mat6(d.diagonal().asDiagonal()))) == 0.0);  // diagonal
    }
    // Tiny velocities still dissipate (linear damping), a single axis at a time.
    for (int i = 0; i < 6; ++i) {
      Vec6 nu = Vec6::Zero();
      nu(i) = 1e-6;
      CHECK(nu.dot(damping_force(p, nu)) > 0.0);
      nu(i) = -1e-6;
      CHECK(nu.dot(damping_force(p, nu)) > 0.0);
    }
    Vec6 nu;
    nu << 0.5, -0.5, 0.2, 0.1, -0.3, 0.0;
    const Mat6 d = damping_matrix(p, nu);
    CHECK(d(0, 0) == Approx(p.lin_quad_damping * 0.5 + p.lin_damping));
    CHECK(d(4, 4) == Approx(p.ang_quad_damping * 0.3 + p.ang_damping));
    CHECK(d(5, 5) == Approx(p.ang_damping));
  }
}

TEST_CASE("restoring force signs: the true plant is ~125 N heavy", "[model]") {
  const RigidBodyParams t = truth();
  const double net = t.mass_kg * t.gravity_mps2 - t.buoyancy_n;
  CHECK(net == Approx(124.6).margin(0.3));
  const Vec6 g0 = restoring_force(t, Vec6::Zero());
  // At zero attitude the net weight pulls down (+z in NED): g enters M ν̇ + … + g = τ, so g_z = −(W−Bf).
  CHECK(g0(2) == Approx(-net));
  CHECK(g0(0) == Approx(0.0).margin(1e-12));
  CHECK(g0(1) == Approx(0.0).margin(1e-12));
  CHECK(g0.tail<3>().norm() == Approx(0.0).margin(1e-12));
  // The nominal model is almost neutral.
  const RigidBodyParams n = nominal();
  CHECK(std::abs(restoring_force(n, Vec6::Zero())(2)) < 3.0);

  // The CG below the centre rights the vehicle: a positive roll gives a positive restoring moment
  // in g (which the dynamics subtract), likewise pitch.
  Vec6 eta = Vec6::Zero();
  eta(3) = 0.2;
  const Vec6 gr = restoring_force(t, eta);
  CHECK(gr(3) == Approx(t.cg_below_centre_m * t.mass_kg * t.gravity_mps2 * std::sin(0.2)));
  CHECK(gr(3) > 0.0);
  CHECK(gr(1) == Approx(-net * std::sin(0.2)));
  eta.setZero();
  eta(4) = -0.3;
  const Vec6 gp = restoring_force(t, eta);
  CHECK(gp(4) < 0.0);
  CHECK(gp(4) == Approx(t.cg_below_centre_m * t.mass_kg * t.gravity_mps2 * std::sin(-0.3)));
  CHECK(gp(0) == Approx(net * std::sin(-0.3)));
  CHECK(gp(5) == 0.0);

  // Same via the precomputed-trigonometry overload.
  std::mt19937_64 g(8);
  for (int k = 0; k < 50; ++k) {
    const Vec6 e = random_pose(g);
    CHECK(max_abs_diff(restoring_force(t, e), restoring_force(t, EulerTrig(e))) == 0.0);
  }
}
