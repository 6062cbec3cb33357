#pragma once
/// The core sample of every IDL type (idl/auv_msgs.idl) and its one description: per field its IDL name,
/// its member in the generated struct, where it lives in the core sample, its unit and its validator.
/// The kind (scalar, array, enum, string) follows from the member's type. This table drives
/// from_msg/to_msg (conversion.cpp), the recorder's topics/*.csv columns and values, and auv-tap
/// echo's lines: adding a field to a message touches the IDL and this file (its sample struct and its line).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>

#include "auv/core/controller.hpp"
#include "auv/core/device_state.hpp"
#include "auv/core/faults.hpp"
#include "auv/core/scenario.hpp"
#include "auv/core/types.hpp"
#include "auv_msgs.h"

namespace auv::dds {

// ---- the core samples ------------------------------------------------------------------------

/// A VehicleState sample: header plus the core state (state.t = sim_time).
struct StateSample {
  std::int32_t vehicle_id = 0;  ///< key
  std::uint64_t seq = 0;        ///< sample counter
  std::int64_t stamp_ns = 0;    ///< wall clock at publication
  VehicleState state;           ///< η, ν, t
  std::uint32_t source_id = 0;  ///< the navigation source that measured it (stack.state_source_id)
};

/// A ThrusterCommand sample.
struct CommandSample {
  std::int32_t vehicle_id = 0;                 ///< key
  std::uint64_t seq = 0;                       ///< sample counter
  std::uint64_t state_seq = 0;                 ///< the state this answers
  Vec8 u = Vec8::Zero();                       ///< command (N)
  std::array<bool, kThrusters> saturated{};    ///< clipped thrusters
  ControllerMode mode = ControllerMode::kApism;  ///< law that produced it
  ControlStatus status = ControlStatus::kOk;   ///< kOk or why u is zero
  std::int64_t stamp_ns = 0;                   ///< wall clock at publication
};

/// A ThrusterStatus sample: measured telemetry, and the emulator's ground truth apart (empty from a bridge).
struct ThrusterStatusSample {
  std::int32_t vehicle_id = 0;               ///< key
  std::uint64_t seq = 0;                     ///< sample counter
  double sim_time = 0.0;                     ///< simulated time (s); a bridge: the newest VehicleState's
  Vec8 commanded = Vec8::Zero();             ///< N, what the thrusters were told
  std::optional<Vec8> thrust;                ///< N, delivered thrust as the device knows it
  std::optional<Vec8> rpm;                   ///< rev/min, measured
  std::optional<Vec8> current;               ///< A, measured
  std::optional<std::array<bool, kThrusters>> thruster_alive;  ///< the device says each answers
  std::array<std::uint32_t, kThrusters> fault_code{};          ///< device fault codes, 0 = none
  std::optional<Vec8> applied;               ///< N, ground truth after the fault model (emulator only)
  std::optional<Vec8> effectiveness;         ///< true e_i in [0, 1] (emulator only)
  DeviceState device_state = DeviceState::kRunning;  ///< lifecycle of what drives the thrusters
  bool failsafe = false;                     ///< zero thrust / neutral: commands missing or stale
  std::uint64_t commands_rejected = 0;       ///< commands refused so far (never applied)
  std::int64_t stamp_ns = 0;                 ///< wall clock at publication
  std::optional<Vec6> true_eta;  ///< m, rad: the true pose at sim_time, when the published state is noisy (emulator only)
  std::optional<Vec6> true_nu;   ///< m/s, rad/s: the true body velocity, likewise
};

/// A FaultCommand sample: instance key (vehicle_id, event_id) plus the core event.
struct FaultSample {
  std::int32_t vehicle_id = 0;  ///< key
  std::int32_t event_id = 0;    ///< key
  std::int32_t timeline_size = 0;  ///< events in its timeline (an ad hoc event is a timeline of one)
  FaultEvent event;             ///< the event
};

/// Timing and rejection counters of the control loop (plain numbers, no DDS).
struct ControllerTiming {
  std::int64_t compute_time_ns = 0;     ///< last step's compute time
  std::int64_t period_mean_ns = 0;      ///< mean loop period
  std::int64_t period_max_ns = 0;       ///< longest loop period
  std::int64_t period_jitter_ns = 0;    ///< period standard deviation
  std::uint64_t deadline_misses = 0;    ///< state deadline misses seen
  std::uint64_t stale_rejected = 0;     ///< states rejected as stale/out of order
  std::uint64_t nonfinite_rejected = 0; ///< samples rejected by from_msg
  std::uint64_t loop_overruns = 0;      ///< loop periods the controller overran (not DDS deadline misses)
  std::uint64_t source_rejected = 0;    ///< states refused: another navigation source or a second live writer
  bool zero_thrust_failsafe = false;    ///< controller is commanding zero thrust
  std::optional<double> state_clock_offset_s;  ///< state writer's clock ahead of ours, less the least latency (s)
  bool clock_skew = false;              ///< |state_clock_offset_s| beyond stack.clock_skew_tolerance_s
};

/// A ControllerStatus sample.
struct ControllerStatusSample {
  std::int32_t vehicle_id = 0;  ///< key
  std::uint64_t seq = 0;        ///< sample counter
  double sim_time = 0.0;        ///< simulated time of the step (s)
  Vec6 eta_err = Vec6::Zero();  ///< η̃
  Vec6 nu_err = Vec6::Zero();   ///< ν̃
  Vec6 s = Vec6::Zero();        ///< sliding variable
  std::uint32_t unreachable_axes = 0;  ///< bit i: axis i (x, y, z, φ, θ, ψ) the controller's rank guard gave up
  std::uint32_t short_axes = 0;  ///< bit i: axis i the thrusters lack the authority for (the authority check)
  std::uint32_t given_up_axes = 0;  ///< bit i: short axis i no command delivers even alone, given up (active FTC)
  double beta_hat = 0.0;        ///< β̂
  Vec6 tau_model = Vec6::Zero();   ///< τ1
  Vec6 tau_pi = Vec6::Zero();      ///< τ2
  Vec6 tau_switch = Vec6::Zero();  ///< τ3
  Vec6 tau_nn = Vec6::Zero();      ///< τ4
  Vec6 tau_reach = Vec6::Zero();   ///< τ5
  ControllerTiming timing;         ///< loop timing
};

/// A HealthStatus sample.
struct HealthSample {
  std::int32_t vehicle_id = 0;         ///< key
  std::uint64_t seq = 0;               ///< sample counter
  std::int64_t stamp_ns = 0;           ///< wall clock at publication
  bool controller_alive = false;       ///< controller writers alive
  bool plant_alive = false;            ///< plant writers alive
  bool faults_alive = false;           ///< fault injector alive
  std::uint64_t deadline_misses = 0;   ///< total deadline misses seen by the monitor
  std::uint32_t alarms = 0;            ///< HealthAlarm bits
  std::string message;                 ///< human-readable, truncated to 128 chars on the wire
  std::optional<Vec8> effectiveness_estimate;  ///< Ê when the monitor has one
  std::optional<Vec8> motion_effectiveness;        ///< ê from the motion (fdi.enabled) once it has been updated
  std::optional<Vec8> motion_effectiveness_sigma;  ///< its standard deviations (the confidence)
};

/// A BridgeRequest sample: arm or disarm a hardware bridge.
struct BridgeRequestSample {
  std::int32_t vehicle_id = 0;                          ///< key
  std::uint64_t seq = 0;                                ///< sample counter
  BridgeRequestKind request = BridgeRequestKind::kArm;  ///< what is asked
  std::int64_t stamp_ns = 0;                            ///< wall clock when sent
  std::string requester;                                ///< who asked, truncated to 64 chars on the wire
};

/// Most characters HealthStatus.message carries.
inline constexpr std::size_t kHealthMessageMax = 128;


// ---- enums: the names, once ------------------------------------------------------------------

/// Names of a core enum in the order of its IDL twin (the IDL and core enums share their order).
template <class E>
struct EnumNames;

/// ControllerMode: the configuration's names (core to_string).
template <>
struct EnumNames<ControllerMode> {
  static constexpr int kCount = static_cast<int>(kControllerModeNames.size());  ///< enumerators
  /// The name of m.
  static const char* name(ControllerMode m) { return to_string(m); }
};
/// ControlStatus: why a command is zero thrust.
template <>
struct EnumNames<ControlStatus> {
  static constexpr int kCount = 5;  ///< enumerators
  /// The name of s.
  static const char* name(ControlStatus s) {
    static constexpr const char* kNames[kCount] = {"ok", "non-finite-input", "singular-attitude",
                                                   "non-finite-output", "no-fresh-state"};
    return kNames[static_cast<int>(s)];
  }
};
/// FaultKind: the configuration's names (core to_string).
template <>
struct EnumNames<FaultKind> {
  static constexpr int kCount = 5;  ///< enumerators
  /// The name of k.
  static const char* name(FaultKind k) { return to_string(k); }
};
/// DeviceState: the lifecycle's names.
template <>
struct EnumNames<DeviceState> {
  static constexpr int kCount = kDeviceStateCount;  ///< enumerators
  /// The name of d.
  static const char* name(DeviceState d) { return to_string(d); }
};
/// BridgeRequestKind: arm, disarm.
template <>
struct EnumNames<BridgeRequestKind> {
  static constexpr int kCount = kBridgeRequestKindCount;  ///< enumerators
  /// The name of k.
  static const char* name(BridgeRequestKind k) { return to_string(k); }
};
static_assert(auv_msgs_DEVICE_FAILSAFE + 1 == EnumNames<DeviceState>::kCount, "IDL DeviceState and core differ");
static_assert(auv_msgs_REQUEST_DISARM + 1 == EnumNames<BridgeRequestKind>::kCount, "IDL BridgeRequestKind and core differ");
static_assert(auv_msgs_PID + 1 == EnumNames<ControllerMode>::kCount, "IDL ControllerMode and core differ");
static_assert(auv_msgs_STATUS_NO_FRESH_STATE + 1 == EnumNames<ControlStatus>::kCount, "IDL ControlStatus and core differ");
static_assert(auv_msgs_INTERMITTENT + 1 == EnumNames<FaultKind>::kCount, "IDL FaultKind and core differ");
static_assert(static_cast<int>(ControlStatus::kNoFreshState) + 1 == EnumNames<ControlStatus>::kCount, "core ControlStatus grew");
static_assert(static_cast<int>(FaultKind::kIntermittent) + 1 == EnumNames<FaultKind>::kCount, "core FaultKind grew");

/// The 32 bits of a wire enum, read as bits (a wire value may be outside the enumerators).
template <class E>
std::int32_t raw_enum(const E& e) {  // by reference: copying an out-of-range enum by value is already UB
  static_assert(sizeof(E) == sizeof(std::int32_t), "idlc enums are 32-bit");
  std::int32_t v = 0;
  std::memcpy(&v, &e, sizeof v);
  return v;
}

// ---- a field ---------------------------------------------------------------------------------

/// What a field's wire value must satisfy (beyond what its kind implies: enums in range, strings terminated).
enum class Check : std::uint8_t {
  kNone,         ///< any value
  kFinite,       ///< every number finite
  kUnit,         ///< every number finite and in [0, 1]
  kNonNegative,  ///< >= 0
  kRange,        ///< in [lo, hi]
};

/// How auv-tap shows a field.
enum class TapStyle : std::uint8_t {
  kValue,     ///< label=value
  kHidden,    ///< not shown (another field shows it)
  kAge,       ///< a wall-clock stamp (ns): shown as age=…ms
  kOutOf,     ///< label=value/<the `of` field>
  kZeroAll,   ///< 0 shown as "all" (thruster ids)
  kAlarms,    ///< HealthAlarm bits: 0x…[names]
};

/// What kind of value a field holds, from its member type.
enum class FieldKind : std::uint8_t { kScalar, kArray, kEnum, kString };

/// One field of IDL type Msg. Core is a captureless accessor: (auto& sample) -> auto& the core value.
template <class Msg, class Member, class Core>
struct Field {
  using Wire = Member;                      ///< the generated C member type
  const char* name;                         ///< IDL member name
  Member Msg::*member;                      ///< the member in the generated struct
  Core core;                                ///< the value in the core sample
  const char* unit = "";                    ///< SI unit (m, rad, N, s, ns), "" for none
  Check check = Check::kNone;               ///< validator of the wire value
  double lo = 0.0, hi = 0.0;                ///< bounds of Check::kRange
  const char* csv = nullptr;                ///< CSV column (stem of an array's columns); nullptr: name
  const char* const* elems = nullptr;       ///< names of an array's CSV columns; nullptr: <csv>1..<csv>N
  const char* tap = nullptr;                ///< auv-tap label; nullptr: name
  TapStyle tap_style = TapStyle::kValue;    ///< how auv-tap shows it
  std::int32_t Msg::*of = nullptr;          ///< TapStyle::kOutOf: the denominator
  bool Msg::*present = nullptr;             ///< optional value: the wire flag saying it is there (core: std::optional)

  /// The kind of this field.
  static constexpr FieldKind kind() {
    using B = std::remove_all_extents_t<Member>;
    if constexpr (std::is_same_v<B, char>) return FieldKind::kString;
    else if constexpr (std::is_array_v<Member>) return FieldKind::kArray;
    else if constexpr (std::is_enum_v<Member>) return FieldKind::kEnum;
    else return FieldKind::kScalar;
  }
  /// Builders, so a table line reads as a sentence.
  constexpr Field u(const char* s) const { auto f = *this; f.unit = s; return f; }
  constexpr Field finite() const { auto f = *this; f.check = Check::kFinite; return f; }       ///< see Check
  constexpr Field unit_interval() const { auto f = *this; f.check = Check::kUnit; return f; }  ///< see Check
  constexpr Field non_negative() const { auto f = *this; f.check = Check::kNonNegative; return f; }  ///< see Check
  constexpr Field range(double a, double b) const {  ///< see Check
    auto f = *this;
    f.check = Check::kRange;
    f.lo = a;
    f.hi = b;
    return f;
  }
  constexpr Field col(const char* c, const char* const* e = nullptr) const {  ///< CSV name(s)
    auto f = *this;
    f.csv = c;
    f.elems = e;
    return f;
  }
  constexpr Field label(const char* l, TapStyle st = TapStyle::kValue) const {  ///< auv-tap label and style
    auto f = *this;
    f.tap = l;
    f.tap_style = st;
    return f;
  }
  constexpr Field out_of(std::int32_t Msg::*d) const { auto f = *this; f.of = d; f.tap_style = TapStyle::kOutOf; return f; }  ///< a/b
  constexpr Field hidden() const { auto f = *this; f.tap_style = TapStyle::kHidden; return f; }  ///< not in auv-tap
  constexpr Field when(bool Msg::*flag) const { auto f = *this; f.present = flag; return f; }    ///< optional value
  /// The CSV column stem.
  const char* column() const { return csv ? csv : name; }
  /// The auv-tap label.
  const char* tap_label() const { return tap ? tap : name; }
};

/// A field of Msg: name, member, accessor into the core sample.
template <class Msg, class Member, class Core>
constexpr Field<Msg, Member, Core> field(const char* name, Member Msg::*member, Core core) {
  return Field<Msg, Member, Core>{name, member, core};
}

// ---- the tables ------------------------------------------------------------------------------

inline constexpr const char* kPoseNames[kDof] = {"x", "y", "z", "phi", "theta", "psi"};  ///< η columns
inline constexpr const char* kTwistNames[kDof] = {"u", "v", "w", "p", "q", "r"};         ///< ν columns

/// The description of IDL type Msg: Sample (the core sample), kName, kCsvFile, fields().
template <class Msg>
struct MsgDesc;

#define AUV_CORE(expr) [](auto& s) -> auto& { return expr; }

/// The key every type carries: vehicle_id (shown as vid).
template <class Msg>
constexpr auto vehicle_id_field() {
  return field("vehicle_id", &Msg::vehicle_id, AUV_CORE(s.vehicle_id)).label("vid");
}
/// The per-writer sample counter of the periodic types.
template <class Msg>
constexpr auto seq_field() {
  return field("seq", &Msg::seq, AUV_CORE(s.seq));
}

/// Opens the description of auv_msgs_<T>: core sample S, recorder file F, DDS topic auv_<T>; the
/// body that follows is fields().
#define AUV_DESCRIBE(T, S, F)                     \
  template <>                                     \
  struct MsgDesc<auv_msgs_##T> {                  \
    using Msg = auv_msgs_##T;                     \
    using Sample = S;                             \
    static constexpr const char* kName = #T;      \
    static constexpr const char* kTopic = "auv_" #T; \
    static constexpr const char* kCsvFile = F;    \
    static constexpr auto fields()

/// Plant → controller, monitor.
AUV_DESCRIBE(VehicleState, StateSample, "vehicle_state.csv") {
    return std::make_tuple(
        vehicle_id_field<Msg>(),
        seq_field<Msg>(),
        field("stamp_ns", &Msg::stamp_ns, AUV_CORE(s.stamp_ns)).u("ns").label("age", TapStyle::kAge),
        field("sim_time", &Msg::sim_time, AUV_CORE(s.state.t)).u("s").finite().col("t").label("t"),
        field("eta", &Msg::eta, AUV_CORE(s.state.eta)).u("m, rad").finite().col("eta", kPoseNames),
        field("nu", &Msg::nu, AUV_CORE(s.state.nu)).u("m/s, rad/s").finite().col("nu", kTwistNames),
        field("source_id", &Msg::source_id, AUV_CORE(s.source_id)).label("src"));
  }
};

/// Controller → plant.
AUV_DESCRIBE(ThrusterCommand, CommandSample, "thruster_command.csv") {
    return std::make_tuple(
        vehicle_id_field<Msg>(),
        seq_field<Msg>(),
        field("state_seq", &Msg::state_seq, AUV_CORE(s.state_seq)),
        field("u", &Msg::u, AUV_CORE(s.u)).u("N").finite(),
        field("saturated", &Msg::saturated, AUV_CORE(s.saturated)).label("sat"),
        field("mode", &Msg::mode, AUV_CORE(s.mode)),
        field("status", &Msg::status, AUV_CORE(s.status)),
        field("stamp_ns", &Msg::stamp_ns, AUV_CORE(s.stamp_ns)).u("ns").label("age", TapStyle::kAge));
  }
};

/// Plant → monitor (and an active controller).
AUV_DESCRIBE(ThrusterStatus, ThrusterStatusSample, "thruster_status.csv") {
    return std::make_tuple(
        vehicle_id_field<Msg>(),
        seq_field<Msg>(),
        field("sim_time", &Msg::sim_time, AUV_CORE(s.sim_time)).u("s").finite().col("t").label("t"),
        field("commanded", &Msg::commanded, AUV_CORE(s.commanded)).u("N").finite().label("cmd"),
        field("thrust", &Msg::thrust, AUV_CORE(s.thrust)).u("N").finite().when(&Msg::thrust_valid),
        field("rpm", &Msg::rpm, AUV_CORE(s.rpm)).u("rev/min").finite().when(&Msg::rpm_valid),
        field("current", &Msg::current, AUV_CORE(s.current)).u("A").finite().when(&Msg::current_valid),
        field("thruster_alive", &Msg::thruster_alive, AUV_CORE(s.thruster_alive)).when(&Msg::alive_valid).label("alive"),
        field("fault_code", &Msg::fault_code, AUV_CORE(s.fault_code)).label("code"),
        field("applied", &Msg::applied, AUV_CORE(s.applied)).u("N").finite().when(&Msg::applied_valid),
        field("effectiveness", &Msg::effectiveness, AUV_CORE(s.effectiveness))
            .unit_interval()
            .when(&Msg::effectiveness_valid)
            .col("e")
            .label("e"),
        field("device_state", &Msg::device_state, AUV_CORE(s.device_state)).label("state"),
        field("failsafe", &Msg::failsafe, AUV_CORE(s.failsafe)),
        field("commands_rejected", &Msg::commands_rejected, AUV_CORE(s.commands_rejected)),
        field("stamp_ns", &Msg::stamp_ns, AUV_CORE(s.stamp_ns)).u("ns").label("age", TapStyle::kAge),
        field("true_eta", &Msg::true_eta, AUV_CORE(s.true_eta)).u("m, rad").finite().when(&Msg::true_eta_valid),
        field("true_nu", &Msg::true_nu, AUV_CORE(s.true_nu)).u("m/s, rad/s").finite().when(&Msg::true_nu_valid));
  }
};

/// Faults → plant, monitor. Whole-event rules (fault_event_is_valid) are checked after the fields.
AUV_DESCRIBE(FaultCommand, FaultSample, "fault_command.csv") {
    return std::make_tuple(
        vehicle_id_field<Msg>(),
        field("event_id", &Msg::event_id, AUV_CORE(s.event_id)).label("event").out_of(&Msg::timeline_size),
        field("thruster", &Msg::thruster, AUV_CORE(s.event.thruster))
            .range(kAllThrusters, kThrusters)
            .label("thruster", TapStyle::kZeroAll),
        field("kind", &Msg::kind, AUV_CORE(s.event.kind)),
        field("value", &Msg::value, AUV_CORE(s.event.value)).u("1 or N"),
        field("start_s", &Msg::start_s, AUV_CORE(s.event.start_s)).u("s").label("start"),
        field("ramp_s", &Msg::ramp_s, AUV_CORE(s.event.ramp_s)).u("s").label("ramp"),
        field("duration_s", &Msg::duration_s, AUV_CORE(s.event.duration_s)).u("s").label("duration"),
        field("period_s", &Msg::period_s, AUV_CORE(s.event.period_s)).u("s").label("period"),
        field("announced", &Msg::announced, AUV_CORE(s.event.announced)),
        field("timeline_size", &Msg::timeline_size, AUV_CORE(s.timeline_size)).range(0, kMaxFaultEvents).hidden());
  }
};

/// Controller → monitor.
AUV_DESCRIBE(ControllerStatus, ControllerStatusSample, "controller_status.csv") {
    return std::make_tuple(
        vehicle_id_field<Msg>(),
        seq_field<Msg>(),
        field("sim_time", &Msg::sim_time, AUV_CORE(s.sim_time)).u("s").finite().col("t").label("t"),
        field("eta_err", &Msg::eta_err, AUV_CORE(s.eta_err)).u("m, rad").finite(),
        field("nu_err", &Msg::nu_err, AUV_CORE(s.nu_err)).u("m/s, rad/s").finite(),
        field("s", &Msg::s, AUV_CORE(s.s)).finite(),
        field("beta_hat", &Msg::beta_hat, AUV_CORE(s.beta_hat)).finite(),
        field("tau_model", &Msg::tau_model, AUV_CORE(s.tau_model)).u("N, N m").finite(),
        field("tau_pi", &Msg::tau_pi, AUV_CORE(s.tau_pi)).u("N, N m").finite(),
        field("tau_switch", &Msg::tau_switch, AUV_CORE(s.tau_switch)).u("N, N m").finite(),
        field("tau_nn", &Msg::tau_nn, AUV_CORE(s.tau_nn)).u("N, N m").finite(),
        field("tau_reach", &Msg::tau_reach, AUV_CORE(s.tau_reach)).u("N, N m").finite(),
        field("compute_time_ns", &Msg::compute_time_ns, AUV_CORE(s.timing.compute_time_ns)).u("ns").non_negative(),
        field("period_mean_ns", &Msg::period_mean_ns, AUV_CORE(s.timing.period_mean_ns)).u("ns").non_negative(),
        field("period_max_ns", &Msg::period_max_ns, AUV_CORE(s.timing.period_max_ns)).u("ns").non_negative(),
        field("period_jitter_ns", &Msg::period_jitter_ns, AUV_CORE(s.timing.period_jitter_ns)).u("ns").non_negative(),
        field("deadline_misses", &Msg::deadline_misses, AUV_CORE(s.timing.deadline_misses)),
        field("stale_rejected", &Msg::stale_rejected, AUV_CORE(s.timing.stale_rejected)),
        field("nonfinite_rejected", &Msg::nonfinite_rejected, AUV_CORE(s.timing.nonfinite_rejected)),
        field("zero_thrust_failsafe", &Msg::zero_thrust_failsafe, AUV_CORE(s.timing.zero_thrust_failsafe)),
        field("loop_overruns", &Msg::loop_overruns, AUV_CORE(s.timing.loop_overruns)),
        field("source_rejected", &Msg::source_rejected, AUV_CORE(s.timing.source_rejected)),
        field("state_clock_offset_s", &Msg::state_clock_offset_s, AUV_CORE(s.timing.state_clock_offset_s))
            .u("s")
            .finite()
            .when(&Msg::state_clock_offset_valid),
        field("clock_skew", &Msg::clock_skew, AUV_CORE(s.timing.clock_skew)),
        field("unreachable_axes", &Msg::unreachable_axes, AUV_CORE(s.unreachable_axes)),
        field("short_axes", &Msg::short_axes, AUV_CORE(s.short_axes)),
        field("given_up_axes", &Msg::given_up_axes, AUV_CORE(s.given_up_axes)));
  }
};

/// Monitor → controller, people.
AUV_DESCRIBE(HealthStatus, HealthSample, "health_status.csv") {
    return std::make_tuple(
        vehicle_id_field<Msg>(),
        seq_field<Msg>(),
        field("stamp_ns", &Msg::stamp_ns, AUV_CORE(s.stamp_ns)).u("ns").label("age", TapStyle::kAge),
        field("controller_alive", &Msg::controller_alive, AUV_CORE(s.controller_alive)),
        field("plant_alive", &Msg::plant_alive, AUV_CORE(s.plant_alive)),
        field("faults_alive", &Msg::faults_alive, AUV_CORE(s.faults_alive)),
        field("deadline_misses", &Msg::deadline_misses, AUV_CORE(s.deadline_misses)),
        field("alarms", &Msg::alarms, AUV_CORE(s.alarms)).label("alarms", TapStyle::kAlarms),
        field("message", &Msg::message, AUV_CORE(s.message)).label("msg"),
        field("effectiveness_estimate", &Msg::effectiveness_estimate, AUV_CORE(s.effectiveness_estimate))
            .unit_interval()
            .when(&Msg::effectiveness_valid)
            .col("e_hat")
            .label("E"),
        field("motion_effectiveness", &Msg::motion_effectiveness, AUV_CORE(s.motion_effectiveness))
            .unit_interval()
            .when(&Msg::motion_valid)
            .col("e_motion")
            .label("E(motion)"),
        field("motion_effectiveness_sigma", &Msg::motion_effectiveness_sigma, AUV_CORE(s.motion_effectiveness_sigma))
            .finite()
            .when(&Msg::motion_sigma_valid)
            .col("e_motion_sigma"));
  }
};

/// Operator or launcher → hardware bridge.
AUV_DESCRIBE(BridgeRequest, BridgeRequestSample, "bridge_request.csv") {
    return std::make_tuple(
        vehicle_id_field<Msg>(),
        seq_field<Msg>(),
        field("request", &Msg::request, AUV_CORE(s.request)),
        field("stamp_ns", &Msg::stamp_ns, AUV_CORE(s.stamp_ns)).u("ns").label("age", TapStyle::kAge),
        field("requester", &Msg::requester, AUV_CORE(s.requester)).label("by"));
  }
};

#undef AUV_DESCRIBE
#undef AUV_CORE

/// Calls fn(field) for every field of Msg, in IDL order.
template <class Msg, class F>
void for_each_field(F&& fn) {
  std::apply([&](const auto&... f) { (fn(f), ...); }, MsgDesc<Msg>::fields());
}

// ---- what the table drives: validation and conversion ----------------------------------------

namespace detail {

template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};
template <class T>
struct IsStdArray : std::false_type {};
template <class T, std::size_t N>
struct IsStdArray<std::array<T, N>> : std::true_type {};

template <class W>
bool numbers_pass(const W& w, Check c, double lo, double hi) {
  if constexpr (std::is_array_v<W>) {
    for (const auto& x : w)
      if (!numbers_pass(x, c, lo, hi)) return false;
    return true;
  } else if constexpr (std::is_arithmetic_v<W>) {
    const double v = static_cast<double>(w);
    switch (c) {
      case Check::kNone: return true;
      case Check::kFinite: return std::isfinite(v);
      case Check::kUnit: return std::isfinite(v) && v >= 0.0 && v <= 1.0;
      case Check::kNonNegative: return v >= 0.0;
      case Check::kRange: return v >= lo && v <= hi;
    }
    return true;
  } else {
    return true;
  }
}

inline std::string num(double v) {
  std::string s = std::to_string(v);
  s.erase(s.find_last_not_of('0') + 1);
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

// Wire → core.
template <class W, class C>
void from_wire(const W& w, C& c) {
  if constexpr (std::is_array_v<W> && std::is_same_v<std::remove_all_extents_t<W>, char>) {
    c.assign(w, strnlen(w, sizeof w));
  } else if constexpr (std::is_array_v<W> && std::is_same_v<std::remove_all_extents_t<W>, bool>) {
    static_assert(std::tuple_size_v<C> == std::extent_v<W>, "IDL array and core array differ in size");
    for (std::size_t i = 0; i < std::extent_v<W>; ++i) c[i] = w[i];
  } else if constexpr (std::is_array_v<W> && IsStdArray<C>::value) {
    static_assert(std::tuple_size_v<C> == std::extent_v<W>, "IDL array and core array differ in size");
    for (std::size_t i = 0; i < std::extent_v<W>; ++i) c[i] = static_cast<typename C::value_type>(w[i]);
  } else if constexpr (std::is_array_v<W>) {
    static_assert(static_cast<std::size_t>(C::RowsAtCompileTime) == std::extent_v<W>, "IDL array and core vector differ");
    for (std::size_t i = 0; i < std::extent_v<W>; ++i) c[static_cast<Eigen::Index>(i)] = w[i];
  } else if constexpr (std::is_enum_v<W>) {
    c = static_cast<C>(raw_enum(w));  // range checked before
  } else {
    c = static_cast<C>(w);
  }
}

// Core → wire.
template <class W, class C>
void to_wire(const C& c, W& w) {
  if constexpr (std::is_array_v<W> && std::is_same_v<std::remove_all_extents_t<W>, char>) {
    const std::size_t n = std::min(c.size(), sizeof w - 1);
    std::memcpy(w, c.data(), n);
    w[n] = '\0';
  } else if constexpr (std::is_array_v<W> && std::is_same_v<std::remove_all_extents_t<W>, bool>) {
    for (std::size_t i = 0; i < std::extent_v<W>; ++i) w[i] = c[i];
  } else if constexpr (std::is_array_v<W> && IsStdArray<C>::value) {
    for (std::size_t i = 0; i < std::extent_v<W>; ++i) w[i] = static_cast<std::remove_all_extents_t<W>>(c[i]);
  } else if constexpr (std::is_array_v<W>) {
    for (std::size_t i = 0; i < std::extent_v<W>; ++i) w[i] = c[static_cast<Eigen::Index>(i)];
  } else if constexpr (std::is_enum_v<W>) {
    w = static_cast<W>(static_cast<int>(c));
  } else {
    w = static_cast<W>(c);
  }
}

}  // namespace detail

/// Why the wire value of field f in m is refused, or nullptr-equivalent empty string when it passes.
template <class Msg, class F>
std::string field_problem(const Msg& m, const F& f) {
  using W = typename F::Wire;
  if (f.present && !(m.*(f.present))) return {};
  const W& w = m.*(f.member);
  if constexpr (F::kind() == FieldKind::kString) {
    if (!std::memchr(w, '\0', sizeof w)) return std::string(f.name) + " is not terminated";
  } else if constexpr (F::kind() == FieldKind::kEnum) {
    using C = std::decay_t<decltype(f.core(std::declval<typename MsgDesc<Msg>::Sample&>()))>;
    const std::int32_t v = raw_enum(w);
    if (v < 0 || v >= EnumNames<C>::kCount) return std::string("unknown ") + f.name + " " + std::to_string(v);
  } else if (!detail::numbers_pass(w, f.check, f.lo, f.hi)) {
    switch (f.check) {
      case Check::kFinite: return std::string(f.name) + " is not finite";
      case Check::kUnit: return std::string(f.name) + " outside [0, 1] or not finite";
      case Check::kNonNegative: return std::string(f.name) + " is negative";
      case Check::kRange: return std::string(f.name) + " outside [" + detail::num(f.lo) + ", " + detail::num(f.hi) + "]";
      case Check::kNone: break;
    }
  }
  return {};
}

/// Wire → core through the table: the first refused field gives *reason ("<Type>: <field> <why>").
template <class Msg>
std::optional<typename MsgDesc<Msg>::Sample> decode(const Msg& m, std::string* reason) {
  using D = MsgDesc<Msg>;
  typename D::Sample s;
  std::string why;
  for_each_field<Msg>([&](const auto& f) {
    if (!why.empty()) return;
    why = field_problem(m, f);
    if (!why.empty()) return;
    auto& core = f.core(s);
    if constexpr (detail::IsOptional<std::decay_t<decltype(core)>>::value) {
      if (m.*(f.present)) detail::from_wire(m.*(f.member), core.emplace());
      else core.reset();
    } else {
      detail::from_wire(m.*(f.member), core);
    }
  });
  if (!why.empty()) {
    if (reason) *reason = std::string(D::kName) + ": " + why;
    return std::nullopt;
  }
  return s;
}

/// Core → wire through the table (no validation: core samples are the stack's own).
template <class Msg>
Msg encode(const typename MsgDesc<Msg>::Sample& s) {
  Msg m{};
  for_each_field<Msg>([&](const auto& f) {
    const auto& core = f.core(s);
    if constexpr (detail::IsOptional<std::decay_t<decltype(core)>>::value) {
      m.*(f.present) = core.has_value();
      if (core) detail::to_wire(*core, m.*(f.member));
    } else {
      detail::to_wire(core, m.*(f.member));
    }
  });
  return m;
}

}  // namespace auv::dds
