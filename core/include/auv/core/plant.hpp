#pragma once
/// The true plant: M ν̇ + C(ν)ν + D(ν)ν + g(η) + τd(t) = τu, integrated with classic RK4 (spec §1).
#include "auv/core/disturbance.hpp"
#include "auv/core/faults.hpp"
#include "auv/core/rigid_body.hpp"
#include "auv/core/thruster_response.hpp"
#include "auv/core/thrusters.hpp"

namespace auv {

/// Everything the true plant needs; the controller never sees it.
struct PlantModel {
  RigidBodyParams body;           ///< the "true" parameters
  Mat6 mass_inverse;              ///< M⁻¹, precomputed
  Mat68 b;                        ///< thrust configuration matrix
  double umax_n = kDefaultUmaxN;          ///< thruster saturation (N)
  Disturbance disturbance;        ///< τd(t)
  ThrusterResponseParams thruster_response{};  ///< [project] real-thruster effects before the fault model (off: ideal)
};

/// Builds a plant model (computes M⁻¹ and B).
PlantModel make_plant_model(const RigidBodyParams& body, const ThrusterGeometry& geometry, double umax_n,
                            const DisturbanceParams& disturbance);

/// ẋ = f(x, τu, τd): [J(η)ν; M⁻¹(τu − Cν − Dν − g − τd)].
Vec12 plant_derivative(const PlantModel& m, const Vec12& x, const Vec6& tau_u, const Vec6& tau_d);

/// ẋ with the stage's Euler-angle trigonometry supplied by the caller.
Vec12 plant_derivative(const PlantModel& m, const Vec12& x, const EulerTrig& trig, const Vec6& tau_u,
                       const Vec6& tau_d);

/// One classic RK4 step of length h (s) from time t with τu held and τd evaluated at each stage.
Vec12 rk4_step(const PlantModel& m, const Vec12& x, const Vec6& tau_u, double t, double h);

/// The same with τd given at the step's start, middle and end (stages 1, 2–3 and 4).
Vec12 rk4_step(const PlantModel& m, const Vec12& x, const Vec6& tau_u, const Vec6& tau_d_start,
               const Vec6& tau_d_mid, const Vec6& tau_d_end, double h);

/// A plant instance: state, fault timeline and the held thrust command; step() never allocates.
class PlantSimulator {
 public:
  /// Starts at the given state.
  PlantSimulator(PlantModel model, const VehicleState& initial, FaultSchedule faults);
  /// Sets the command (N) held from now on (zero-order hold).
  void set_command(const Vec8& command_n) { command_ = command_n; }
  /// Advances one step of h seconds; faults are evaluated at the step's start.
  void step(double h);
  /// Current state.
  VehicleState state() const;
  /// Thrust each thruster delivered over the last step (N): the command through the thruster
  /// response (when enabled), then the fault model and saturation.
  const Vec8& applied() const { return applied_; }
  /// Thruster condition over the last step.
  const ThrusterFaultState& fault_state() const { return fault_state_; }
  /// The model.
  const PlantModel& model() const { return model_; }
  /// Replaces the fault timeline (events take effect at the simulated times they name).
  FaultSchedule& faults() { return faults_; }

 private:
  PlantModel model_;
  FaultSchedule faults_;
  Vec12 x_;
  double t0_;
  long steps_ = 0;       // t = t0_ + steps_·h_: no drift from summing h
  double h_ = 0.0;
  Vec6 tau_d_ = Vec6::Zero();  // τd at t, reused from the previous step's end stage
  Disturbance::PhaseState phase_{};  // sin/cos of the disturbance's phases at t
  double t_;
  Vec8 command_ = Vec8::Zero();
  Vec8 applied_ = Vec8::Zero();
  ThrusterFaultState fault_state_{};
  ThrusterResponse response_;  // the emulated thrusters' state (identity when not enabled)
};

}  // namespace auv
