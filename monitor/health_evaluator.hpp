#pragma once
/// Turns what the monitor sees into a HealthStatus: liveliness, deadline misses and alarms.
/// Pure logic (no DDS), so its thresholds can be tested without processes.
#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include "auv/core/effectiveness_estimator.hpp"
#include "auv/dds/conversion.hpp"
#include "auv/io/config.hpp"
#include "fdi_tracker.hpp"

namespace auv::monitor {

/// What the DDS statuses said at evaluation time.
struct Liveliness {
  bool controller_alive = false;  ///< a live ThrusterCommand/ControllerStatus writer
  bool plant_alive = false;       ///< a live VehicleState writer
  bool faults_alive = false;      ///< a live FaultCommand writer
  std::uint64_t deadline_misses = 0;  ///< requested deadline misses so far (all periodic topics)
  std::uint64_t rejected = 0;     ///< samples refused by validation so far
};

/// Alarm logic with thresholds from the configuration.
class HealthEvaluator {
 public:
  /// Thresholds from the stack section; umax for the saturation alarm.
  HealthEvaluator(const io::StackParams& params, const ScenarioConfig& scenario);
  /// Tracking error and the controller's own failsafe flag.
  void observe(const dds::ControllerStatusSample& s);
  /// Saturation over a sliding 1 s of simulated time; plant failsafe; Ê from delivered vs commanded.
  void observe(const dds::ThrusterStatusSample& s);
  /// A state and a command: with fdi.enabled, the motion estimate (ê on HealthStatus, the thruster-fault alarm);
  /// the estimator's update this sample completed, for the run's score (RunResults::add), else empty.
  [[nodiscard]] std::optional<FdiUpdate> observe(const dds::StateSample& s);
  [[nodiscard]] std::optional<FdiUpdate> observe(const dds::CommandSample& c);  ///< see observe(StateSample)
  /// The verdict now; seq and stamp are the caller's.
  dds::HealthSample evaluate(const Liveliness& l);
  /// Share of thruster samples at ±umax over the last second of simulated time.
  double saturation_share() const;

 private:
  io::StackParams params_;
  double umax_;
  double position_error_m_ = 0.0;
  bool controller_failsafe_ = false;
  bool clock_skew_ = false;        // the controller finds the state writer's clock off its own
  std::uint32_t unreachable_axes_ = 0;  // the axes the controller's rank guard gave up
  std::uint32_t short_axes_ = 0;        // the axes its authority check declared short
  std::uint32_t given_up_axes_ = 0;     // of those, the ones it gave up
  double clock_offset_s_ = 0.0;    // its estimate of how far (s)
  bool plant_failsafe_ = false;
  EffectivenessEstimator estimator_;           // Ê from the thruster telemetry
  double last_telemetry_t_ = -1.0;
  std::optional<FdiTracker> fdi_;              // ê from the motion, with fdi.enabled
  double period_s_;
  std::deque<std::pair<double, int>> window_;  // (sim time, thrusters at the limit)
  int window_saturated_ = 0;
};

}  // namespace auv::monitor
