// The true plant (spec §1): disturbance, derivative, RK4 order, the midpoint trick of PlantSimulator.
#include <cmath>
#include <random>
#include <vector>

#include <catch2/catch.hpp>
#include <Eigen/LU>

#include "auv/core/angles.hpp"
#include "auv/core/kinematics.hpp"
#include "auv/core/plant.hpp"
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

/// A smooth variant of the plant: no |ν| terms, milder angular damping (not stiff at h = 0.04).
PlantModel smooth_plant() {
  RigidBodyParams p = scaled_params(nominal_params(OdinHull{}), PlantScaling{});
  p.lin_quad_damping = 0.0;
  p.ang_quad_damping = 0.0;
  p.ang_damping = 20.0;
  return make_plant_model(p, odin_geometry(), 150.0, default_disturbance());
}

Vec12 integrate(const PlantModel& m, Vec12 x, const Vec6& tau, double t0, double t_end, double h) {
  const long n = std::lround((t_end - t0) / h);
  for (long k = 0; k < n; ++k) x = rk4_step(m, x, tau, t0 + static_cast<double>(k) * h, h);
  return x;
}

}  // namespace

TEST_CASE("the default disturbance is the spec's tau_d(t)", "[plant]") {
  const Disturbance d(default_disturbance());
  for (double t : {0.0, 1.3, 17.0, 123.456}) {
    Vec6 e;
    e << 5 * std::sin(0.1 * t), 5 * std::cos(0.1 * t), 3 * std::sin(0.05 * t), std::sin(0.1 * t),
        std::cos(0.1 * t), std::sin(0.1 * t);
    INFO("t = " << t);
    CHECK(max_abs_diff(d.at(t), e) < 1e-14);
  }
}

TEST_CASE("Disturbance::advance gives tau_d at the midpoint and the end", "[plant]") {
  const Disturbance d(default_disturbance());
  const double h = 1e-3;
  Disturbance::PhaseState st = d.start(3.0);
  for (int k = 0; k < 5000; ++k) {
    const double t = 3.0 + k * h;
    const Disturbance::Span s = d.advance(st, t, h);
    REQUIRE(max_abs_diff(s.mid, d.at(t + 0.5 * h)) < 1e-13);
    REQUIRE(max_abs_diff(s.end, d.at(t + h)) < 1e-13);
  }
  // A step of another length recomputes the half-angle factor.
  const Disturbance::Span s = d.advance(st, 8.0, 0.25);
  CHECK(max_abs_diff(s.mid, d.at(8.125)) < 1e-13);
  CHECK(max_abs_diff(s.end, d.at(8.25)) < 1e-13);
}

TEST_CASE("plant_derivative is (J nu, M^-1 (tau - C nu - D nu - g - tau_d))", "[plant]") {
  const PlantModel m = default_plant();
  std::mt19937_64 g(21);
  for (int k = 0; k < 50; ++k) {
    Vec12 x;
    x.head<6>() = auv::test::random_pose(g);
    x.tail<6>() = random_vec<6>(g, -1.0, 1.0);
    const Vec6 tau = random_vec<6>(g, -100.0, 100.0);
    const Vec6 td = random_vec<6>(g, -5.0, 5.0);
    const Vec6 eta = x.head<6>(), nu = x.tail<6>();
    const Vec12 dx = plant_derivative(m, x, tau, td);
    CHECK(max_abs_diff(Vec6(dx.head<6>()), Vec6(kinematics_matrix(eta) * nu)) < 1e-13);
    const Vec6 lhs = mass_matrix(m.body) * dx.tail<6>() + coriolis_matrix(m.body, nu) * nu +
                     damping_matrix(m.body, nu) * nu + restoring_force(m.body, eta) + td;
    CHECK(max_abs_diff(lhs, tau) < 1e-9);
  }
  CHECK(max_abs_diff(Mat6(m.mass_inverse * mass_matrix(m.body)), Mat6::Identity()) < 1e-13);
}

TEST_CASE("RK4 converges with order 4 on a smooth problem", "[plant]") {
  const PlantModel m = smooth_plant();
  Vec12 x0;
  x0 << 0.5, -1.0, 0.5, 0.3, 0.4, 0.2, 0.4, -0.3, 0.2, 0.5, -0.4, 0.6;
  Vec6 tau;
  tau << 40, -30, 150, 2, -3, 4;
  const double t0 = 1.0, t1 = 5.0;
  const Vec12 ref = integrate(m, x0, tau, t0, t1, 1e-4);
  std::vector<double> err;
  for (double h : {0.04, 0.02, 0.01, 0.005}) err.push_back((integrate(m, x0, tau, t0, t1, h) - ref).norm());
  for (std::size_t i = 0; i + 1 < err.size(); ++i) {
    const double order = std::log2(err[i] / err[i + 1]);
    INFO("errors " << err[0] << " " << err[1] << " " << err[2] << " " << err[3] << "; pair " << i << " order "
                   << order << " ratio " << err[i] / err[i + 1]);
    CHECK(order >= 3.5);
    CHECK(order <= 4.5);
  }
  CHECK(err.back() < 1e-8);
}

TEST_CASE("PlantSimulator (midpoint trick) equals rk4_step with Disturbance::at", "[plant]") {
  const PlantModel m = default_plant();
  VehicleState init;
  init.t = 2.5;
  init.eta << 0.5, -1.0, 0.5, 0.1, 0.2, 0.2;
  init.nu << 0.1, -0.2, 0.05, 0.02, -0.01, 0.03;
  PlantSimulator sim(m, init, FaultSchedule{});
  Vec12 x;
  x << init.eta, init.nu;
  const double h = 1e-3;
  std::mt19937_64 g(5);
  double worst = 0.0;
  Vec8 held = Vec8::Zero();
  for (int k = 0; k < 3000; ++k) {
    if (k % 100 == 0) {
      held = random_vec<8>(g, -200.0, 200.0);  // beyond umax: the plant saturates
      sim.set_command(held);
    }
    const Vec6 tau = m.b * saturate(held, 150.0);
    const double t = init.t + k * h;
    x = rk4_step(m, x, tau, t, h);
    sim.step(h);
    const VehicleState s = sim.state();
    REQUIRE(s.t == Approx(init.t + (k + 1) * h).epsilon(1e-14));
    Vec12 xs;
    xs << s.eta, s.nu;
    worst = std::max(worst, (xs - x).cwiseAbs().maxCoeff() / (1.0 + x.cwiseAbs().maxCoeff()));
    REQUIRE(max_abs_diff(sim.applied(), saturate(held, 150.0)) == 0.0);
  }
  INFO("worst relative deviation " << worst);
  CHECK(worst < 1e-12);
}

TEST_CASE("PlantSimulator applies the fault state at each step's start", "[plant][faults]") {
  const PlantModel m = default_plant();
  FaultSchedule f;
  FaultEvent e;
  e.thruster = 1;
  e.kind = FaultKind::kEffectiveness;
  e.value = 0.5;
  e.start_s = 0.01;
  REQUIRE(f.add(e));
  PlantSimulator sim(m, VehicleState{}, f);
  sim.set_command(Vec8::Constant(100.0));
  for (int k = 0; k < 10; ++k) sim.step(1e-3);
  CHECK(sim.applied()(0) == 100.0);  // last step started at 0.009 s
  sim.step(1e-3);
  CHECK(sim.applied()(0) == Approx(50.0));
  CHECK(sim.fault_state().effectiveness(0) == Approx(0.5));
  CHECK(sim.applied()(1) == 100.0);
}

TEST_CASE("open-loop plant: the heavy vehicle sinks under zero thrust", "[plant]") {
  const PlantModel m = default_plant();
  PlantSimulator sim(m, VehicleState{}, FaultSchedule{});
  for (int k = 0; k < 2000; ++k) sim.step(1e-3);
  const VehicleState s = sim.state();
  CHECK(s.t == Approx(2.0));
  CHECK(s.nu(2) > 0.1);  // ~125 N heavy: w > 0 (down)
  CHECK(s.eta(2) > 0.1);
  CHECK(s.eta.allFinite());
}
