// Thruster geometry and B (spec §2): golden matrix, rank, B B⁺ = I, B Bᵀ diagonal, saturation.
#include <cmath>
#include <random>

#include <catch2/catch.hpp>
#include <Eigen/QR>

#include "auv/core/angles.hpp"
#include "auv/core/thrusters.hpp"
#include "test_helpers.hpp"

using namespace auv;
using auv::test::max_abs_diff;
using auv::test::random_vec;

namespace {
/// B of spec §2, written literally (a = sin π/4, La = L·a, L = 0.381, Lz = 0.508).
Mat68 golden_b() {
  const double a = std::sin(kPi / 4.0);
  const double L = 0.381, Lz = 0.508;
  const double La = L * a;
  Mat68 b;
  b << -a, -a, a, a, 0, 0, 0, 0,      //
      a, -a, -a, a, 0, 0, 0, 0,       //
      0, 0, 0, 0, 1, 1, 1, 1,         //
      0, 0, 0, 0, La, La, -La, -La,   //
      0, 0, 0, 0, -La, La, La, -La,   //
      Lz, Lz, Lz, Lz, 0, 0, 0, 0;
  return b;
}
}  // namespace

TEST_CASE("B equals the golden matrix of spec section 2", "[thrusters]") {
  const Mat68 b = configuration_matrix(odin_geometry(0.381, 0.508));
  INFO("B =\n" << b << "\ngolden =\n" << golden_b());
  CHECK(max_abs_diff(b, golden_b()) < 1e-15);
  // The default arguments are the same geometry.
  CHECK(max_abs_diff(configuration_matrix(odin_geometry()), golden_b()) < 1e-15);
}

TEST_CASE("geometry: vertical thrusters at (+-La, +-La), horizontal tangential at radius Lz", "[thrusters]") {
  const ThrusterGeometry g = odin_geometry(0.381, 0.508);
  const double La = 0.381 * std::sin(kPi / 4.0);
  for (int i = 0; i < 4; ++i) {
    CHECK(g.position[i].norm() == Approx(0.508));
    CHECK(g.direction[i].norm() == Approx(1.0));
    CHECK(g.direction[i].dot(g.position[i]) == Approx(0.0).margin(1e-15));  // tangential
    CHECK(std::abs(g.position[i + 4](0)) == Approx(La));
    CHECK(std::abs(g.position[i + 4](1)) == Approx(La));
    CHECK(max_abs_diff(g.direction[i + 4], Vec3(0, 0, 1)) == 0.0);
  }
}

TEST_CASE("B has rank 6, B B+ = I and B B^T is diagonal", "[thrusters]") {
  const Mat68 b = configuration_matrix(odin_geometry());
  Eigen::FullPivHouseholderQR<Mat68> qr(b);
  CHECK(qr.rank() == 6);
  const Mat86 bp = pseudo_inverse(b);
  CHECK(max_abs_diff(Mat6(b * bp), Mat6::Identity()) < 1e-13);
  // B⁺ is the Moore–Penrose inverse: B⁺B symmetric and idempotent.
  const Eigen::Matrix<double, 8, 8> p = bp * b;
  CHECK(max_abs_diff(p, Eigen::Matrix<double, 8, 8>(p.transpose())) < 1e-13);
  CHECK(max_abs_diff(Eigen::Matrix<double, 8, 8>(p * p), p) < 1e-13);
  const Mat6 bbt = b * b.transpose();
  Mat6 off = bbt;
  off.diagonal().setZero();
  CHECK(off.cwiseAbs().maxCoeff() < 1e-14);
  CHECK(bbt.diagonal().minCoeff() > 0.0);
  const double La = 0.381 * std::sin(kPi / 4.0);
  CHECK(bbt(0, 0) == Approx(2.0));
  CHECK(bbt(2, 2) == Approx(4.0));
  CHECK(bbt(3, 3) == Approx(4.0 * La * La));
  CHECK(bbt(5, 5) == Approx(4.0 * 0.508 * 0.508));
}

TEST_CASE("saturation clips at +-umax and flags the saturated thrusters", "[thrusters]") {
  Vec8 u;
  u << 0, 149.9, 150, 151, -150, -1e6, 1e-3, -149.999;
  const Vec8 s = saturate(u, 150.0);
  Vec8 expected;
  expected << 0, 149.9, 150, 150, -150, -150, 1e-3, -149.999;
  CHECK(max_abs_diff(s, expected) == 0.0);
  const auto f = saturated_flags(u, 150.0);
  const std::array<bool, 8> ef{false, false, true, true, true, true, false, false};
  for (int i = 0; i < 8; ++i) {
    INFO("thruster " << i);
    CHECK(f[static_cast<std::size_t>(i)] == ef[static_cast<std::size_t>(i)]);
  }
  // Idempotent and odd.
  std::mt19937_64 g(2);
  for (int k = 0; k < 100; ++k) {
    const Vec8 v = random_vec<8>(g, -400.0, 400.0);
    CHECK(max_abs_diff(saturate(saturate(v, 150), 150), saturate(v, 150)) == 0.0);
    CHECK(max_abs_diff(saturate(Vec8(-v), 150), Vec8(-saturate(v, 150))) == 0.0);
    CHECK(saturate(v, 150).cwiseAbs().maxCoeff() <= 150.0);
  }
}
