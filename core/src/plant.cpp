#include "auv/core/plant.hpp"

#include <Eigen/LU>

#include "auv/core/kinematics.hpp"

namespace auv {

PlantModel make_plant_model(const RigidBodyParams& body, const ThrusterGeometry& geometry, double umax_n,
                            const DisturbanceParams& disturbance) {
  return PlantModel{body, mass_matrix(body).inverse(), configuration_matrix(geometry), umax_n,
                    Disturbance(disturbance)};
}

Vec12 plant_derivative(const PlantModel& m, const Vec12& x, const Vec6& tau_u, const Vec6& tau_d) {
  return plant_derivative(m, x, EulerTrig(x.head<6>()), tau_u, tau_d);
}

Vec12 plant_derivative(const PlantModel& m, const Vec12& x, const EulerTrig& trig, const Vec6& tau_u,
                       const Vec6& tau_d) {
  const Vec6 nu = x.tail<6>();
  Vec12 dx;
  dx.head<6>() = pose_rate(trig, nu);
  dx.tail<6>() = m.mass_inverse * (tau_u - coriolis_force(m.body, nu) - damping_force(m.body, nu) -
                                   restoring_force(m.body, trig) - tau_d);
  return dx;
}

Vec12 rk4_step(const PlantModel& m, const Vec12& x, const Vec6& tau_u, double t, double h) {
  // Stages 2 and 3 share their time.
  return rk4_step(m, x, tau_u, m.disturbance.at(t), m.disturbance.at(t + 0.5 * h), m.disturbance.at(t + h), h);
}

Vec12 rk4_step(const PlantModel& m, const Vec12& x, const Vec6& tau_u, const Vec6& d0, const Vec6& dh,
               const Vec6& d1, double h) {
  // One set of sincos per step: later stages shift the angles by O(h) (shared by J and g).
  const EulerTrig trig(x.head<6>());
  const Vec12 k1 = plant_derivative(m, x, trig, tau_u, d0);
  const Vec12 k2 = plant_derivative(m, x + 0.5 * h * k1, trig.shifted(0.5 * h * k1.segment<3>(3)), tau_u, dh);
  const Vec12 k3 = plant_derivative(m, x + 0.5 * h * k2, trig.shifted(0.5 * h * k2.segment<3>(3)), tau_u, dh);
  const Vec12 k4 = plant_derivative(m, x + h * k3, trig.shifted(h * k3.segment<3>(3)), tau_u, d1);
  return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

PlantSimulator::PlantSimulator(PlantModel model, const VehicleState& initial, FaultSchedule faults)
    : model_(std::move(model)), faults_(faults), t0_(initial.t), t_(initial.t), response_(model_.thruster_response) {
  x_.head<6>() = initial.eta;
  x_.tail<6>() = initial.nu;
  fault_state_ = faults_.evaluate(t_);
  tau_d_ = model_.disturbance.at(t_);
  phase_ = model_.disturbance.start(t_);
}

void PlantSimulator::step(double h) {
  if (h != h_) {  // a new step length: restart the time base from here
    t0_ = t_;
    steps_ = 0;
    h_ = h;
  }
  fault_state_ = faults_.evaluate(t_);
  // Order: command → thruster response (dead band, curve, slews, lag) → fault model → applied.
  if (response_.enabled())
    applied_ = applied_thrust(fault_state_, response_.step(command_, h), model_.umax_n);
  else
    applied_ = applied_thrust(fault_state_, command_, model_.umax_n);
  const Vec6 tau_u = model_.b * applied_;
  const double t_end = t0_ + static_cast<double>(steps_ + 1) * h;
  const Disturbance::Span d = model_.disturbance.advance(phase_, t_, h);
  x_ = rk4_step(model_, x_, tau_u, tau_d_, d.mid, d.end, h);
  tau_d_ = d.end;
  ++steps_;
  t_ = t_end;
}

VehicleState PlantSimulator::state() const { return VehicleState{t_, x_.head<6>(), x_.tail<6>()}; }

}  // namespace auv
