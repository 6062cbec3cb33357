// The emulated thrusters (core/thruster_response.hpp): off is the identity bit for bit, the lag's
// step response and impulse, the dead band, both slew limits, the curve's asymmetry and whole-µs
// widths, the order before the fault model, and no allocation in a step.
#include <cmath>
#include <cstring>
#include <random>

#include <catch2/catch.hpp>

#include "../support/allocation_counter.hpp"
#include "auv/core/plant.hpp"
#include "auv/core/thruster_response.hpp"
#include "auv/core/thrusters.hpp"
#include "test_helpers.hpp"

using namespace auv;

namespace {

constexpr double kH = 0.001;  // the plant's step (s)

/// bridge/config/odin-thruster.yaml's curve, written out (core tests load no files).
Calibration odin_calibration() {
  ThrusterCalibration c;
  const double fwd[][2] = {{1.72, 1540}, {5.16, 1560}, {15.71, 1600}, {33.42, 1650}, {54.28, 1700},
                           {79.14, 1750}, {106.59, 1800}, {128.29, 1850}, {150.00, 1900}};
  const double rev[][2] = {{-1.43, 1460}, {-4.28, 1440}, {-12.85, 1400}, {-26.86, 1350}, {-43.71, 1300},
                           {-62.85, 1250}, {-83.45, 1200}, {-101.43, 1150}, {-117.16, 1100}};
  for (const auto& p : fwd) c.forward.points[c.forward.size++] = {p[0], p[1]};
  for (const auto& p : rev) c.reverse.points[c.reverse.size++] = {p[0], p[1]};
  Calibration cal;
  cal.thrusters.fill(c);
  return cal;
}

Vec8 constant(double u) { return Vec8::Constant(u); }

PlantModel default_plant() {
  return make_plant_model(scaled_params(nominal_params(OdinHull{}), PlantScaling{}), odin_geometry(), 150.0,
                          default_disturbance());
}

}  // namespace

TEST_CASE("thruster response: off is the identity, bit for bit, whatever else is set", "[core][thruster_response]") {
  ThrusterResponseParams off;
  off.lag_s = 0.2;
  off.dead_band_n = 5.0;
  off.slew_n_per_s = 10.0;
  off.calibration = odin_calibration();
  ThrusterResponse r(off);
  CHECK_FALSE(r.enabled());
  std::mt19937_64 g(7);
  for (int k = 0; k < 100; ++k) {
    const Vec8 u = test::random_vec<8>(g, -200.0, 200.0);
    const Vec8 out = r.step(u, kH);
    for (int i = 0; i < kThrusters; ++i) CHECK(std::memcmp(&out(i), &u(i), sizeof(double)) == 0);
  }

  // The plant with the response off gives the very states of the plant without one.
  PlantModel with = default_plant();
  with.thruster_response = off;
  FaultSchedule faults;
  faults.add(FaultEvent{1, FaultKind::kEffectiveness, 0.83, 0.5});
  const VehicleState x0{0.0, (Vec6() << 0.5, -1.0, 0.5, 0.1, 0.2, 0.2).finished(), Vec6::Zero()};
  PlantSimulator a(default_plant(), x0, faults), b(with, x0, faults);
  for (int k = 0; k < 2000; ++k) {
    if (k % 10 == 0) {
      const Vec8 u = test::random_vec<8>(g, -150.0, 150.0);
      a.set_command(u);
      b.set_command(u);
    }
    a.step(kH);
    b.step(kH);
  }
  const VehicleState sa = a.state(), sb = b.state();
  CHECK(sa.t == sb.t);
  for (int i = 0; i < 6; ++i) {
    CHECK(sa.eta(i) == sb.eta(i));
    CHECK(sa.nu(i) == sb.nu(i));
  }
  for (int i = 0; i < kThrusters; ++i) CHECK(a.applied()(i) == b.applied()(i));
}

TEST_CASE("thruster response: enabled with every stage off is the identity", "[core][thruster_response]") {
  ThrusterResponseParams p;
  p.enabled = true;
  ThrusterResponse r(p);
  std::mt19937_64 g(3);
  for (int k = 0; k < 100; ++k) {
    const Vec8 u = test::random_vec<8>(g, -200.0, 200.0);
    const Vec8 out = r.step(u, kH);
    for (int i = 0; i < kThrusters; ++i) CHECK(out(i) == u(i));
  }
}

TEST_CASE("thruster response: the first-order lag reaches 63.2 % at t = τ, and its impulse is exact",
          "[core][thruster_response]") {
  ThrusterResponseParams p;
  p.enabled = true;
  p.lag_s = 0.15;
  ThrusterResponse r(p);
  double impulse = 0.0;
  const int n = static_cast<int>(std::lround(p.lag_s / kH));
  for (int k = 0; k < n; ++k) impulse += r.step(constant(100.0), kH)(0) * kH;
  // y(τ) = u(1 − e⁻¹); ∫₀^τ y dt = u·τ·e⁻¹ (the applied thrust is the lag's mean over each step).
  CHECK(r.thrust()(0) == Approx(100.0 * (1.0 - std::exp(-1.0))).epsilon(1e-12));
  CHECK(r.thrust()(0) == Approx(63.212).margin(1e-3));
  CHECK(impulse == Approx(100.0 * p.lag_s * std::exp(-1.0)).epsilon(1e-10));
  // Not the end value: the applied thrust of a step lies between its start and end states.
  const double before = r.thrust()(0);
  const double applied = r.step(constant(100.0), kH)(0);
  CHECK(applied > before);
  CHECK(applied < r.thrust()(0));
  // The same time constant at another step length: h does not change the response at t = τ.
  ThrusterResponse coarse(p);
  for (int k = 0; k < 15; ++k) coarse.step(constant(100.0), 0.01);
  CHECK(coarse.thrust()(0) == Approx(100.0 * (1.0 - std::exp(-1.0))).epsilon(1e-12));
}

TEST_CASE("thruster response: the dead band delivers nothing up to d, then the command", "[core][thruster_response]") {
  ThrusterResponseParams p;
  p.enabled = true;
  p.dead_band_n = 5.0;
  ThrusterResponse r(p);
  Vec8 u;
  u << 4.9, -4.9, 5.0, -5.0, 5.1, -5.1, 0.0, std::nan("");
  const Vec8 out = r.step(u, kH);
  CHECK(out(0) == 0.0);
  CHECK(out(1) == 0.0);
  CHECK(out(2) == 0.0);
  CHECK(out(3) == 0.0);
  CHECK(out(4) == 5.1);
  CHECK(out(5) == -5.1);
  CHECK(out(6) == 0.0);
  CHECK(out(7) == 0.0);  // a non-finite command delivers nothing and leaves no state behind
  CHECK(r.step(constant(20.0), kH)(7) == 20.0);
}

TEST_CASE("thruster response: the thrust slew limit ramps at r N/s", "[core][thruster_response]") {
  ThrusterResponseParams p;
  p.enabled = true;
  p.slew_n_per_s = 100.0;
  ThrusterResponse r(p);
  CHECK(r.step(constant(50.0), kH)(0) == Approx(0.1));
  for (int k = 1; k < 250; ++k) r.step(constant(50.0), kH);
  CHECK(r.thrust()(0) == Approx(25.0));
  for (int k = 0; k < 250; ++k) r.step(constant(50.0), kH);
  CHECK(r.thrust()(0) == Approx(50.0));
  CHECK(r.step(constant(50.0), kH)(0) == 50.0);  // there: no overshoot
  CHECK(r.step(constant(-50.0), kH)(0) == Approx(49.9));
}

TEST_CASE("thruster response: the calibration's curve, width slew and whole-µs widths", "[core][thruster_response]") {
  ThrusterResponseParams p;
  p.enabled = true;
  p.calibration = odin_calibration();
  const ThrusterCalibration& c = p.calibration->thrusters[0];
  ThrusterResponse r(p);
  CHECK(r.width_us()(0) == 1500.0);
  // The width moves 4000 µs/s · 1 ms = 4 µs a step: the first steps are still inside the ESC's band.
  Vec8 out = r.step(constant(100.0), kH);
  CHECK(r.width_us()(0) == 1504.0);
  CHECK(out(0) == 0.0);
  for (int k = 1; k < 10; ++k) out = r.step(constant(100.0), kH);
  CHECK(r.width_us()(0) == 1540.0);
  CHECK(out(0) == Approx(1.72));
  for (int k = 0; k < 200; ++k) out = r.step(constant(100.0), kH);
  // Settled at the whole-µs width the bridge sends: the curve's thrust there, not exactly 100 N.
  CHECK(r.width_us()(0) == std::round(thrust_to_pwm(c, 100.0)));
  CHECK(out(0) == pwm_to_thrust(c, r.width_us()(0)));
  CHECK(out(0) == Approx(100.0).margin(0.3));
  CHECK(out(0) != 100.0);

  SECTION("forward and reverse differ: full forward gives 150 N, full reverse only −117.16 N") {
    ThrusterResponse a(p), b(p);
    for (int k = 0; k < 400; ++k) {
      a.step(constant(200.0), kH);
      b.step(constant(-200.0), kH);
    }
    CHECK(a.thrust()(0) == Approx(150.0));
    CHECK(b.thrust()(0) == Approx(-117.16));
    ThrusterResponse f(p), v(p);
    for (int k = 0; k < 400; ++k) {
      f.step(constant(60.0), kH);
      v.step(constant(-60.0), kH);
    }
    CHECK(f.thrust()(0) == Approx(60.0).margin(0.3));
    CHECK(v.thrust()(0) == Approx(-60.0).margin(0.3));
    CHECK(f.width_us()(0) - 1500.0 < 1500.0 - v.width_us()(0));  // reverse needs the wider pulse
  }
  SECTION("a command the whole-µs width cannot carry delivers nothing") {
    ThrusterResponse s(p);
    for (int k = 0; k < 20; ++k) out = s.step(constant(0.05), kH);  // width 1525.44 → 1525: in the band
    CHECK(s.width_us()(0) == 1525.0);
    CHECK(out(0) == 0.0);
  }
}

TEST_CASE("thruster response: before the fault model, and no allocation in a step", "[core][thruster_response]") {
  ThrusterResponseParams p;
  p.enabled = true;
  p.lag_s = 0.1;
  p.dead_band_n = 2.0;
  p.slew_n_per_s = 500.0;
  p.calibration = odin_calibration();
  PlantModel m = default_plant();
  m.thruster_response = p;
  FaultSchedule faults;
  faults.add(FaultEvent{1, FaultKind::kEffectiveness, 0.5, 0.0});
  faults.add(FaultEvent{2, FaultKind::kStuck, 40.0, 0.0});
  const VehicleState x0{0.0, Vec6::Zero(), Vec6::Zero()};
  PlantSimulator plant(m, x0, faults);
  ThrusterResponse alone(p);
  const Vec8 u = (Vec8() << 80, 80, -60, 30, 3, -1, 120, -140).finished();
  plant.set_command(u);
  int order_ok = 0;  // counted, not CHECKed, inside the loop: Catch's assertions allocate
  const std::size_t before = g_allocations.load();
  for (int k = 0; k < 1000; ++k) {  // 1 s: the slew (0.24 s to −117 N) and ten lag time constants
    plant.step(kH);
    const Vec8 delivered = alone.step(u, kH);
    order_ok += plant.applied()(0) == 0.5 * delivered(0) &&  // effectiveness acts on what the thruster delivers
                plant.applied()(1) == 40.0 &&                // a stuck thruster is stuck whatever the lag
                plant.applied()(2) == delivered(2);
  }
  const std::size_t allocations = g_allocations.load() - before;
  CHECK(order_ok == 1000);
  if (AUV_COUNT_ALLOCATIONS) CHECK(allocations == 0);
  CHECK(plant.applied()(4) == Approx(3.0).margin(0.2));
  CHECK(plant.applied()(5) == 0.0);  // inside the dead band
  CHECK(plant.applied()(7) == Approx(-117.16).margin(0.1));  // beyond the reverse curve's end (lag nearly settled)
}
