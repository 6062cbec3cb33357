// Allocation (spec §2): B⁺, the [project] min-max (ℓ∞) allocation and its optimality, Ê weighting.
#include <cmath>
#include <limits>
#include <random>

#include <catch2/catch.hpp>
#include <Eigen/SVD>

#include "auv/core/allocation.hpp"
#include "auv/core/scenario.hpp"
#include "auv/core/thrusters.hpp"
#include "test_helpers.hpp"

using namespace auv;
using auv::test::max_abs_diff;
using auv::test::random_vec;

namespace {
Mat68 odin_b() { return configuration_matrix(odin_geometry()); }
}  // namespace

TEST_CASE("null_space_basis is an orthonormal basis of ker B", "[allocation]") {
  const Mat68 b = odin_b();
  const Mat82 n = null_space_basis(b);
  CHECK((b * n).cwiseAbs().maxCoeff() < 1e-14);
  CHECK(max_abs_diff(Eigen::Matrix2d(n.transpose() * n), Eigen::Matrix2d::Identity()) < 1e-14);
}

TEST_CASE("minmax_allocate: B u = tau, never worse than B+, and optimal over the null space", "[allocation]") {
  const Mat68 b = odin_b();
  const Mat86 bp = pseudo_inverse(b);
  const Mat82 n = null_space_basis(b);
  std::mt19937_64 g(77);
  int strictly_better = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const Vec6 tau = random_vec<6>(g, -100.0, 100.0);
    const Vec8 u = minmax_allocate(bp, n, tau);
    const Vec8 u_pinv = bp * tau;
    const double t = u.cwiseAbs().maxCoeff();
    INFO("tau = " << tau.transpose());
    CHECK(max_abs_diff(Vec6(b * u), tau) < 1e-9);
    CHECK(t <= u_pinv.cwiseAbs().maxCoeff() + 1e-12);
    if (t < u_pinv.cwiseAbs().maxCoeff() - 1e-6) ++strictly_better;
    // Brute force: u(z) = B⁺τ + N z over a grid around the optimum and random points far away.
    const Eigen::Vector2d z_star = n.transpose() * (u - u_pinv);
    double best = std::numeric_limits<double>::infinity();
    const double R = 2.0 * (1.0 + u_pinv.cwiseAbs().maxCoeff());
    for (int i = -60; i <= 60; ++i)
      for (int j = -60; j <= 60; ++j) {
        const Eigen::Vector2d z = z_star + Eigen::Vector2d(i, j) * (R / 60.0);
        best = std::min(best, (u_pinv + n * z).cwiseAbs().maxCoeff());
      }
    for (int i = -20; i <= 20; ++i)  // a fine grid right at the optimum
      for (int j = -20; j <= 20; ++j) {
        const Eigen::Vector2d z = z_star + Eigen::Vector2d(i, j) * 1e-3;
        best = std::min(best, (u_pinv + n * z).cwiseAbs().maxCoeff());
      }
    std::uniform_real_distribution<double> d(-3 * R, 3 * R);
    for (int k = 0; k < 2000; ++k) {
      const Eigen::Vector2d z(d(g), d(g));
      best = std::min(best, (u_pinv + n * z).cwiseAbs().maxCoeff());
    }
    CHECK(best >= t - 1e-9);
  }
  CHECK(strictly_better > 30);  // the ℓ∞ optimum usually beats the ℓ₂ one
}

TEST_CASE("minmax on a pure vertical force spreads it evenly", "[allocation]") {
  const Mat68 b = odin_b();
  Vec6 tau = Vec6::Zero();
  tau(2) = 100.0;
  const Vec8 u = minmax_allocate(pseudo_inverse(b), null_space_basis(b), tau);
  for (int i = 4; i < 8; ++i) CHECK(u(i) == Approx(25.0).margin(1e-9));
  CHECK(u.head<4>().cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("Allocator: strategies, weighted allocation with E-hat, and the rank guard on rank loss", "[allocation]") {
  const Mat68 b = odin_b();
  Allocator a(b);
  CHECK(a.strategy() == AllocationStrategy::kPseudoInverse);
  CHECK_FALSE(a.weighted());
  CHECK(max_abs_diff(a.inverse(), pseudo_inverse(b)) < 1e-15);
  std::mt19937_64 g(9);
  const Vec6 tau = random_vec<6>(g, -50, 50);
  CHECK(max_abs_diff(a.allocate(tau), Vec8(pseudo_inverse(b) * tau)) < 1e-12);

  // Weighted: (B Ê) u = τ.
  Vec8 e_hat;
  e_hat << 0.83, 1, 0.83, 1, 0.5, 1, 1, 0.9;
  REQUIRE(a.set_effectiveness(e_hat));
  CHECK(a.weighted());
  const Mat68 be = b * e_hat.asDiagonal();
  CHECK(max_abs_diff(a.inverse(), pseudo_inverse(be)) < 1e-12);
  CHECK(max_abs_diff(Vec6(be * a.allocate(tau)), tau) < 1e-10);
  a.set_strategy(AllocationStrategy::kMinMax);
  const Vec8 um = a.allocate(tau);
  CHECK(max_abs_diff(Vec6(be * um), tau) < 1e-9);
  CHECK(um.cwiseAbs().maxCoeff() <= Vec8(pseudo_inverse(be) * tau).cwiseAbs().maxCoeff() + 1e-12);
  a.set_strategy(AllocationStrategy::kPseudoInverse);

  // Rank lost: every vertical thruster dead → false; the rank guard gives up heave, roll and pitch (the vertical
  // four's axes) and still delivers surge, sway and yaw through the horizontal four, none to the dead.
  Vec8 lost;
  lost << 1, 1, 1, 1, 0, 0, 0, 0;
  CHECK_FALSE(a.set_effectiveness(lost));
  CHECK(a.weighted());
  CHECK(a.unreachable_axes() == 0b011100);
  const Vec8 u_lost = a.allocate(tau);
  CHECK(u_lost.tail<4>().cwiseAbs().maxCoeff() < 1e-12);
  const Vec6 w_lost = b * u_lost;
  for (int i : {0, 1, 5}) CHECK(w_lost(i) == Approx(tau(i)).margin(1e-9));
  // T1 and T3 dead: T2 and T4 are antiparallel, x/y/yaw keep only two directions → rank 5.
  Vec8 lost2;
  lost2 << 0, 1, 0, 1, 1, 1, 1, 1;
  CHECK_FALSE(a.set_effectiveness(lost2));
  // Non-finite estimate.
  Vec8 nan = Vec8::Ones();
  nan(2) = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(a.set_effectiveness(nan));
  CHECK_FALSE(a.weighted());
  // One dead thruster keeps rank 6 (nullity 2 of B Ê).
  Vec8 one_dead = Vec8::Ones();
  one_dead(0) = 0.0;
  CHECK(a.set_effectiveness(one_dead));
  CHECK(a.weighted());
  CHECK(max_abs_diff(Vec6(b * one_dead.asDiagonal() * a.allocate(tau)), tau) < 1e-10);
  // Back to passive.
  CHECK(a.set_effectiveness(std::nullopt));
  CHECK_FALSE(a.weighted());
  CHECK(max_abs_diff(a.inverse(), pseudo_inverse(b)) < 1e-15);
}

TEST_CASE("SeparableMinMax reaches the generic LP's optimum on ODIN's split B", "[allocation]") {
  const Mat68 b = odin_b();
  Vec8 weak;
  weak << 0.83, 1, 0.83, 1, 0.5, 1, 1, 0.9;
  Vec8 one_dead;
  one_dead << 1, 1, 1, 1, 1, 0, 1, 1;  // a dead vertical thruster: its column is zero
  std::mt19937_64 g(2024);
  for (const Vec8& e : {Vec8(Vec8::Ones()), weak, one_dead}) {
    const Mat68 be = b * e.asDiagonal();
    const Mat86 bp = pseudo_inverse(be);
    const Mat82 n = null_space_basis(be);
    const SeparableMinMax sep(be, n);
    INFO("effectiveness = " << e.transpose());
    REQUIRE(sep.valid());
    for (int trial = 0; trial < 200; ++trial) {
      const Vec6 tau = random_vec<6>(g, -120.0, 120.0);
      const Vec8 fast = sep.solve(bp * tau);
      const Vec8 lp = minmax_allocate(bp, n, tau);
      CHECK(max_abs_diff(Vec6(be * fast), tau) < 1e-9);
      CHECK(fast.cwiseAbs().maxCoeff() == Approx(lp.cwiseAbs().maxCoeff()).margin(1e-9));
    }
  }
}

TEST_CASE("SeparableMinMax refuses a B that does not split", "[allocation]") {
  std::mt19937_64 g(5);
  Mat68 dense;
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 8; ++c) dense(r, c) = std::uniform_real_distribution<double>(-1, 1)(g);
  CHECK_FALSE(SeparableMinMax(dense, null_space_basis(dense)).valid());
  // The Allocator still gives the min-max answer through the generic LP.
  Allocator a(dense, AllocationStrategy::kMinMax);
  const Vec6 tau = random_vec<6>(g, -50.0, 50.0);
  const Vec8 u = a.allocate(tau);
  CHECK(max_abs_diff(Vec6(dense * u), tau) < 1e-9);
  CHECK(u.cwiseAbs().maxCoeff() ==
        Approx(minmax_allocate(pseudo_inverse(dense), null_space_basis(dense), tau).cwiseAbs().maxCoeff()).margin(1e-9));
}

TEST_CASE("saturation-aware allocations: min-max when the demand fits, within the limit when it does not",
          "[allocation][saturation]") {
  const Mat68 b = odin_b();
  constexpr double kUmax = 150.0;
  std::mt19937_64 g(12);
  for (const AllocationStrategy s : {AllocationStrategy::kScaled, AllocationStrategy::kPrioritized}) {
    Allocator a(b, s);
    a.set_limit(kUmax);
    Allocator minmax(b, AllocationStrategy::kMinMax);
    for (int trial = 0; trial < 40; ++trial) {
      const Vec6 tau = random_vec<6>(g, -150.0, 150.0);
      const Vec8 m = minmax.allocate(tau);
      const Vec8 u = a.allocate(tau);
      INFO("strategy " << static_cast<int>(s) << ", tau = " << tau.transpose());
      if (m.cwiseAbs().maxCoeff() <= kUmax) CHECK(max_abs_diff(u, m) < 1e-12);
      CHECK(u.cwiseAbs().maxCoeff() <= kUmax + 1e-9);
    }
  }
}

TEST_CASE("scaled: beyond the limit B u is the largest multiple of tau any command within the limit gives",
          "[allocation][saturation]") {
  const Mat68 b = odin_b();
  constexpr double kUmax = 150.0;
  Allocator a(b, AllocationStrategy::kScaled);
  a.set_limit(kUmax);
  const Allocator minmax(b, AllocationStrategy::kMinMax);
  std::mt19937_64 g(13);
  for (int trial = 0; trial < 40; ++trial) {
    const Vec6 tau = random_vec<6>(g, -2000.0, 2000.0);
    const double peak = minmax.allocate(tau).cwiseAbs().maxCoeff();
    REQUIRE(peak > kUmax);
    const Vec8 u = a.allocate(tau);
    CHECK(u.cwiseAbs().maxCoeff() == Approx(kUmax).epsilon(1e-12));
    // min-max's peak is the least for B u = tau, and linear in tau: kUmax / peak is the best share.
    CHECK(max_abs_diff(Vec6(b * u), Vec6(tau * (kUmax / peak))) < 1e-9);
  }
}

TEST_CASE("prioritized: depth first, then roll and pitch, then yaw, then surge and sway", "[allocation][saturation]") {
  const Mat68 b = odin_b();
  constexpr double kUmax = 150.0;
  Allocator a(b, AllocationStrategy::kPrioritized);
  a.set_limit(kUmax);
  const Allocator minmax(b, AllocationStrategy::kMinMax);
  SECTION("heave alone beyond the limit: only heave, at the largest share that fits") {
    Vec6 tau;
    tau << 100, -80, 2000, 30, -20, 40;
    const Vec8 u = a.allocate(tau);
    const Vec6 w = b * u;
    Vec6 heave = Vec6::Zero();
    heave(2) = tau(2);
    const double share = kUmax / minmax.allocate(heave).cwiseAbs().maxCoeff();
    CHECK(w(2) == Approx(share * tau(2)).epsilon(1e-6));
    CHECK(w(3) == Approx(0.0).margin(1e-3));  // the vertical four have nothing left for roll and pitch
    CHECK(w(4) == Approx(0.0).margin(1e-3));
    // The horizontal four are not needed for heave: yaw, surge and sway are delivered whole.
    CHECK(w(5) == Approx(tau(5)).epsilon(1e-9));
    CHECK(w(0) == Approx(tau(0)).epsilon(1e-9));
    CHECK(w(1) == Approx(tau(1)).epsilon(1e-9));
    CHECK(u.cwiseAbs().maxCoeff() <= kUmax + 1e-9);
  }
  SECTION("heave, roll, pitch and yaw fit, surge and sway do not: they are the ones cut") {
    Vec6 tau;
    tau << 1500, 900, 200, 10, -10, 20;
    REQUIRE(minmax.allocate(tau).cwiseAbs().maxCoeff() > kUmax);
    const Vec8 u = a.allocate(tau);
    const Vec6 w = b * u;
    for (int i : {2, 3, 4, 5}) CHECK(w(i) == Approx(tau(i)).margin(1e-6));
    const double share = w(0) / tau(0);
    CHECK(share < 1.0);
    CHECK(share > 0.0);
    CHECK(w(1) == Approx(share * tau(1)).epsilon(1e-9));  // surge and sway are one level: cut together
    CHECK(u.cwiseAbs().maxCoeff() == Approx(kUmax).epsilon(1e-5));
  }
}

TEST_CASE("rank guard: T1 and T2 dead, the lost wrench direction is given up and the rest delivered exactly",
          "[allocation][rank]") {
  const Mat68 b = odin_b();
  Allocator a(b);
  Vec8 e = Vec8::Ones();
  e(0) = 0.0;
  e(1) = 0.0;
  CHECK_FALSE(a.set_effectiveness(e));
  const std::uint8_t lost = a.unreachable_axes();
  // T3 and T4 alone span two of (x, y, yaw): the lost direction is T3 × T4 ∝ (−2aLz, 0, 2a²), x and yaw.
  CHECK(lost == 0b100001);
  const Mat6& p = a.reachable();
  CHECK(max_abs_diff(Mat6(p * p), p) < 1e-12);  // a projector
  CHECK(p.trace() == Approx(5.0));               // one direction lost
  const Mat68 be = b * e.asDiagonal();
  std::mt19937_64 g(21);
  for (int trial = 0; trial < 20; ++trial) {
    const Vec6 tau = random_vec<6>(g, -100.0, 100.0);
    const Vec8 u = a.allocate(tau);
    CHECK(std::abs(u(0)) < 1e-12);  // nothing for the dead
    CHECK(std::abs(u(1)) < 1e-12);
    CHECK(max_abs_diff(Vec6(be * u), Vec6(p * tau)) < 1e-9);  // the reachable part, exactly
    CHECK(u.norm() <= tau.norm() / (kMinAuthority * Eigen::JacobiSVD<Mat68>(b).singularValues().minCoeff()));
  }
  // Healthy again: full rank, nothing given up.
  CHECK(a.set_effectiveness(Vec8::Ones()));
  CHECK(a.unreachable_axes() == 0);
  CHECK(a.reachable() == Mat6::Identity());
  // A thruster at 2 % is authority too small to count on: given up as well.
  Vec8 weak = Vec8::Ones();
  weak(0) = 0.02;
  weak(1) = 0.02;
  CHECK_FALSE(a.set_effectiveness(weak));
  CHECK(a.unreachable_axes() != 0);
}

TEST_CASE("authority check: the axes no command within the limit delivers, level by level", "[allocation][authority]") {
  const Mat68 b = odin_b();
  constexpr double kUmax = 150.0;
  constexpr std::uint8_t kZ = 1u << 2, kRollPitch = (1u << 3) | (1u << 4), kSurgeSway = 0b11;
  Allocator a(b);  // B⁺: the check does not depend on the strategy
  const auto beside = [&a](const Vec6& t) { return a.short_axes(t).beside; };
  const auto alone = [&a](const Vec6& t) { return a.short_axes(t).alone; };
  Vec6 tau;
  tau << 100, -80, 2000, 30, -20, 40;
  CHECK(beside(tau) == 0);  // no limit set: nothing to judge against
  a.set_limit(kUmax);
  // Heave beyond what the vertical four give (600 N): depth is short, lost even alone. Roll and pitch alone fit, so
  // they are not named, though depth given its whole share would leave them nothing.
  CHECK(beside(tau) == kZ);
  CHECK(alone(tau) == kZ);
  // Heave just within the ring (590 N): it fits, but then the 30 and 20 N·m of roll and pitch do not fit beside it.
  // They are short, not lost: alone they fit.
  tau << 0, 0, 590, 30, -20, 0;
  CHECK(beside(tau) == kRollPitch);
  CHECK(alone(tau) == 0);
  // Surge and sway beyond the horizontal four, the rest fitting: only they are short, and lost alone too.
  tau << 1500, 900, 200, 10, -10, 20;
  CHECK(beside(tau) == kSurgeSway);
  CHECK(alone(tau) == kSurgeSway);
  // Whatever fits is never short (the B⁺ command may still exceed the limit where min-max does not); what is lost
  // alone is always short beside.
  std::mt19937_64 g(31);
  const Allocator minmax(b, AllocationStrategy::kMinMax);
  for (int trial = 0; trial < 40; ++trial) {
    const Vec6 t = random_vec<6>(g, -300.0, 300.0);
    const bool fits = minmax.allocate(t).cwiseAbs().maxCoeff() <= kUmax;
    INFO("tau = " << t.transpose());
    CHECK((beside(t) == 0) == fits);
    CHECK((alone(t) & ~beside(t)) == 0);
    CHECK(a.fits(t) == fits);
  }
  // With Ê: the vertical four at 15 % give 4 × 22.5 N = 90 N of heave, short of ODIN's 125 N trim; at 30 %, 180 N.
  tau << 0, 0, -125, 0, 0, 0;
  Vec8 e = Vec8::Ones();
  e.tail<4>().setConstant(0.15);
  CHECK(a.set_effectiveness(e));  // full rank: the rank guard has nothing to give up
  CHECK(beside(tau) == kZ);  // nothing asked of roll and pitch
  CHECK(alone(tau) == kZ);
  e.tail<4>().setConstant(0.3);
  CHECK(a.set_effectiveness(e));
  CHECK(beside(tau) == 0);
  // Non-finite demand, or the rank guard allocating: no verdict of its own.
  tau(0) = std::numeric_limits<double>::quiet_NaN();
  CHECK(beside(tau) == 0);
  Vec8 dead_pair = Vec8::Ones();
  dead_pair.head<2>().setZero();
  CHECK_FALSE(a.set_effectiveness(dead_pair));
  tau << 0, 0, 5000, 0, 0, 0;
  CHECK(beside(tau) == 0);
  CHECK(alone(tau) == 0);
}

TEST_CASE("Allocator: an estimate of all ones allocates bit for bit as no estimate", "[allocation]") {
  // The lockstep stack hands the allocator an estimate at other steps than the offline run does (before the first
  // telemetry, for one): both must give the same command to the last bit, for every strategy.
  const Mat68 b = odin_b();
  Vec6 tau;
  tau << 40, -25, 60, 3, -2, 5;
  for (const auto& n : enum_names(AllocationStrategy{})) {
    Allocator none(b, n.value), ones(b, n.value);
    REQUIRE(ones.set_effectiveness(Vec8::Ones()));
    CHECK(ones.allocate(tau) == none.allocate(tau));
    CHECK(ones.allocate(3.0 * tau) == none.allocate(3.0 * tau));  // beyond the limit too (scaled, prioritized)
    // And back: a weighted estimate, then none again.
    Vec8 e = Vec8::Ones();
    e(2) = 0.6;
    REQUIRE(ones.set_effectiveness(e));
    REQUIRE(ones.set_effectiveness(std::nullopt));
    CHECK(ones.allocate(tau) == none.allocate(tau));
  }
}
