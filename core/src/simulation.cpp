#include "auv/core/simulation.hpp"

#include <cmath>

namespace auv {

Simulation::Simulation(const ScenarioConfig& c)
    : config_(c),
      plant_(true_plant_model(c), c.plant.initial, c.faults),
      controller_(nominal_model(c), thruster_matrix(c), controller_params(c)),
      estimator_(estimator_params(c)),
      noise_(c.plant.sensor_noise),
      fdi_(nominal_model(c), thruster_matrix(c), motion_fdi_params(c)),
      substeps_(static_cast<int>(std::lround(c.plant_rate_hz / c.controller_rate_hz))),
      h_(1.0 / c.plant_rate_hz),
      dt_(1.0 / c.controller_rate_hz) {
  controller_.allocator().set_strategy(c.allocation);
}

void Simulation::advance(StepRecord& rec) {
  rec.truth = plant_.state();
  rec.state = noise_.measure(rec.truth);
  rec.reference = sample_reference(config_.reference, rec.state.t);
  rec.control = controller_.step(dt_, rec.state, rec.reference);
  plant_.set_command(rec.control.u);
  for (int k = 0; k < substeps_; ++k) plant_.step(h_);
  rec.applied = plant_.applied();
  rec.effectiveness = plant_.fault_state().effectiveness;
  if (config_.fdi.enabled) {
    fdi_.update(rec.state, rec.control.u, dt_);
    rec.fdi = fdi_.estimate();
    // From motion alone: the estimate of this period informs the next step's allocation.
    if (allocates_from_motion(config_))
      controller_.set_effectiveness_estimate(motion_allocation_estimate(fdi_.estimate()));
  } else if (allocates_from_telemetry(config_)) {
    // The telemetry of this period informs the next step's allocation, as over DDS.
    estimator_.update(rec.control.u, rec.applied, dt_);
    controller_.set_effectiveness_estimate(estimator_.estimate());
  }
}

std::optional<Divergence> Simulation::run(const std::function<void(const StepRecord&)>& sink) {
  const long steps = std::lround(config_.duration_s * config_.controller_rate_hz);
  StepRecord rec;
  for (long k = 0; k <= steps; ++k) {
    advance(rec);
    sink(rec);
    if (auto d = check_divergence(rec.truth.t, rec.truth.eta, rec.truth.nu)) return d;
  }
  return std::nullopt;
}

}  // namespace auv
