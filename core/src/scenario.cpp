#include "auv/core/scenario.hpp"

#include "auv/core/plant.hpp"
#include "auv/core/thrusters.hpp"

namespace auv {

ApismParams controller_params(const ScenarioConfig& c) {
  ApismParams p = c.controller;
  p.umax_n = c.thrusters.umax_n;
  p.dither = c.fdi.enabled ? c.fdi.dither : DitherParams{0.0, c.fdi.dither.frequency_hz};
  p.thrust_lag_s = c.thrusters.lag_s;
  return p;
}

MotionFdiParams motion_fdi_params(const ScenarioConfig& c) {
  MotionFdiParams p = c.fdi.estimator;
  p.thrust_lag_s = c.thrusters.lag_s;
  p.thrust_dead_band_n = c.thrusters.dead_band_n;
  return p;
}

EstimatorParams estimator_params(const ScenarioConfig& c) {
  EstimatorParams p;
  p.time_constant_s = c.controller.estimator_time_constant_s;
  p.umax_n = c.thrusters.umax_n;
  return p;
}

RigidBodyParams nominal_model(const ScenarioConfig& c) { return nominal_params(c.vehicle); }

Mat68 thruster_matrix(const ScenarioConfig& c) {
  return configuration_matrix(odin_geometry(c.thrusters.vertical_radius_m, c.thrusters.horizontal_radius_m));
}

PlantModel true_plant_model(const ScenarioConfig& c) {
  PlantModel m = make_plant_model(scaled_params(nominal_model(c), c.plant.scaling),
                                  odin_geometry(c.thrusters.vertical_radius_m, c.thrusters.horizontal_radius_m),
                                  c.thrusters.umax_n, c.plant.disturbance);
  m.thruster_response = c.plant.thruster_response;
  return m;
}

const char* to_string(ControllerMode m) { return enum_name(m); }
const char* to_string(AllocationStrategy s) { return enum_name(s); }
const char* to_string(FaultKind k) { return enum_name(k); }
const char* to_string(ReferenceKind k) { return enum_name(k); }

}  // namespace auv
