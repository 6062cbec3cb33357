// The baseline laws beside APISM-FTC (issue 12): apism-no-rbf, the PID with anti-windup, the classic
// sliding mode with a boundary layer. Each is checked term by term on states built so the expected
// value is known in closed form.
#include <catch2/catch.hpp>
#include <Eigen/LU>

#include "auv/core/controller.hpp"
#include "auv/core/kinematics.hpp"
#include "auv/core/plant.hpp"
#include "auv/core/rigid_body.hpp"
#include "auv/core/thrusters.hpp"
#include "test_helpers.hpp"

using namespace auv;
using auv::test::max_abs_diff;

namespace {

constexpr double kDt = 0.01;  // the controller's period (s)

ApismController make(ControllerMode mode) {
  ApismParams p;
  p.mode = mode;
  return ApismController(nominal_params(OdinHull{}), configuration_matrix(odin_geometry()), p);
}

/// The reference at t and a state on it (η = ηd, ν = J⁻¹η̇d) moved by d_eta and d_nu.
struct Case {
  ReferenceSample ref;
  VehicleState x;
};
Case on_reference(double t, const Vec6& d_eta = Vec6::Zero(), const Vec6& d_nu = Vec6::Zero()) {
  Case c;
  c.ref = sample_reference(ReferenceParams{}, t);
  c.x.t = t;
  c.x.eta = c.ref.eta + d_eta;
  c.x.nu = kinematics_matrix_inverse(c.x.eta) * c.ref.eta_dot + d_nu;
  return c;
}

/// M̄J⁻¹ at the case's pose: how the PID turns an earth-frame acceleration into body forces.
Mat6 m_j_inv(const Case& c) {
  return mass_matrix(nominal_params(OdinHull{})) * kinematics_matrix_inverse(c.x.eta);
}

Vec6 axis(int i, double v) {
  Vec6 e = Vec6::Zero();
  e(i) = v;
  return e;
}

}  // namespace

TEST_CASE("apism-no-rbf is the paper's law without tau4, its network never adapts, beta-hat still does",
          "[control][baseline]") {
  ApismController paper = make(ControllerMode::kApismPaper);
  ApismController no_rbf = make(ControllerMode::kApismNoRbf);
  const RbfWeights w0 = no_rbf.weights();
  const Case c = on_reference(3.0, axis(2, 0.2), axis(0, 0.1));
  const ControlOutput p = paper.step(kDt, c.x, c.ref);
  const ControlOutput n = no_rbf.step(kDt, c.x, c.ref);
  REQUIRE(p.status == ControlStatus::kOk);
  REQUIRE(n.status == ControlStatus::kOk);
  CHECK(p.tau_nn.cwiseAbs().maxCoeff() > 1e-6);  // the network term the baseline drops is there
  CHECK(n.tau_nn == Vec6::Zero());
  CHECK(n.tau_reach == Vec6::Zero());
  CHECK(max_abs_diff(n.tau, Vec6(p.tau - p.tau_nn)) < 1e-9);
  for (int k = 0; k < 100; ++k) (void)no_rbf.step(kDt, c.x, c.ref);
  CHECK(no_rbf.weights().w == w0.w);
  CHECK(no_rbf.weights().h == w0.h);
  CHECK(no_rbf.weights().c == w0.c);
  CHECK(no_rbf.weights().b == w0.b);
  CHECK(no_rbf.beta_hat() > 0.0);
}

TEST_CASE("pid: on the reference it adds nothing to the computed torque, the integral grows by dt times the error",
          "[control][baseline]") {
  const PidParams pid = ApismParams{}.pid;
  ApismController ctl = make(ControllerMode::kPid);
  const Case on = on_reference(5.0);
  const ControlOutput o = ctl.step(kDt, on.x, on.ref);
  REQUIRE(o.status == ControlStatus::kOk);
  CHECK(o.tau_pi.cwiseAbs().maxCoeff() < 1e-9);
  CHECK(max_abs_diff(o.tau, o.tau_model) < 1e-12);

  ctl.reset();
  const double ez = 0.01;  // 1 cm deep: nothing clips
  const Case off = on_reference(5.0, axis(2, ez));
  const ControlOutput a = ctl.step(kDt, off.x, off.ref);
  const ControlOutput b = ctl.step(kDt, off.x, off.ref);
  REQUIRE(a.status == ControlStatus::kOk);
  for (bool clipped : a.clipped) REQUIRE_FALSE(clipped);
  const double w = pid.omega(2);
  // First step: Kp·e only (∫η̃ = 0), the error rate being zero on this state (ν = J⁻¹η̇d).
  CHECK(max_abs_diff(a.tau_pi, Vec6(m_j_inv(off) * axis(2, -3.0 * w * w * ez))) < 1e-9);
  // Second step: ∫η̃ = dt·e more.
  CHECK(max_abs_diff(Vec6(b.tau_pi - a.tau_pi), Vec6(m_j_inv(off) * axis(2, -w * w * w * kDt * ez))) < 1e-9);
}

TEST_CASE("pid anti-windup: the integral stops at its bound, and never grows while thrusters clip",
          "[control][baseline]") {
  const PidParams pid = ApismParams{}.pid;
  const double w = pid.omega(2);
  SECTION("bounded: omega^3 |int e| reaches max_integral_accel and stays there") {
    ApismController ctl = make(ControllerMode::kPid);
    const double ez = 0.05;
    const Case off = on_reference(5.0, axis(2, ez));
    ControlOutput o;
    // ω³·dt·e per step: the bound is reached after max_integral_accel / (ω³·dt·e) steps.
    const int steps = static_cast<int>(pid.max_integral_accel(2) / (w * w * w * kDt * ez)) + 50;
    for (int k = 0; k < steps; ++k) o = ctl.step(kDt, off.x, off.ref);
    REQUIRE(o.status == ControlStatus::kOk);
    for (bool clipped : o.clipped) REQUIRE_FALSE(clipped);
    const Vec6 expected = m_j_inv(off) * axis(2, -3.0 * w * w * ez - pid.max_integral_accel(2));
    CHECK(max_abs_diff(o.tau_pi, expected) < 1e-9);
    const ControlOutput next = ctl.step(kDt, off.x, off.ref);
    CHECK(max_abs_diff(next.tau_pi, o.tau_pi) < 1e-12);
  }
  SECTION("clipped: 50 m off, the thrusters saturate and the integral does not wind up") {
    ApismController ctl = make(ControllerMode::kPid);
    const Case far = on_reference(5.0, axis(2, 50.0));
    const ControlOutput first = ctl.step(kDt, far.x, far.ref);
    bool clipped = false;
    for (bool f : first.clipped) clipped = clipped || f;
    REQUIRE(clipped);
    ControlOutput o = first;
    for (int k = 0; k < 200; ++k) o = ctl.step(kDt, far.x, far.ref);
    CHECK(max_abs_diff(o.tau_pi, first.tau_pi) < 1e-9);
    CHECK(o.u.cwiseAbs().maxCoeff() <= ApismParams{}.umax_n);
  }
}

TEST_CASE("smc: the switching term is linear inside the boundary layer and saturates outside it",
          "[control][baseline]") {
  const SmcParams smc = ApismParams{}.smc;
  const Mat6 m = mass_matrix(nominal_params(OdinHull{}));
  for (int i : {0, 2, 5}) {
    for (double ratio : {-0.5, 0.25, 3.0, 10.0}) {
      ApismController ctl = make(ControllerMode::kSmc);
      const double delta = ratio * smc.boundary(i);
      const Case c = on_reference(7.0, Vec6::Zero(), axis(i, delta));  // η̃ = 0, so s = ν − J⁻¹η̇d = δ·e_i
      const ControlOutput o = ctl.step(kDt, c.x, c.ref);
      REQUIRE(o.status == ControlStatus::kOk);
      INFO("axis " << i << ", s = " << ratio << " φ");
      CHECK(max_abs_diff(o.s, axis(i, delta)) < 1e-9);
      const double layer = std::max(-1.0, std::min(1.0, ratio));
      CHECK(max_abs_diff(o.tau_switch, Vec6(-m * axis(i, smc.gain(i) * layer))) < 1e-9);
      CHECK(max_abs_diff(o.tau, Vec6(o.tau_model + o.tau_switch)) < 1e-12);
    }
  }
}
