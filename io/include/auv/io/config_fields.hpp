#pragma once
/// The one field list of every configuration struct: YAML name, member, unit, allowed range and
/// meaning, in the manner of Drake's Serialize(Archive*). Loading, per-field validation, to_yaml,
/// equal() and docs/configuration.md all walk these lists; the default of a key is its member's
/// initialiser. Rules that join several fields stay explicit in validate().
///
/// A visitor V provides:
///   template <class T> void field(const Field& f, T& member);   // a leaf: number, int, bool,
///       string, enum (named by enum_names()), Eigen vector or std::array of numbers
///   template <class Body> void section(const char* key, const char* doc, Body&& body);  // a map
///   void events(const Field& f, FaultSchedule& schedule);      // the list of fault events
#include <cstdint>
#include <limits>

#include "auv/core/scenario.hpp"
#include "auv/io/config.hpp"

namespace auv::io {

/// Allowed values of a number (of each element of a list): lo..hi, either end open or closed.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();  ///< lower end
  double hi = std::numeric_limits<double>::infinity();   ///< upper end
  bool lo_open = false;                                  ///< lo itself refused
  bool hi_open = false;                                  ///< hi itself refused
  /// True when x is in the range (non-finite values are refused before this is asked).
  constexpr bool contains(double x) const { return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi); }
};

/// Any finite number.
constexpr Range any_number() { return {}; }
/// (0, hi].
constexpr Range positive(double hi = std::numeric_limits<double>::infinity()) { return {0.0, hi, true, false}; }
/// [0, hi].
constexpr Range non_negative(double hi = std::numeric_limits<double>::infinity()) { return {0.0, hi, false, false}; }
/// [lo, hi].
constexpr Range within(double lo, double hi) { return {lo, hi, false, false}; }

/// What the list says about one key.
struct Field {
  const char* key;                ///< YAML name
  const char* unit;               ///< unit of the value ("" when unitless)
  Range range;                    ///< allowed values (numbers, integers and each list element)
  const char* doc;                ///< one line: what it is
  bool required = false;          ///< must be given (fault events); otherwise the default stays
  const char* word = nullptr;     ///< a word accepted and written in place of the number word_value
  double word_value = 0.0;        ///< the number `word` stands for
};

/// Longest accepted run, and every time-out's bound (s).
inline constexpr double kMaxDurationS = 86400.0;
/// Bound of every time-out, lease and time constant (s).
inline constexpr double kMaxTimeoutS = 3600.0;
/// Longest emulated thrust lag (s): far beyond any thruster's, and beyond where fault1 is lost.
inline constexpr double kMaxLagS = 10.0;
/// Largest null-space dither (N per thruster): issue 12's bound, so the excitation stays small beside umax.
inline constexpr double kDitherMaxN = 10.0;

template <class V>
void visit_fields(V& v, OdinHull& h) {
  v.field({"mass_kg", "kg", positive(), "m̄, the hull's mass"}, h.mass_kg);
  v.field({"radius_m", "m", positive(), "r0, the sphere's radius"}, h.radius_m);
  v.field({"cg_below_centre_m", "m", any_number(), "zd, centre of gravity below the centre"}, h.cg_below_centre_m);
  v.field({"water_density", "kg/m³", positive(), "ρ1"}, h.water_density);
  v.field({"vehicle_density", "kg/m³", positive(), "ρ2"}, h.vehicle_density);
  v.field({"gravity_mps2", "m/s²", positive(), "g"}, h.gravity_mps2);
  v.field({"dt1", "N·s²/m²", non_negative(), "quadratic translational damping"}, h.lin_quad_damping);
  v.field({"dt2", "N·s/m", non_negative(), "linear translational damping"}, h.lin_damping);
  v.field({"d1", "N·m·s²", non_negative(), "quadratic rotational damping"}, h.ang_quad_damping);
  v.field({"d2", "N·m·s", non_negative(), "linear rotational damping"}, h.ang_damping);
}

template <class V>
void visit_fields(V& v, ThrusterParams& t) {
  v.field({"umax_n", "N", positive(), "saturation: the one limit the law, plant and metrics use"}, t.umax_n);
  v.field({"vertical_radius_m", "m", positive(), "L, vertical thrusters' distance from the centre"},
          t.vertical_radius_m);
  v.field({"horizontal_radius_m", "m", positive(), "Lz, horizontal thrusters' radial distance"},
          t.horizontal_radius_m);
  v.field({"lag_s", "s", non_negative(kMaxLagS),
           "[project] their first-order lag as calibrated (the controller's knowledge: lag compensation, the motion "
           "estimator's prediction); 0: none"},
          t.lag_s);
  v.field({"dead_band_n", "N", non_negative(),
           "[project] their dead band as calibrated (the controller's knowledge: the motion estimator's prediction); "
           "0: none"},
          t.dead_band_n);
}

template <class V>
void visit_fields(V& v, DisturbanceParams& d) {
  v.field({"amplitude", "N, N·m", any_number(), "Aᵢ of τdᵢ = Aᵢ sin(ωᵢt + φᵢ)"}, d.amplitude);
  v.field({"omega_radps", "rad/s", any_number(), "ωᵢ"}, d.omega);
  v.field({"phase_rad", "rad", any_number(), "φᵢ (π/2 turns a sine into a cosine)"}, d.phase);
}

template <class V>
void visit_fields(V& v, HelixParams& h) {
  v.field({"radius_m", "m", non_negative(), "R"}, h.radius_m);
  v.field({"omega_radps", "rad/s", any_number(), "ω"}, h.omega_radps);
  v.field({"z0_m", "m", any_number(), "depth at t = 0"}, h.z0_m);
  v.field({"climb_mps", "m/s", any_number(), "depth rate ċ (positive is deeper)"}, h.climb_mps);
  v.field({"pitch_rad", "rad", any_number(), "θd (not ±π/2)"}, h.pitch_rad);
  v.field({"yaw0_rad", "rad", any_number(), "ψd at t = 0"}, h.yaw0_rad);
}

template <class V>
void visit_fields(V& v, MetricsParams& m) {
  v.field({"epsilon", "m, rad, m/s, rad/s", positive(), "pose and velocity band ε"}, m.epsilon);
  v.field({"yaw_rate_band", "rad/s", positive(), "the yaw-rate error's band"}, m.yaw_rate_band);
  v.field({"settle_hold_s", "s", non_negative(kMaxDurationS), "how long the pose band must hold to count as settled"},
          m.settle_hold_s);
}

template <class V>
void visit_fields(V& v, FaultEvent& e) {
  v.field({"thruster", "", within(1, kThrusters), "thruster id, or all", true, "all", kAllThrusters}, e.thruster);
  v.field({"kind", "", any_number(), "what fails", true}, e.kind);
  v.field({"value", "1 or N", any_number(),
           "effectiveness 0..1 (effectiveness, intermittent) or thrust (bias, stuck); dead: not needed (0)", true},
          e.value);
  v.field({"start_s", "s", non_negative(kMaxDurationS), "onset (simulated time)", true}, e.start_s);
  v.field({"ramp_s", "s", non_negative(kMaxDurationS), "0: abrupt; else linear transition time"}, e.ramp_s);
  v.field({"duration_s", "s", non_negative(kMaxDurationS), "0: permanent; else cleared at start + duration"},
          e.duration_s);
  v.field({"period_s", "s", positive(kMaxDurationS), "intermittent faults: on/off period"}, e.period_s);
  v.field({"announced", "", any_number(), "false: a silent fault, the controller is not told"}, e.announced);
}

template <class V>
void visit_fields(V& v, RealtimeParams& r) {
  v.field({"policy", "", any_number(),
           "control thread scheduling: other (normal), fifo (SCHED_FIFO; DDS's other threads stay normal)"},
          r.policy);
  v.field({"priority", "", within(0, kMaxRealtimePriority), "SCHED_FIFO priority, 1..99 with fifo, 0 with other"},
          r.priority);
  v.field({"lock_memory", "", any_number(), "mlockall the process's memory (no page fault in a step)"},
          r.lock_memory);
  v.field({"cpu", "", within(-1, kMaxCpuIndex), "pin the control thread to this CPU; -1: any"}, r.cpu);
  v.field({"dds_receive", "", any_number(),
           "with fifo: DDS's receive thread at the same priority (one receive thread): under load its samples would "
           "wait behind normal tasks"},
          r.dds_receive);
}

template <class V>
void visit_fields(V& v, StackParams& k) {
  v.field({"vehicle_id", "", within(0, std::numeric_limits<int>::max()),
           "key of every topic instance this vehicle publishes"},
          k.vehicle_id);
  v.field({"own_partition", "", any_number(),
           "a fleet: publish and subscribe in DDS partition vehicle-<vehicle_id>, so only this vehicle's processes "
           "and the monitor receive its samples; false: the default partition"},
          k.own_partition);
  v.field({"state_source_id", "", within(1, std::numeric_limits<int>::max()),
           "the navigation source (plant emulator, replay, DVL/INS) whose VehicleState the controller uses; it refuses "
           "any other"},
          k.state_source_id);
  v.field({"state_rate_hz", "Hz", positive(1e5), "VehicleState publication rate (at most rates.plant_hz)"},
          k.state_rate_hz);
  v.field({"command_timeout_s", "s", positive(kMaxTimeoutS), "plant failsafe: zero thrust when commands are older"},
          k.command_timeout_s);
  v.field({"state_max_age_s", "s", positive(kMaxTimeoutS), "controller rejects state older than this (wall, realtime)"},
          k.state_max_age_s);
  v.field({"missing_state_periods", "", within(1, 1e6), "controller commands zero thrust after this many periods without state"},
          k.missing_state_periods);
  v.field({"clock_skew_tolerance_s", "s", positive(kMaxTimeoutS),
           "controller: clock-skew alarm when the state writer's clock is further off than this (wall, realtime)"},
          k.clock_skew_tolerance_s);
  v.field({"liveliness_lease_s", "s", within(0.01, kMaxTimeoutS), "controller's manual liveliness lease"},
          k.liveliness_lease_s);
  v.field({"deadline_periods", "periods", within(1, 1000), "state/command topic deadline, in controller periods"},
          k.deadline_periods);
  v.field({"lockstep_timeout_s", "s", positive(kMaxTimeoutS), "plant's bounded wait for the answering command"},
          k.lockstep_timeout_s);
  v.field({"lockstep_cpu", "", any_number(),
           "lockstep: shared runs every thread of the plant and of the controller on one CPU of those they may use, "
           "picked by the domain id (they take turns: no parallelism lost, no wake-up across CPUs; stacks on other "
           "domains spread over the others); any: wherever the kernel puts them"},
          k.lockstep_cpu);
  v.field({"alarm_position_error_m", "m", positive(), "monitor: tracking alarm when ‖η̃₁..₃‖ exceeds this"},
          k.alarm_position_error_m);
  v.field({"alarm_saturation_fraction", "", positive(1.0), "monitor: alarm when this share of a 1 s window saturates"},
          k.alarm_saturation_fraction);
  v.field({"health_rate_hz", "Hz", positive(1000), "HealthStatus fixed publication rate (also published at once on any alarm or liveliness change)"}, k.health_rate_hz);
  v.field({"control_qos", "", any_number(),
           "realtime VehicleState/ThrusterCommand delivery; sensor_data: best-effort, a lost sample is skipped and the "
           "failsafes judge freshness; lockstep is always reliable"},
          k.control_qos);
  v.section("realtime",
            "the control thread of a realtime controller, of a realtime plant and of auv-bridge (without the "
            "permission: one warning, normal scheduling)",
            [&] { visit_fields(v, k.realtime); });
}

template <class V>
void visit_fields(V& v, ScenarioConfig& c) {
  v.field({"scenario", "", any_number(), "name in reports and metrics.json"}, c.name);
  v.field({"duration_s", "s", positive(kMaxDurationS), "simulated length"}, c.duration_s);
  v.section("rates", "loop rates", [&] {
    v.field({"controller_hz", "Hz", positive(1000), "control law rate"}, c.controller_rate_hz);
    v.field({"plant_hz", "Hz", positive(1e5), "RK4 rate: a whole multiple of controller_hz"}, c.plant_rate_hz);
  });
  v.section("vehicle", "the controller's nominal model (ODIN)", [&] { visit_fields(v, c.vehicle); });
  v.section("thrusters", "the thrusters' layout and limit", [&] { visit_fields(v, c.thrusters); });
  v.section("plant", "the true plant (never seen by the controller)", [&] {
    v.field({"mass_scale", "", positive(), "factor on the rigid-body mass"}, c.plant.scaling.mass);
    v.field({"inertia_scale", "", positive(), "factor on I"}, c.plant.scaling.inertia);
    v.field({"damping_scale", "", non_negative(), "factor on all four damping coefficients"}, c.plant.scaling.damping);
    v.section("disturbance", "τd(t)", [&] { visit_fields(v, c.plant.disturbance); });
    v.section("initial", "initial state", [&] {
      v.field({"eta", "m, rad", any_number(), "initial pose η (NED); pitch not ±π/2"}, c.plant.initial.eta);
      v.field({"nu", "m/s, rad/s", any_number(), "initial body velocity ν"}, c.plant.initial.nu);
    });
    v.section("thruster_response", "[project] real-thruster effects, off by default (docs/hardware-emulation.md)", [&] {
      ThrusterResponseParams& r = c.plant.thruster_response;
      v.field({"enabled", "", any_number(), "emulate the effects below; false: the command is delivered as it is"},
              r.enabled);
      v.field({"calibration", "", any_number(),
               "thrust curve N ↔ µs in the bridge's format (path relative to this file), or none: an ideal curve"},
              r.calibration);
      v.field({"lag_s", "s", non_negative(kMaxLagS), "τ, first-order thrust lag time constant; 0: none"}, r.lag_s);
      v.field({"dead_band_n", "N", non_negative(), "commands of magnitude up to this deliver nothing (below thrusters.umax_n); 0: none"},
              r.dead_band_n);
      v.field({"slew_n_per_s", "N/s", non_negative(), "fastest change of the delivered thrust; 0: no limit"},
              r.slew_n_per_s);
    });
    v.section("sensor_noise", "[project] Gaussian noise on the state the controller measures (off by default)", [&] {
      v.field({"stddev", "m, rad, m/s, rad/s", non_negative(1.0), "σ of each component of η and ν; 0: the true state"},
              c.plant.sensor_noise.stddev);
      v.field({"seed", "", any_number(), "seed of the noise sequence"}, c.plant.sensor_noise.seed);
    });
  });
  v.section("controller", "gains and switches (the paper's Table 1)", [&] {
    ApismParams& p = c.controller;
    v.field({"mode", "", any_number(), "law variant"}, p.mode);
    v.field({"allocation", "", any_number(), "τ → u"}, c.allocation);
    v.field({"k1", "1/s", positive(), "K1 (k1² − 4·k2 ≥ 0)"}, p.k1);
    v.field({"k2", "1/s²", positive(), "K2"}, p.k2);
    v.field({"k3", "s", positive(), "K3"}, p.k3);
    v.field({"alpha", "", positive(), "α1..α5 of (25)–(26)"}, p.alpha);
    v.field({"ks", "1/s", positive(), "[project] reaching gain Ks, apism mode only"}, p.ks);
    v.field({"boundary_layer", "", non_negative(), "[project] δ: Ξᵀ/max(‖Ξ‖, δ); 0 = off (paper)"}, p.boundary_layer);
    v.field({"leakage", "", non_negative(), "[project] σ: β̂̇ = α5(‖Ξ‖ − σβ̂); 0 = off (paper)"}, p.leakage);
    v.field({"min_width", "", positive(), "[project] projection floor of b̂j"}, p.min_width);
    v.field({"seed", "", any_number(), "seed of Ŵ, Ĥ's initial values"}, p.seed);
    v.field({"initial_weight_max", "", non_negative(), "Ŵ, Ĥ uniform in [0, this]"}, p.initial_weight_max);
    v.field({"active_allocation", "", any_number(), "[project] allocate with (BÊ)⁺ from telemetry (mode apism only)"},
            p.active_allocation);
    v.field({"estimator_time_constant_s", "s", positive(kMaxTimeoutS), "[project] Ê filter time constant"},
            p.estimator_time_constant_s);
    v.field({"give_up_lost_axes", "", any_number(), "[project] active FTC: stop integrating and adapting on the axes "
             "no command within ±umax delivers even alone"},
            p.give_up_lost_axes);
    v.section("lag_compensation", "[project] lead-lag (τs + 1)/(ατs + 1) on each command, τ = thrusters.lag_s", [&] {
      v.field({"enabled", "", any_number(), "compensate the thrusters' lag (needs thrusters.lag_s > 0)"},
              p.lag_compensation.enabled);
      v.field({"lead_ratio", "", {0.0, 1.0, true, true}, "α: the lag left, as a fraction of τ (1/α: the command's gain "
               "at high frequency)"},
              p.lag_compensation.lead_ratio);
    });
    v.section("pid", "[baseline] mode pid: a = η̈d − 3ωη̃̇ − 3ω²η̃ − ω³∫η̃, τ = M̄J⁻¹a + ḡ", [&] {
      v.field({"omega", "rad/s", positive(), "ω, bandwidth per axis (the error's triple pole at −ω)"}, p.pid.omega);
      v.field({"max_integral_accel", "m/s², rad/s²", non_negative(), "anti-windup bound of ω³|∫η̃|"},
              p.pid.max_integral_accel);
    });
    v.section("smc", "[baseline] mode smc: s = ν − J⁻¹(η̇d − Λη̃), τ = M̄ν̇_r + C̄ν + D̄ν + ḡ − M̄K sat(s/φ)", [&] {
      v.field({"lambda", "1/s", positive(), "Λ"}, p.smc.lambda);
      v.field({"gain", "m/s², rad/s²", non_negative(), "K, switching acceleration"}, p.smc.gain);
      v.field({"boundary", "m/s, rad/s", positive(), "φ, boundary layer half width of s"}, p.smc.boundary);
    });
  });
  v.section("reference", "ηd(t)", [&] {
    v.field({"kind", "", any_number(), "which trajectory"}, c.reference.kind);
    v.section("helix", "used when kind is helix", [&] { visit_fields(v, c.reference.helix); });
    v.field({"setpoint", "m, rad", any_number(), "used when kind is setpoint"}, c.reference.setpoint);
  });
  v.events({"faults", "", any_number(), "the fault timeline: a list of events"}, c.faults);
  v.section("fdi", "[project] fault detection and isolation from motion (docs/fdi.md)", [&] {
    FdiConfig& f = c.fdi;
    v.field({"enabled", "", any_number(),
             "estimate each thruster's effectiveness from the motion; with controller.active_allocation, allocate "
             "with it instead of telemetry"},
            f.enabled);
    v.section("dither", "excitation in B's null space and, opt-in, a felt yaw moment; commanded only while enabled",
              [&] {
      v.field({"amplitude_n", "N", non_negative(kDitherMaxN), "peak per thruster; 0: none"}, f.dither.amplitude_n);
      v.field({"frequency_hz", "Hz", within(0.05, 10.0), "first tone; the second at √2 × it"},
              f.dither.frequency_hz);
      v.field({"felt_yaw_moment_nm", "N·m", within(0.0, 20.0),
               "peak of a felt yaw moment at √3 × frequency_hz, through B⁺, its thrust within amplitude_n; 0: none. "
               "It lets the estimator see a uniform loss of every thruster (fdi.estimator.common_rate)"},
              f.dither.felt_yaw_moment_nm);
    });
    v.section("estimator", "the Kalman filter on [ν, e, d, θ, w, c] and its CUSUM detector", [&] {
      MotionFdiParams& e = f.estimator;
      v.field({"sensor_noise", "m/s, rad/s", positive(1.0), "σ of the measured ν it assumes"}, e.sensor_noise);
      v.field({"settle_s", "s", non_negative(kMaxDurationS), "the detector arms this long after the first sample"},
              e.settle_s);
      v.field({"disturbance_rate", "N/√s", non_negative(), "random-walk rate of the model error d"},
              e.disturbance_rate);
      v.field({"learn_rate", "1/√s", positive(), "random-walk rate of ê while it learns"}, e.learn_rate);
      v.field({"learn_window_s", "s", positive(kMaxDurationS), "ê learns this long after a detection, d held"},
              e.learn_window_s);
      v.field({"onset_variance", "", non_negative(1.0), "added to each ê's variance at a detection"},
              e.onset_variance);
      v.field({"cusum_drift", "", non_negative(), "κ: CUSUM of (NIS − 6 − κ)"}, e.cusum_drift);
      v.field({"cusum_threshold", "", positive(), "h: the alarm level"}, e.cusum_threshold);
      v.field({"common_rate", "1/√s", non_negative(1.0),
               "random-walk rate of the thrusters' common factor once armed, outside the windows too; 0: off. Only "
               "with fdi.dither.felt_yaw_moment_nm: without it the common factor drifts"},
              e.common_rate);
      v.field({"freeze_damping", "", any_number(),
               "θ taken as calibrated once the detector arms; with common_rate, else c trades against θ"},
              e.freeze_damping);
      v.field({"damping_error_sigma", "", non_negative(1.0),
               "prior σ of θ, the nominal rotational damping's relative error; 0: trust the nominal"},
              e.damping_error_sigma);
      v.field({"weight_error_sigma_n", "N", non_negative(1e4),
               "prior σ of w, the nominal net weight's error, a world-vertical force; 0: trust the nominal"},
              e.weight_error_sigma_n);
      v.field({"inconsistent_fire_share", "", {0.0, 1.0, true, false},
               "the estimate is no longer acted on once the detector fires on more than this share of the steps (over "
               "~5 s): the model does not explain the motion; 1: never"},
              e.inconsistent_fire_share);
      v.field({"settle_fire_share", "", {0.0, 1.0, true, false},
               "the estimate is refused as the detector arms when, run unarmed over the settling's last quarter, it "
               "would have fired on more than this share of the steps: the model does not explain the healthy "
               "vehicle; 1: never"},
              e.settle_fire_share);
    });
  });
  v.section("metrics", "bands of spec §5", [&] { visit_fields(v, c.metrics); });
}

template <class V>
void visit_fields(V& v, RunConfig& rc) {
  visit_fields(v, rc.scenario);
  v.section("stack", "the multi-process stack (unused offline)", [&] { visit_fields(v, rc.stack); });
}

}  // namespace auv::io
