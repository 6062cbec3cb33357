// [project] effectiveness estimation from thruster telemetry (active allocation).
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "auv/core/effectiveness_estimator.hpp"
#include "auv/core/faults.hpp"

using namespace auv;

TEST_CASE("EffectivenessEstimator converges to the delivered/commanded ratio", "[estimator]") {
  EffectivenessEstimator est(EstimatorParams{0.2, 5.0, 150.0});
  CHECK(est.estimate() == Vec8::Ones());
  ThrusterFaultState f;
  f.effectiveness << 0.83, 1, 0.83, 1, 1, 0.0, 1, 0.5;
  Vec8 u;
  u << 30, -20, 25, 10, -40, 35, 60, -80;
  for (int k = 0; k < 200; ++k) est.update(u, applied_thrust(f, u, 150.0), 0.01);  // 2 s = 10 τ
  for (int i = 0; i < 8; ++i) CHECK(est.estimate()(i) == Approx(f.effectiveness(i)).margin(1e-4));
}

TEST_CASE("EffectivenessEstimator follows a first-order response with its time constant", "[estimator]") {
  EffectivenessEstimator est(EstimatorParams{0.2, 5.0, 150.0});
  Vec8 u = Vec8::Constant(50.0);
  const Vec8 half = 0.5 * u;
  for (int k = 0; k < 20; ++k) est.update(u, half, 0.01);  // t = τ
  CHECK(est.estimate()(0) == Approx(0.5 + 0.5 * std::exp(-1.0)).epsilon(1e-9));
}

TEST_CASE("EffectivenessEstimator holds its estimate when the telemetry says nothing", "[estimator]") {
  EffectivenessEstimator est(EstimatorParams{0.2, 5.0, 150.0});
  Vec8 u = Vec8::Constant(50.0);
  for (int k = 0; k < 100; ++k) est.update(u, 0.6 * u, 0.01);
  const Vec8 before = est.estimate();
  // Tiny commands: no ratio is meaningful.
  est.update(Vec8::Constant(1.0), Vec8::Zero(), 0.01);
  CHECK(est.estimate() == before);
  // Non-finite telemetry or a bad dt: ignored.
  Vec8 bad = u;
  bad(3) = std::numeric_limits<double>::quiet_NaN();
  est.update(bad, u, 0.01);
  est.update(u, Vec8::Zero(), 0.0);
  CHECK(est.estimate() == before);
  // A ratio above 1 (bias) or below 0 is clamped into [0, 1].
  for (int k = 0; k < 300; ++k) est.update(u, 2.0 * u, 0.01);
  CHECK(est.estimate().maxCoeff() <= 1.0);
  CHECK(est.estimate()(0) == Approx(1.0).margin(1e-6));
  for (int k = 0; k < 300; ++k) est.update(u, -u, 0.01);
  CHECK(est.estimate().minCoeff() >= 0.0);
  CHECK(est.estimate()(0) == Approx(0.0).margin(1e-6));
  // Saturated commands are compared with what a thruster can deliver at best: sat(u).
  EffectivenessEstimator sat(EstimatorParams{0.2, 5.0, 150.0});
  for (int k = 0; k < 300; ++k) sat.update(Vec8::Constant(400.0), Vec8::Constant(150.0), 0.01);
  CHECK(sat.estimate()(0) == Approx(1.0).margin(1e-6));
}
