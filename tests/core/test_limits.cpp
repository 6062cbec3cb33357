// Physical limits of an allocation under a fault (spec §4): thrust_need, reference_force, fault2's limit.
#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include "auv/core/kinematics.hpp"
#include "auv/core/limits.hpp"
#include "auv/core/thrusters.hpp"
#include "test_helpers.hpp"

using namespace auv;
using auv::test::max_abs_diff;
using auv::test::random_vec;

namespace {
PlantModel default_plant() {
  return make_plant_model(scaled_params(nominal_params(OdinHull{}), PlantScaling{}), odin_geometry(), 150.0,
                          default_disturbance());
}
FaultSchedule fault2() {
  FaultSchedule f;
  FaultEvent e;
  e.thruster = kAllThrusters;
  e.kind = FaultKind::kEffectiveness;
  e.value = 0.0;
  e.start_s = 20.0;
  e.ramp_s = 600.0;
  f.add(e);
  return f;
}
}  // namespace

TEST_CASE("thrust_need: healthy E is max|B+ tau|, uniform E scales with 1/e", "[allocation][limits]") {
  const Mat68 b = configuration_matrix(odin_geometry());
  std::mt19937_64 g(31);
  for (int k = 0; k < 20; ++k) {
    const Vec6 tau = random_vec<6>(g, -80, 80);
    const auto np = thrust_need(b, Vec8::Ones(), tau, AllocationStrategy::kPseudoInverse);
    const auto nm = thrust_need(b, Vec8::Ones(), tau, AllocationStrategy::kMinMax);
    REQUIRE(np);
    REQUIRE(nm);
    CHECK(*np == Approx(Vec8(pseudo_inverse(b) * tau).cwiseAbs().maxCoeff()).epsilon(1e-12));
    CHECK(*nm <= *np + 1e-12);
    for (double e : {0.8, 0.5, 0.1}) {
      const auto up = thrust_need(b, Vec8::Constant(e), tau, AllocationStrategy::kPseudoInverse);
      const auto um = thrust_need(b, Vec8::Constant(e), tau, AllocationStrategy::kMinMax);
      REQUIRE(up);
      REQUIRE(um);
      CHECK(*up == Approx(*np / e).epsilon(1e-9));
      CHECK(*um == Approx(*nm / e).epsilon(1e-7));
    }
  }
  // The passive B⁺ under a non-uniform fault: u = B⁺(BEB⁺)⁻¹τ delivers τ through BE.
  Vec8 e;
  e << 0.83, 1, 0.83, 1, 1, 1, 1, 1;
  Vec6 tau;
  tau << 30, -20, 60, 3, -2, 5;
  const auto n = thrust_need(b, e, tau, AllocationStrategy::kPseudoInverse);
  REQUIRE(n);
  CHECK(*n > Vec8(pseudo_inverse(b) * tau).cwiseAbs().maxCoeff() * 0.999);
  // Rank lost: no command can deliver τ.
  Vec8 dead_vertical;
  dead_vertical << 1, 1, 1, 1, 0, 0, 0, 0;
  CHECK_FALSE(thrust_need(b, dead_vertical, tau, AllocationStrategy::kPseudoInverse));
  CHECK_FALSE(thrust_need(b, dead_vertical, tau, AllocationStrategy::kMinMax));
  CHECK_FALSE(thrust_need(b, Vec8::Zero(), tau, AllocationStrategy::kMinMax));
}

TEST_CASE("reference_force is the true plant's inverse dynamics along the reference", "[limits]") {
  const PlantModel p = default_plant();
  const ReferenceParams ref;
  const double h = 1e-5;
  for (double t : {0.0, 13.0, 47.5}) {
    const ReferenceSample r = sample_reference(ref, t);
    auto nu_d = [&](double s) {
      const ReferenceSample q = sample_reference(ref, s);
      return Vec6(kinematics_matrix_inverse(q.eta) * q.eta_dot);
    };
    const Vec6 nd = nu_d(t);
    const Vec6 nd_dot = (nu_d(t + h) - nu_d(t - h)) / (2 * h);
    const Vec6 expected = mass_matrix(p.body) * nd_dot + coriolis_matrix(p.body, nd) * nd +
                          damping_matrix(p.body, nd) * nd + restoring_force(p.body, r.eta) + p.disturbance.at(t);
    CHECK(max_abs_diff(reference_force(p, r, t), expected) < 1e-6);
  }
}

TEST_CASE("fault2's physical limit: finite, and min-max lasts longer than B+", "[limits]") {
  const PlantModel p = default_plant();
  const ReferenceParams ref;
  const auto lp = physical_limit_time(p, ref, fault2(), AllocationStrategy::kPseudoInverse, 700.0);
  const auto lm = physical_limit_time(p, ref, fault2(), AllocationStrategy::kMinMax, 700.0);
  REQUIRE(lp);
  REQUIRE(lm);
  WARN("fault2 physical limit: B+ " << *lp << " s, min-max " << *lm << " s");
  CHECK(*lp > 300.0);
  CHECK(*lp < 500.0);
  CHECK(*lm > 300.0);
  CHECK(*lm < 500.0);
  CHECK(*lm > *lp);
  CHECK(*lp > 95.0);  // far past the paper's 95 s
  // Healthy thrusters: the helix never needs umax.
  CHECK_FALSE(physical_limit_time(p, ref, FaultSchedule{}, AllocationStrategy::kPseudoInverse, 150.0));
  CHECK_FALSE(physical_limit_time(p, ref, FaultSchedule{}, AllocationStrategy::kMinMax, 150.0));
  // Consistency with thrust_need: just before the limit the need is below umax, at it above.
  FaultSchedule f = fault2();
  const double t = *lp;
  const Vec6 tau = reference_force(p, sample_reference(ref, t), t);
  const auto need = thrust_need(p.b, f.evaluate(t).effectiveness, tau, AllocationStrategy::kPseudoInverse);
  REQUIRE(need);
  CHECK(*need > 150.0);
  const double t0 = t - 0.1;
  const Vec6 tau0 = reference_force(p, sample_reference(ref, t0), t0);
  const auto need0 = thrust_need(p.b, f.evaluate(t0).effectiveness, tau0, AllocationStrategy::kPseudoInverse);
  REQUIRE(need0);
  CHECK(*need0 <= 150.0);
}
