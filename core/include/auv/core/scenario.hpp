#pragma once
/// Everything one run needs, as plain values: the nominal model, the true plant, the controller,
/// the reference, the fault timeline, rates and metric bands. Loaded and validated by auv_io.
#include <string>

#include "auv/core/allocation.hpp"
#include "auv/core/controller.hpp"
#include "auv/core/disturbance.hpp"
#include "auv/core/effectiveness_estimator.hpp"
#include "auv/core/faults.hpp"
#include "auv/core/metrics.hpp"
#include "auv/core/plant.hpp"
#include "auv/core/reference.hpp"
#include "auv/core/rigid_body.hpp"

namespace auv {

/// The thrusters' layout and limit.
struct ThrusterParams {
  double umax_n = kDefaultUmaxN;       ///< saturation (N): the one limit the law, plant and metrics use
  double vertical_radius_m = 0.381;    ///< L, vertical thrusters' distance from the centre (m)
  double horizontal_radius_m = 0.508;  ///< Lz, horizontal thrusters' radial distance (m)
};

/// The [project] true plant: nominal hull scaled, a disturbance and the initial state.
struct PlantParams {
  PlantScaling scaling{};                            ///< true vs nominal parameters
  DisturbanceParams disturbance = default_disturbance();  ///< τd(t)
  VehicleState initial{0.0, (Vec6() << 0.5, -1.0, 0.5, 0.1, 0.2, 0.2).finished(), Vec6::Zero()};  ///< spec §4
};

/// One complete run configuration.
struct ScenarioConfig {
  std::string name = "healthy";          ///< scenario name (reports and metrics.json)
  double duration_s = 150.0;             ///< simulated length (s)
  double controller_rate_hz = 100.0;     ///< control law rate (Hz)
  double plant_rate_hz = 1000.0;         ///< RK4 rate (Hz); a multiple of the controller rate
  OdinHull vehicle{};                    ///< the controller's nominal model
  ThrusterParams thrusters{};            ///< geometry and saturation
  PlantParams plant{};                   ///< the true plant (never seen by the controller)
  ApismParams controller{};              ///< gains and switches
  AllocationStrategy allocation = AllocationStrategy::kPseudoInverse;  ///< τ → u
  ReferenceParams reference{};           ///< ηd(t)
  FaultSchedule faults{};                ///< fault timeline
  MetricsParams metrics{};               ///< bands for spec §5
};

/// The law's parameters with the scenario's saturation: thrusters.umax_n is the one limit.
ApismParams controller_params(const ScenarioConfig& c);
/// The telemetry estimator's tuning from a scenario (time constant, saturation; the rest default).
EstimatorParams estimator_params(const ScenarioConfig& c);

/// Nominal model parameters of a scenario.
RigidBodyParams nominal_model(const ScenarioConfig& c);
/// The thruster configuration matrix B of a scenario.
Mat68 thruster_matrix(const ScenarioConfig& c);
/// The true plant model of a scenario.
PlantModel true_plant_model(const ScenarioConfig& c);

/// Name of a controller mode as written in configs ("apism", "apism-paper").
const char* to_string(ControllerMode m);
/// Name of an allocation strategy ("pseudo_inverse", "minmax").
const char* to_string(AllocationStrategy s);
/// Name of a fault kind ("effectiveness", "bias", "stuck", "dead", "intermittent").
const char* to_string(FaultKind k);

}  // namespace auv
