#pragma once
/// Everything one run needs, as plain values: the nominal model, the true plant, the controller,
/// the reference, the fault timeline, rates and metric bands. Loaded and validated by auv_io.
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "auv/core/allocation.hpp"
#include "auv/core/controller.hpp"
#include "auv/core/disturbance.hpp"
#include "auv/core/effectiveness_estimator.hpp"
#include "auv/core/faults.hpp"
#include "auv/core/metrics.hpp"
#include "auv/core/motion_fdi.hpp"
#include "auv/core/plant.hpp"
#include "auv/core/reference.hpp"
#include "auv/core/rigid_body.hpp"
#include "auv/core/sensor_noise.hpp"

namespace auv {

/// The thrusters' layout and limit.
struct ThrusterParams {
  double umax_n = kDefaultUmaxN;       ///< saturation (N): the one limit the law, plant and metrics use
  double vertical_radius_m = 0.381;    ///< L, vertical thrusters' distance from the centre (m)
  double horizontal_radius_m = 0.508;  ///< Lz, horizontal thrusters' radial distance (m)
  double lag_s = 0.0;  ///< [project] their first-order lag as calibrated (s): the controller's knowledge; 0: none
  /// [project] their dead band as calibrated (N): commands of magnitude up to it deliver nothing. The controller's
  /// knowledge, for the motion estimator's prediction; 0: none.
  double dead_band_n = 0.0;
};

/// The [project] true plant: nominal hull scaled, a disturbance and the initial state.
struct PlantParams {
  PlantScaling scaling{};                            ///< true vs nominal parameters
  DisturbanceParams disturbance = default_disturbance();  ///< τd(t)
  VehicleState initial{0.0, (Vec6() << 0.5, -1.0, 0.5, 0.1, 0.2, 0.2).finished(), Vec6::Zero()};  ///< spec §4
  ThrusterResponseParams thruster_response{};  ///< [project] real-thruster effects (off: the paper's ideal thrusters)
  SensorNoiseParams sensor_noise{};            ///< [project] noise on the sampled state (off: the true state)
};

/// [project, issue 12] Fault detection and isolation from motion: the estimator and the dither it needs.
struct FdiConfig {
  bool enabled = false;      ///< run the motion estimator (and, with active_allocation, allocate with its Ê)
  DitherParams dither{10.0, 1.3};  ///< the null-space dither, commanded only while enabled
  MotionFdiParams estimator{};     ///< its tuning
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
  FdiConfig fdi{};                       ///< [project] fault detection and isolation from motion (off)
  MetricsParams metrics{};               ///< bands for spec §5
};

/// The law's parameters with the scenario's saturation: thrusters.umax_n is the one limit.
ApismParams controller_params(const ScenarioConfig& c);
/// Where the active allocation's Ê comes from: telemetry (the thrusters' reports) unless fdi.enabled makes it the
/// motion estimate. False for the passive allocation.
inline bool allocates_from_telemetry(const ScenarioConfig& c) {
  return c.controller.active_allocation && !c.fdi.enabled;
}
/// Whether the active allocation uses the motion estimate (fdi.enabled).
inline bool allocates_from_motion(const ScenarioConfig& c) { return c.controller.active_allocation && c.fdi.enabled; }

/// Whether the plant's measured state carries sensor noise (then the truth is recorded beside it for the metrics).
inline bool has_sensor_noise(const ScenarioConfig& c) { return c.plant.sensor_noise.stddev > 0.0; }
/// The motion estimator's tuning: fdi.estimator with the thrusters' calibrated lag (thrusters.lag_s).
MotionFdiParams motion_fdi_params(const ScenarioConfig& c);
/// The telemetry estimator's tuning from a scenario (time constant, saturation; the rest default).
EstimatorParams estimator_params(const ScenarioConfig& c);

/// Nominal model parameters of a scenario.
RigidBodyParams nominal_model(const ScenarioConfig& c);
/// The thruster configuration matrix B of a scenario.
Mat68 thruster_matrix(const ScenarioConfig& c);
/// The true plant model of a scenario.
PlantModel true_plant_model(const ScenarioConfig& c);

/// One value of an enum and its name as written in configs and on command lines.
template <class E>
struct EnumName {
  E value;           ///< the enumerator
  const char* name;  ///< its config name
};

/// Controller modes by name (the first is the default).
inline constexpr std::array<EnumName<ControllerMode>, 5> kControllerModeNames{{{ControllerMode::kApism, "apism"},
                                                                              {ControllerMode::kApismPaper, "apism-paper"},
                                                                              {ControllerMode::kApismNoRbf, "apism-no-rbf"},
                                                                              {ControllerMode::kSmc, "smc"},
                                                                              {ControllerMode::kPid, "pid"}}};
/// Allocation strategies by name.
inline constexpr std::array<EnumName<AllocationStrategy>, 4> kAllocationNames{
    {{AllocationStrategy::kPseudoInverse, "pseudo_inverse"},
     {AllocationStrategy::kMinMax, "minmax"},
     {AllocationStrategy::kScaled, "scaled"},
     {AllocationStrategy::kPrioritized, "prioritized"}}};
/// Fault kinds by name.
inline constexpr std::array<EnumName<FaultKind>, 5> kFaultKindNames{{{FaultKind::kEffectiveness, "effectiveness"},
                                                                     {FaultKind::kBias, "bias"},
                                                                     {FaultKind::kStuck, "stuck"},
                                                                     {FaultKind::kDead, "dead"},
                                                                     {FaultKind::kIntermittent, "intermittent"}}};
/// Reference kinds by name.
inline constexpr std::array<EnumName<ReferenceKind>, 2> kReferenceKindNames{
    {{ReferenceKind::kHelix, "helix"}, {ReferenceKind::kSetpoint, "setpoint"}}};

/// The name table of an enum type (found by overload: `enum_names(E{})`).
constexpr const auto& enum_names(ControllerMode) { return kControllerModeNames; }
constexpr const auto& enum_names(AllocationStrategy) { return kAllocationNames; }
constexpr const auto& enum_names(FaultKind) { return kFaultKindNames; }
constexpr const auto& enum_names(ReferenceKind) { return kReferenceKindNames; }

/// The config name of an enum value, from its table ("unknown" for a value not in it).
template <class E>
constexpr const char* enum_name(E v) {
  for (const auto& n : enum_names(v))
    if (n.value == v) return n.name;
  return "unknown";
}

/// The enum value a config name stands for; empty when no value has that name.
template <class E>
constexpr std::optional<E> enum_value(std::string_view name) {
  for (const auto& n : enum_names(E{}))
    if (name == n.name) return n.value;
  return std::nullopt;
}

/// Every name of an enum, in table order (e.g. for a command line's list of choices).
template <class E>
std::vector<std::string> enum_name_list() {
  std::vector<std::string> out;
  for (const auto& n : enum_names(E{})) out.emplace_back(n.name);
  return out;
}

/// Name of a controller mode as written in configs ("apism", "apism-paper").
const char* to_string(ControllerMode m);
/// Name of an allocation strategy ("pseudo_inverse", "minmax").
const char* to_string(AllocationStrategy s);
/// Name of a fault kind ("effectiveness", "bias", "stuck", "dead", "intermittent").
const char* to_string(FaultKind k);
/// Name of a reference kind ("helix", "setpoint").
const char* to_string(ReferenceKind k);

}  // namespace auv
