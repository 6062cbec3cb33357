#pragma once
/// The offline closed loop: controller at its rate, true plant at 1 kHz, zero-order hold between.
/// No I/O: every controller step is handed to a sink, which decides what to keep.
#include <functional>
#include <optional>

#include "auv/core/controller.hpp"
#include "auv/core/effectiveness_estimator.hpp"
#include "auv/core/metrics.hpp"
#include "auv/core/motion_fdi.hpp"
#include "auv/core/plant.hpp"
#include "auv/core/scenario.hpp"

namespace auv {

/// One controller step of a run: what the plant was, what the controller did, what was applied.
struct StepRecord {
  VehicleState state;          ///< the state the controller measured at t (the plant's, plus the sensor noise if any)
  VehicleState truth;          ///< the plant's true state at t (what the metrics judge)
  ReferenceSample reference;   ///< ηd and its derivatives at t
  ControlOutput control;       ///< the controller's output
  Vec8 applied = Vec8::Zero();          ///< thrust delivered over the following hold (N)
  Vec8 effectiveness = Vec8::Ones();    ///< E in force over that hold
  std::optional<FdiEstimate> fdi;       ///< the motion estimator after this step (fdi.enabled only)
};

/// Closed-loop simulation of a scenario.
class Simulation {
 public:
  /// Builds the plant and controller; the config must have been validated.
  explicit Simulation(const ScenarioConfig& config);
  /// Number of plant steps per controller step.
  int substeps() const { return substeps_; }
  /// Runs to the configured duration, calling sink once per controller step, and stops after the
  /// first step whose measured state has diverged (check_divergence): that step is still handed to
  /// the sink, and its divergence is returned. Empty: the run reached its end.
  std::optional<Divergence> run(const std::function<void(const StepRecord&)>& sink);
  /// One controller period: control step, then `substeps` plant steps; fills rec.
  void advance(StepRecord& rec);
  /// Current simulated time (s).
  double time() const { return plant_.state().t; }

 private:
  ScenarioConfig config_;
  PlantSimulator plant_;
  ApismController controller_;
  EffectivenessEstimator estimator_;  // active allocation from telemetry
  SensorNoise noise_;                 // what the controller measures
  MotionFdi fdi_;                     // fdi.enabled only
  int substeps_;
  double h_;
  double dt_;
};

}  // namespace auv
