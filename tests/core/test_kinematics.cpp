// Kinematics η̇ = J(η)ν (spec §1): J⁻¹, J̇, EulerTrig::shifted, pose_rate, singularity guard.
#include <cmath>
#include <random>

#include <catch2/catch.hpp>
#include <Eigen/LU>

#include "auv/core/angles.hpp"
#include "auv/core/kinematics.hpp"
#include "test_helpers.hpp"

using namespace auv;
using auv::test::max_abs_diff;
using auv::test::random_pose;
using auv::test::random_vec;

TEST_CASE("J matches the spec's J1, J2 entries", "[kinematics][model]") {
  Vec6 eta;
  eta << 1, 2, 3, 0.3, -0.4, 1.1;
  const double cf = std::cos(0.3), sf = std::sin(0.3), ct = std::cos(-0.4), st = std::sin(-0.4);
  const double cp = std::cos(1.1), sp = std::sin(1.1);
  Mat6 expected = Mat6::Zero();
  expected.topLeftCorner<3, 3>() << cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st,  //
      sp * ct, cp * cf + sp * st * sf, -cp * sf + sp * cf * st,                                 //
      -st, ct * sf, ct * cf;
  expected.bottomRightCorner<3, 3>() << 1, sf * st / ct, cf * st / ct,  //
      0, cf, -sf,                                                       //
      0, sf / ct, cf / ct;
  CHECK(max_abs_diff(kinematics_matrix(eta), expected) < 1e-14);
}

TEST_CASE("J * J^-1 = I for random attitudes away from theta = +-pi/2", "[kinematics]") {
  std::mt19937_64 g(42);
  for (int k = 0; k < 200; ++k) {
    const Vec6 eta = random_pose(g);
    const Mat6 j = kinematics_matrix(eta);
    const Mat6 ji = kinematics_matrix_inverse(eta);
    INFO("eta = " << eta.transpose());
    CHECK(max_abs_diff(j * ji, Mat6::Identity()) < 1e-12);
    CHECK(max_abs_diff(ji * j, Mat6::Identity()) < 1e-12);
    CHECK(max_abs_diff(ji, j.inverse()) < 1e-10);
    // J1 is a rotation.
    const Mat3 j1 = j.topLeftCorner<3, 3>();
    CHECK(max_abs_diff(j1.transpose() * j1, Mat3::Identity()) < 1e-13);
    CHECK(j1.determinant() == Approx(1.0).margin(1e-13));
  }
}

TEST_CASE("J-dot equals a central finite difference of J along eta-dot = J nu", "[kinematics]") {
  std::mt19937_64 g(7);
  const double h = 1e-6;
  for (int k = 0; k < 100; ++k) {
    const Vec6 eta = random_pose(g);
    const Vec6 nu = random_vec<6>(g, -1.0, 1.0);
    const Vec6 eta_dot = kinematics_matrix(eta) * nu;
    const Mat6 fd = (kinematics_matrix(Vec6(eta + h * eta_dot)) - kinematics_matrix(Vec6(eta - h * eta_dot))) / (2 * h);
    const Mat6 jd = kinematics_matrix_derivative(eta, nu);
    INFO("eta = " << eta.transpose() << "  nu = " << nu.transpose());
    CHECK(max_abs_diff(jd, fd) < 1e-6 * (1.0 + fd.cwiseAbs().maxCoeff()));
  }
}

TEST_CASE("pose_rate equals J * nu, with and without precomputed trigonometry", "[kinematics]") {
  std::mt19937_64 g(11);
  for (int k = 0; k < 100; ++k) {
    const Vec6 eta = random_pose(g);
    const Vec6 nu = random_vec<6>(g, -2.0, 2.0);
    const Vec6 ref = kinematics_matrix(eta) * nu;
    CHECK(max_abs_diff(pose_rate(eta, nu), ref) < 1e-13);
    const EulerTrig trig(eta);
    CHECK(max_abs_diff(pose_rate(trig, nu), ref) < 1e-13);
    CHECK(max_abs_diff(kinematics_matrix(trig), kinematics_matrix(eta)) == 0.0);
    CHECK(max_abs_diff(kinematics_matrix_inverse(trig), kinematics_matrix_inverse(eta)) == 0.0);
    CHECK(max_abs_diff(kinematics_matrix_derivative(trig, nu), kinematics_matrix_derivative(eta, nu)) == 0.0);
  }
}

TEST_CASE("EulerTrig::shifted matches exact trigonometry for small and large shifts", "[kinematics]") {
  std::mt19937_64 g(3);
  auto check = [](const Vec6& eta, const Vec3& d, double tol) {
    const EulerTrig s = EulerTrig(eta).shifted(d);
    Vec6 eta2 = eta;
    eta2.tail<3>() += d;
    const EulerTrig e(eta2);
    INFO("eta = " << eta.transpose() << "  delta = " << d.transpose());
    CHECK(std::abs(s.cphi - e.cphi) < tol);
    CHECK(std::abs(s.sphi - e.sphi) < tol);
    CHECK(std::abs(s.cth - e.cth) < tol);
    CHECK(std::abs(s.sth - e.sth) < tol);
    CHECK(std::abs(s.cpsi - e.cpsi) < tol);
    CHECK(std::abs(s.spsi - e.spsi) < tol);
  };
  for (int k = 0; k < 200; ++k) {
    const Vec6 eta = random_pose(g);
    // Series branch: every |δ| ≤ kSmallAngleShift, including the boundary itself.
    check(eta, random_vec<3>(g, -kSmallAngleShift, kSmallAngleShift), 4e-16);
    check(eta, Vec3(kSmallAngleShift, -kSmallAngleShift, 0.0), 4e-16);
    check(eta, Vec3(1e-12, 0.0, -1e-9), 4e-16);
    // libm branch: large shifts, and a mix where only one component is large.
    check(eta, random_vec<3>(g, -2.0, 2.0), 1e-15);
    check(eta, Vec3(0.5, 1e-4, -1e-4), 1e-15);
  }
}

TEST_CASE("attitude_is_regular rejects pitch near +-pi/2", "[kinematics]") {
  Vec6 eta = Vec6::Zero();
  CHECK(attitude_is_regular(eta));
  eta(4) = 1.5;
  CHECK(attitude_is_regular(eta));
  eta(4) = kPi / 2.0;
  CHECK_FALSE(attitude_is_regular(eta));
  eta(4) = kPi / 2.0 - 1e-4;
  CHECK_FALSE(attitude_is_regular(eta));
  eta(4) = -kPi / 2.0 + 5e-4;
  CHECK_FALSE(attitude_is_regular(eta));
  eta(4) = kPi / 2.0 - 2e-3;  // cos ≈ 2e-3 ≥ kMinCosPitch
  CHECK(attitude_is_regular(eta));
  eta(4) = std::nan("");
  CHECK_FALSE(attitude_is_regular(eta));
}

TEST_CASE("wrap_angle maps into (-pi, pi)", "[kinematics]") {
  CHECK(wrap_angle(kPi) == Approx(kPi));
  CHECK(wrap_angle(-kPi) == Approx(kPi));
  CHECK(wrap_angle(3 * kPi / 2) == Approx(-kPi / 2));
  CHECK(wrap_angle(0.25) == Approx(0.25));
  std::mt19937_64 g(5);
  std::uniform_real_distribution<double> d(-50, 50);
  for (int k = 0; k < 1000; ++k) {
    const double a = d(g);
    const double w = wrap_angle(a);
    CHECK(w > -kPi);
    CHECK(w <= kPi);
    CHECK(std::abs(std::remainder(w - a, 2 * kPi)) < 1e-12);
  }
}
