// APISM-FTC controller (spec §3): ν_c and its analytic rate, the law's terms, adaptation, guards.
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <catch2/catch.hpp>
#include <Eigen/LU>

#include "auv/core/angles.hpp"
#include "auv/core/controller.hpp"
#include "auv/core/kinematics.hpp"
#include "auv/core/plant.hpp"
#include "auv/core/thrusters.hpp"
#include "test_helpers.hpp"

using namespace auv;
using auv::test::max_abs_diff;
using auv::test::random_vec;

namespace {

const Vec6 kK1 = ApismParams{}.k1;
const Vec6 kK2 = ApismParams{}.k2;

ReferenceParams helix() { return ReferenceParams{}; }

Vec6 eta0() { return (Vec6() << 0.5, -1.0, 0.5, 0.1, 0.2, 0.2).finished(); }

/// Smooth body velocity ν(t) for the synthetic trajectory.
Vec6 nu_of(double t) {
  Vec6 v;
  v << 0.3 * std::sin(0.7 * t) + 0.1, 0.2 * std::cos(0.5 * t), 0.1 * std::sin(0.3 * t + 1.0),
      0.2 * std::sin(1.1 * t), 0.15 * std::cos(0.9 * t), 0.25 * std::sin(0.4 * t) + 0.1;
  return v;
}

/// y = [η; ∫η̃]: η̇ = J(η)ν(t), d/dt ∫η̃ = η − ηd(t) (no wrap crossing on this trajectory).
Eigen::Matrix<double, 12, 1> ydot(double t, const Eigen::Matrix<double, 12, 1>& y) {
  Eigen::Matrix<double, 12, 1> d;
  const Vec6 eta = y.head<6>();
  d.head<6>() = pose_rate(eta, nu_of(t));
  d.tail<6>() = pose_error(eta, sample_reference(helix(), t).eta);
  return d;
}

Eigen::Matrix<double, 12, 1> integrate_to(double t_end, double h) {
  Eigen::Matrix<double, 12, 1> y;
  y << eta0(), Vec6::Zero();
  const long n = std::lround(t_end / h);
  for (long k = 0; k < n; ++k) {
    const double t = k * h;
    const auto k1 = ydot(t, y);
    const auto k2 = ydot(t + h / 2, y + h / 2 * k1);
    const auto k3 = ydot(t + h / 2, y + h / 2 * k2);
    const auto k4 = ydot(t + h, y + h * k3);
    y += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return y;
}

Vec6 nu_c_at(double t, const Eigen::Matrix<double, 12, 1>& y) {
  const ReferenceSample r = sample_reference(helix(), t);
  const Vec6 eta = y.head<6>();
  return virtual_velocity(eta, r, pose_error(eta, r.eta), y.tail<6>(), kK1, kK2);
}

ApismController make_controller(ControllerMode mode) {
  ApismParams p;
  p.mode = mode;
  return ApismController(nominal_params(OdinHull{}), configuration_matrix(odin_geometry()), p);
}

}  // namespace

TEST_CASE("pose_error wraps the angles only", "[control]") {
  Vec6 eta, d;
  eta << 10, 0, 0, kPi - 0.1, 0.0, -kPi + 0.05;
  d << -10, 0, 0, -kPi + 0.1, 0.0, kPi - 0.05;
  const Vec6 e = pose_error(eta, d);
  CHECK(e(0) == 20.0);
  CHECK(e(3) == Approx(-0.2));
  CHECK(e(5) == Approx(0.1));
}

TEST_CASE("virtual_velocity is (12): nu_c = J^-1 (eta_dot_d - K1 e - K2 int e)", "[control]") {
  std::mt19937_64 g(4);
  for (int k = 0; k < 20; ++k) {
    const Vec6 eta = auv::test::random_pose(g);
    const ReferenceSample r = sample_reference(helix(), 3.0 * k);
    const Vec6 e = pose_error(eta, r.eta);
    const Vec6 I = random_vec<6>(g, -1, 1);
    const Vec6 nc = virtual_velocity(eta, r, e, I, kK1, kK2);
    const Vec6 a = r.eta_dot - kK1.cwiseProduct(e) - kK2.cwiseProduct(I);
    CHECK(max_abs_diff(Vec6(kinematics_matrix(eta) * nc), a) < 1e-12);
  }
}

TEST_CASE("analytic nu_c rate matches a finite difference on a synthetic trajectory", "[control]") {
  const double h = 1e-4, delta = 1e-3;
  for (double t : {0.5, 3.0, 7.2, 12.0}) {
    const auto ym = integrate_to(t - delta, h);
    const auto y0 = integrate_to(t, h);
    const auto yp = integrate_to(t + delta, h);
    const Vec6 fd = (nu_c_at(t + delta, yp) - nu_c_at(t - delta, ym)) / (2 * delta);
    const ReferenceSample r = sample_reference(helix(), t);
    const Vec6 eta = y0.head<6>();
    const Vec6 an = virtual_velocity_rate(eta, nu_of(t), r, pose_error(eta, r.eta), y0.tail<6>(), kK1, kK2);
    INFO("t = " << t << "\nanalytic " << an.transpose() << "\nfinite d " << fd.transpose());
    CHECK(max_abs_diff(an, fd) < 1e-5 * (1.0 + fd.cwiseAbs().maxCoeff()));
  }
}

TEST_CASE("analytic nu_c rate matches a finite difference along a closed-loop run", "[control]") {
  // Controller at 100 Hz, true plant at 1 kHz; ∫η̃ integrated by the trapezoid rule on the plant steps.
  ApismController ctl = make_controller(ControllerMode::kApism);
  const PlantModel plant = make_plant_model(scaled_params(nominal_params(OdinHull{}), PlantScaling{}),
                                            odin_geometry(), 150.0, default_disturbance());
  VehicleState init;
  init.eta = eta0();
  PlantSimulator sim(plant, init, FaultSchedule{});
  const double h = 1e-3, dt = 1e-2;
  std::vector<VehicleState> states{sim.state()};
  std::vector<Vec6> integral{Vec6::Zero()};
  Vec6 I_euler = Vec6::Zero();  // the controller's own forward-Euler ∫η̃
  for (int k = 0; k < 1500; ++k) {  // 15 s
    const VehicleState x = sim.state();
    const ReferenceSample r = sample_reference(helix(), x.t);
    const ControlOutput out = ctl.step(dt, x, r);
    REQUIRE(out.status == ControlStatus::kOk);
    // The controller's ν_c and ν̇_c are the exposed pure functions at its own state.
    REQUIRE(max_abs_diff(out.nu_c, virtual_velocity(x.eta, r, out.eta_err, I_euler, kK1, kK2)) < 1e-12);
    REQUIRE(max_abs_diff(out.nu_c_dot, virtual_velocity_rate(x.eta, x.nu, r, out.eta_err, I_euler, kK1, kK2)) <
            1e-10);
    I_euler += dt * out.eta_err;
    sim.set_command(out.u);
    for (int j = 0; j < 10; ++j) {
      const VehicleState a = sim.state();
      sim.step(h);
      const VehicleState b = sim.state();
      const Vec6 ea = pose_error(a.eta, sample_reference(helix(), a.t).eta);
      const Vec6 eb = pose_error(b.eta, sample_reference(helix(), b.t).eta);
      integral.push_back(integral.back() + 0.5 * h * (ea + eb));
      states.push_back(b);
    }
  }
  auto nu_c_at_index = [&](std::size_t i) {
    const ReferenceSample r = sample_reference(helix(), states[i].t);
    return virtual_velocity(states[i].eta, r, pose_error(states[i].eta, r.eta), integral[i], kK1, kK2);
  };
  for (double t : {0.505, 2.005, 5.555, 9.005, 14.495}) {
    const auto i = static_cast<std::size_t>(std::lround(t / h));  // mid-hold: the plant is smooth around it
    // The point is inside the recorded run (both neighbours exist) and really at time t.
    REQUIRE(i >= 1);
    REQUIRE(i + 1 < states.size());
    const VehicleState& x = states[i];
    REQUIRE(x.t == Approx(t).margin(1e-9));
    const ReferenceSample r = sample_reference(helix(), x.t);
    const Vec6 an = virtual_velocity_rate(x.eta, x.nu, r, pose_error(x.eta, r.eta), integral[i], kK1, kK2);
    const Vec6 fd = (nu_c_at_index(i + 1) - nu_c_at_index(i - 1)) / (2 * h);
    INFO("t = " << x.t << "\nanalytic " << an.transpose() << "\nfinite d " << fd.transpose());
    // The comparison is not 0 against 0: ν̇_c moves at every point checked.
    CHECK(fd.cwiseAbs().maxCoeff() > 1e-3);
    CHECK(max_abs_diff(an, fd) < 1e-4 * (1.0 + fd.cwiseAbs().maxCoeff()));
  }
}

TEST_CASE("the control law's terms follow (20) and the reaching term is apism-only", "[control]") {
  const RigidBodyParams nom = nominal_params(OdinHull{});
  const Mat6 m = mass_matrix(nom);
  const Mat68 b = configuration_matrix(odin_geometry());
  const ApismParams p;
  VehicleState x;
  x.t = 0.0;
  x.eta = eta0();
  x.nu << 0.05, -0.02, 0.01, 0.0, 0.01, -0.02;
  const ReferenceSample r = sample_reference(helix(), 0.0);
  for (ControllerMode mode : {ControllerMode::kApism, ControllerMode::kApismPaper}) {
    ApismController ctl = make_controller(mode);
    const ControlOutput o = ctl.step(0.01, x, r);
    REQUIRE(o.status == ControlStatus::kOk);
    CHECK(max_abs_diff(o.eta_err, pose_error(x.eta, r.eta)) == 0.0);
    CHECK(max_abs_diff(o.nu_err, Vec6(x.nu - o.nu_c)) == 0.0);
    CHECK(max_abs_diff(o.s, Vec6(p.k3.cwiseProduct(o.nu_err))) < 1e-15);  // ∫ν̃ = 0 at the first step
    const Vec6 tau1 = m * o.nu_c_dot + coriolis_matrix(nom, x.nu) * x.nu + damping_matrix(nom, x.nu) * x.nu +
                      restoring_force(nom, x.eta);
    CHECK(max_abs_diff(o.tau_model, tau1) < 1e-9);
    const Mat6 mk3 = m * p.k3.cwiseInverse().asDiagonal();
    CHECK(max_abs_diff(o.tau_pi, Vec6(-mk3 * o.nu_err)) < 1e-9);
    CHECK(o.tau_switch.norm() == 0.0);  // β̂(0) = 0
    const RbfWeights w0 = initial_rbf_weights(p.seed, p.initial_weight_max);
    CHECK(max_abs_diff(o.tau_nn, Vec6(-w0.w * evaluate_rbf(w0, o.s).phi)) < 1e-12);
    if (mode == ControllerMode::kApism)
      CHECK(max_abs_diff(o.tau_reach, Vec6(-mk3 * p.ks.cwiseProduct(o.s))) < 1e-9);
    else
      CHECK(o.tau_reach.norm() == 0.0);
    CHECK(max_abs_diff(o.tau, Vec6(o.tau_model + o.tau_pi + o.tau_switch + o.tau_nn + o.tau_reach)) < 1e-12);
    CHECK(max_abs_diff(o.u_raw, Vec8(pseudo_inverse(b) * o.tau)) < 1e-9);
    CHECK(max_abs_diff(o.u, saturate(o.u_raw, 150.0)) == 0.0);
    const auto fl = saturated_flags(o.u_raw, 150.0);
    for (int i = 0; i < 8; ++i) CHECK(o.clipped[static_cast<std::size_t>(i)] == fl[static_cast<std::size_t>(i)]);
    // Ξᵀ = M̄⁻¹K3 s and β̂ after the step = dt α5 ‖Ξ‖.
    const Vec6 xi = m.inverse() * p.k3.cwiseProduct(o.s);
    CHECK(o.xi_norm == Approx(xi.norm()).epsilon(1e-12));
    CHECK(o.beta_hat == Approx(0.01 * p.alpha[4] * xi.norm()).epsilon(1e-12));
    CHECK(ctl.beta_hat() == o.beta_hat);
    // Ŵ̇ = α1 Ξᵀ Φᵀ, one Euler step.
    const Mat6K w1 = w0.w + 0.01 * p.alpha[0] * xi * evaluate_rbf(w0, o.s).phi.transpose();
    CHECK((ctl.weights().w - w1).cwiseAbs().maxCoeff() < 1e-14);
    // Ĥ̇ = α2 (Ξ Ŵ Φ_H)ᵀ sᵀ.
    const RbfEvaluation ev = evaluate_rbf(w0, o.s);
    const Eigen::Matrix<double, 1, kRbfNodes> xiw = xi.transpose() * w0.w;
    const MatK6 h1 = w0.h + 0.01 * p.alpha[1] * xiw.transpose().cwiseProduct(ev.phi_z) * o.s.transpose();
    CHECK((ctl.weights().h - h1).cwiseAbs().maxCoeff() < 1e-14);
    const VecK c1 = w0.c + 0.01 * p.alpha[2] * xiw.transpose().cwiseProduct(ev.phi_c);
    CHECK((ctl.weights().c - c1).cwiseAbs().maxCoeff() < 1e-14);
    const VecK b1 = (w0.b + 0.01 * p.alpha[3] * xiw.transpose().cwiseProduct(ev.phi_b)).cwiseMax(p.min_width);
    CHECK((ctl.weights().b - b1).cwiseAbs().maxCoeff() < 1e-14);

    // Second step: τ3 = −Ξᵀ/‖Ξ‖ β̂ with the previous β̂.
    const double beta1 = ctl.beta_hat();
    const ControlOutput o2 = ctl.step(0.01, x, r);
    const Vec6 xi2 = m.inverse() * p.k3.cwiseProduct(o2.s);
    CHECK(max_abs_diff(o2.tau_switch, Vec6(-xi2 / xi2.norm() * beta1)) < 1e-12);
    CHECK(max_abs_diff(o2.s, Vec6(0.01 * o.nu_err + p.k3.cwiseProduct(o2.nu_err))) < 1e-14);

    // reset() returns to the initial state.
    ctl.reset();
    CHECK(ctl.beta_hat() == 0.0);
    CHECK((ctl.weights().w - w0.w).cwiseAbs().maxCoeff() == 0.0);
    const ControlOutput o3 = ctl.step(0.01, x, r);
    CHECK(max_abs_diff(o3.tau, o.tau) == 0.0);
  }
}

TEST_CASE("project switches: boundary layer and leakage (off in apism-paper)", "[control]") {
  ApismParams p;
  p.boundary_layer = 1e6;  // far larger than ‖Ξ‖
  p.leakage = 0.5;
  const RigidBodyParams nom = nominal_params(OdinHull{});
  VehicleState x;
  x.eta = eta0();
  const ReferenceSample r = sample_reference(helix(), 0.0);
  ApismController ctl(nom, configuration_matrix(odin_geometry()), p);
  ctl.step(0.01, x, r);
  const double beta1 = ctl.beta_hat();
  const ControlOutput o = ctl.step(0.01, x, r);
  const Vec6 xi = mass_matrix(nom).inverse() * p.k3.cwiseProduct(o.s);
  CHECK(max_abs_diff(o.tau_switch, Vec6(-xi / 1e6 * beta1)) < 1e-15);
  CHECK(o.beta_hat == Approx(beta1 + 0.01 * p.alpha[4] * (xi.norm() - 0.5 * beta1)).epsilon(1e-12));

  p.mode = ControllerMode::kApismPaper;
  ApismController paper(nom, configuration_matrix(odin_geometry()), p);
  paper.step(0.01, x, r);
  const double pb1 = paper.beta_hat();
  const ControlOutput q = paper.step(0.01, x, r);
  const Vec6 xq = mass_matrix(nom).inverse() * p.k3.cwiseProduct(q.s);
  CHECK(max_abs_diff(q.tau_switch, Vec6(-xq / xq.norm() * pb1)) < 1e-12);  // no boundary layer
  CHECK(q.beta_hat == Approx(pb1 + 0.01 * p.alpha[4] * xq.norm()).epsilon(1e-12));  // no leakage
}

TEST_CASE("the controller commands zero thrust on bad input and singular attitude", "[control]") {
  ApismController ctl = make_controller(ControllerMode::kApism);
  const ReferenceSample r = sample_reference(helix(), 0.0);
  VehicleState x;
  x.eta = eta0();
  x.nu(2) = std::numeric_limits<double>::quiet_NaN();
  ControlOutput o = ctl.step(0.01, x, r);
  CHECK(o.status == ControlStatus::kNonFiniteInput);
  CHECK(o.u.norm() == 0.0);
  x.nu.setZero();
  o = ctl.step(0.0, x, r);
  CHECK(o.status == ControlStatus::kNonFiniteInput);
  ReferenceSample bad = r;
  bad.eta_ddot(0) = std::numeric_limits<double>::infinity();
  CHECK(ctl.step(0.01, x, bad).status == ControlStatus::kNonFiniteInput);
  x.eta(4) = kPi / 2.0;
  o = ctl.step(0.01, x, r);
  CHECK(o.status == ControlStatus::kSingularAttitude);
  CHECK(o.u.norm() == 0.0);
  // Nothing adapted meanwhile.
  CHECK(ctl.beta_hat() == 0.0);
  const RbfWeights w0 = initial_rbf_weights(1);
  CHECK((ctl.weights().w - w0.w).cwiseAbs().maxCoeff() == 0.0);
  x.eta = eta0();
  CHECK(ctl.step(0.01, x, r).status == ControlStatus::kOk);
}
