// The only translation unit that knows both auv_msgs_* (IDL) and auv::* (core) types.
#include "auv/dds/conversion.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace auv::dds {
namespace {

// Records why a message was refused; always returns nullopt of the caller's type.
struct Reject {
  std::string* reason;
  template <class T>
  std::optional<T> operator()(std::string why) const {
    if (reason) *reason = std::move(why);
    return std::nullopt;
  }
};

template <std::size_t N>
bool all_finite(const double (&a)[N]) {
  return std::all_of(a, a + N, [](double v) { return std::isfinite(v); });
}

template <std::size_t N>
bool all_unit(const double (&a)[N]) {
  return std::all_of(a, a + N, [](double v) { return v >= 0.0 && v <= 1.0; });
}

template <int N, std::size_t M>
Eigen::Matrix<double, N, 1> to_vec(const double (&a)[M]) {
  static_assert(static_cast<std::size_t>(N) == M, "size mismatch between IDL array and core vector");
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v[i] = a[i];
  return v;
}

template <int N, std::size_t M>
void from_vec(const Eigen::Matrix<double, N, 1>& v, double (&a)[M]) {
  static_assert(static_cast<std::size_t>(N) == M, "size mismatch between IDL array and core vector");
  for (int i = 0; i < N; ++i) a[i] = v[i];
}

// Enum values arrive as raw integers from the wire (C enums, any int): read the bits, not the C++ enum
// value, whose range the compiler may assume to be the enumerators' (-fstrict-enums).
template <class E>
int raw(const E& e) {  // by reference: copying an out-of-range enum by value is already UB
  static_assert(sizeof(E) == sizeof(std::int32_t), "idlc enums are 32-bit");
  std::int32_t v = 0;
  std::memcpy(&v, &e, sizeof v);
  return v;
}

std::optional<ControllerMode> mode_from(int m) {
  switch (m) {
    case auv_msgs_APISM_PAPER: return ControllerMode::kApismPaper;
    case auv_msgs_APISM: return ControllerMode::kApism;
    default: return std::nullopt;
  }
}

std::optional<ControlStatus> status_from(int s) {
  switch (s) {
    case auv_msgs_STATUS_OK: return ControlStatus::kOk;
    case auv_msgs_STATUS_NON_FINITE_INPUT: return ControlStatus::kNonFiniteInput;
    case auv_msgs_STATUS_SINGULAR_ATTITUDE: return ControlStatus::kSingularAttitude;
    case auv_msgs_STATUS_NON_FINITE_OUTPUT: return ControlStatus::kNonFiniteOutput;
    case auv_msgs_STATUS_NO_FRESH_STATE: return ControlStatus::kNoFreshState;
    default: return std::nullopt;
  }
}

std::optional<FaultKind> kind_from(int k) {
  switch (k) {
    case auv_msgs_EFFECTIVENESS: return FaultKind::kEffectiveness;
    case auv_msgs_BIAS: return FaultKind::kBias;
    case auv_msgs_STUCK: return FaultKind::kStuck;
    case auv_msgs_DEAD: return FaultKind::kDead;
    case auv_msgs_INTERMITTENT: return FaultKind::kIntermittent;
    default: return std::nullopt;
  }
}

}  // namespace

// ---- enums ------------------------------------------------------------------------------------

auv_msgs_ControllerMode to_msg(ControllerMode mode) {
  return mode == ControllerMode::kApismPaper ? auv_msgs_APISM_PAPER : auv_msgs_APISM;
}

auv_msgs_ControlStatus to_msg(ControlStatus status) {
  switch (status) {
    case ControlStatus::kOk: return auv_msgs_STATUS_OK;
    case ControlStatus::kNonFiniteInput: return auv_msgs_STATUS_NON_FINITE_INPUT;
    case ControlStatus::kSingularAttitude: return auv_msgs_STATUS_SINGULAR_ATTITUDE;
    case ControlStatus::kNonFiniteOutput: return auv_msgs_STATUS_NON_FINITE_OUTPUT;
    case ControlStatus::kNoFreshState: return auv_msgs_STATUS_NO_FRESH_STATE;
  }
  return auv_msgs_STATUS_NON_FINITE_OUTPUT;  // unreachable for valid enums; the safe "no thrust" reading
}

auv_msgs_FaultKind to_msg(FaultKind kind) {
  switch (kind) {
    case FaultKind::kEffectiveness: return auv_msgs_EFFECTIVENESS;
    case FaultKind::kBias: return auv_msgs_BIAS;
    case FaultKind::kStuck: return auv_msgs_STUCK;
    case FaultKind::kDead: return auv_msgs_DEAD;
    case FaultKind::kIntermittent: return auv_msgs_INTERMITTENT;
  }
  return auv_msgs_DEAD;
}

// ---- VehicleState -----------------------------------------------------------------------------

std::optional<StateSample> from_msg(const auv_msgs_VehicleState& m, std::string* reason) {
  const Reject reject{reason};
  if (!std::isfinite(m.sim_time)) return reject.operator()<StateSample>("VehicleState: sim_time is not finite");
  if (!all_finite(m.eta)) return reject.operator()<StateSample>("VehicleState: eta is not finite");
  if (!all_finite(m.nu)) return reject.operator()<StateSample>("VehicleState: nu is not finite");
  StateSample s;
  s.vehicle_id = m.vehicle_id;
  s.seq = m.seq;
  s.stamp_ns = m.stamp_ns;
  s.state.t = m.sim_time;
  s.state.eta = to_vec<kDof>(m.eta);
  s.state.nu = to_vec<kDof>(m.nu);
  return s;
}

auv_msgs_VehicleState to_msg(const StateSample& s) {
  return to_msg(s.state, s.vehicle_id, s.seq, s.stamp_ns);
}

auv_msgs_VehicleState to_msg(const VehicleState& state, std::int32_t vehicle_id, std::uint64_t seq,
                             std::int64_t stamp_ns) {
  auv_msgs_VehicleState m{};
  m.vehicle_id = vehicle_id;
  m.seq = seq;
  m.stamp_ns = stamp_ns;
  m.sim_time = state.t;
  from_vec(state.eta, m.eta);
  from_vec(state.nu, m.nu);
  return m;
}

// ---- ThrusterCommand --------------------------------------------------------------------------

std::optional<CommandSample> from_msg(const auv_msgs_ThrusterCommand& m, std::string* reason) {
  const Reject reject{reason};
  if (!all_finite(m.u)) return reject.operator()<CommandSample>("ThrusterCommand: u is not finite");
  const auto mode = mode_from(raw(m.mode));
  if (!mode) return reject.operator()<CommandSample>("ThrusterCommand: unknown mode " + std::to_string(raw(m.mode)));
  const auto status = status_from(raw(m.status));
  if (!status)
    return reject.operator()<CommandSample>("ThrusterCommand: unknown status " + std::to_string(raw(m.status)));
  CommandSample s;
  s.vehicle_id = m.vehicle_id;
  s.seq = m.seq;
  s.state_seq = m.state_seq;
  s.u = to_vec<kThrusters>(m.u);
  for (int i = 0; i < kThrusters; ++i) s.saturated[static_cast<std::size_t>(i)] = m.saturated[i];
  s.mode = *mode;
  s.status = *status;
  return s;
}

auv_msgs_ThrusterCommand to_msg(const CommandSample& s) {
  auv_msgs_ThrusterCommand m{};
  m.vehicle_id = s.vehicle_id;
  m.seq = s.seq;
  m.state_seq = s.state_seq;
  from_vec(s.u, m.u);
  for (int i = 0; i < kThrusters; ++i) m.saturated[i] = s.saturated[static_cast<std::size_t>(i)];
  m.mode = to_msg(s.mode);
  m.status = to_msg(s.status);
  return m;
}

auv_msgs_ThrusterCommand to_command_msg(const ControlOutput& out, ControllerMode mode, std::int32_t vehicle_id,
                                        std::uint64_t seq, std::uint64_t state_seq) {
  CommandSample s;
  s.vehicle_id = vehicle_id;
  s.seq = seq;
  s.state_seq = state_seq;
  s.u = out.u;
  s.saturated = out.clipped;
  s.mode = mode;
  s.status = out.status;
  return to_msg(s);
}

// ---- ThrusterStatus ---------------------------------------------------------------------------

std::optional<ThrusterStatusSample> from_msg(const auv_msgs_ThrusterStatus& m, std::string* reason) {
  const Reject reject{reason};
  using S = ThrusterStatusSample;
  if (!std::isfinite(m.sim_time)) return reject.operator()<S>("ThrusterStatus: sim_time is not finite");
  if (!all_finite(m.commanded)) return reject.operator()<S>("ThrusterStatus: commanded is not finite");
  if (!all_finite(m.applied)) return reject.operator()<S>("ThrusterStatus: applied is not finite");
  if (!all_finite(m.effectiveness)) return reject.operator()<S>("ThrusterStatus: effectiveness is not finite");
  if (!all_unit(m.effectiveness)) return reject.operator()<S>("ThrusterStatus: effectiveness outside [0, 1]");
  S s;
  s.vehicle_id = m.vehicle_id;
  s.seq = m.seq;
  s.sim_time = m.sim_time;
  s.commanded = to_vec<kThrusters>(m.commanded);
  s.applied = to_vec<kThrusters>(m.applied);
  s.effectiveness = to_vec<kThrusters>(m.effectiveness);
  s.failsafe = m.failsafe;
  return s;
}

auv_msgs_ThrusterStatus to_msg(const ThrusterStatusSample& s) {
  auv_msgs_ThrusterStatus m{};
  m.vehicle_id = s.vehicle_id;
  m.seq = s.seq;
  m.sim_time = s.sim_time;
  from_vec(s.commanded, m.commanded);
  from_vec(s.applied, m.applied);
  from_vec(s.effectiveness, m.effectiveness);
  m.failsafe = s.failsafe;
  return m;
}

// ---- FaultCommand -----------------------------------------------------------------------------

std::optional<FaultSample> from_msg(const auv_msgs_FaultCommand& m, std::string* reason) {
  const Reject reject{reason};
  if (m.thruster < kAllThrusters || m.thruster > kThrusters)
    return reject.operator()<FaultSample>("FaultCommand: thruster id " + std::to_string(m.thruster) +
                                          " not in 0 (all) or 1..8");
  const auto kind = kind_from(raw(m.kind));
  if (!kind) return reject.operator()<FaultSample>("FaultCommand: unknown kind " + std::to_string(raw(m.kind)));
  FaultSample s;
  s.vehicle_id = m.vehicle_id;
  s.event_id = m.event_id;
  if (m.timeline_size < 0 || m.timeline_size > kMaxFaultEvents)
    return reject.operator()<FaultSample>("FaultCommand: timeline_size " + std::to_string(m.timeline_size) +
                                          " outside 0.." + std::to_string(kMaxFaultEvents));
  s.timeline_size = m.timeline_size;
  s.event.thruster = m.thruster;
  s.event.kind = *kind;
  s.event.value = m.value;
  s.event.start_s = m.start_s;
  s.event.ramp_s = m.ramp_s;
  s.event.duration_s = m.duration_s;
  s.event.period_s = m.period_s;
  s.event.announced = m.announced;
  const char* why = nullptr;
  if (!fault_event_is_valid(s.event, &why))
    return reject.operator()<FaultSample>(std::string("FaultCommand: ") + (why ? why : "invalid event"));
  return s;
}

std::optional<auv_msgs_FaultCommand> to_msg(const FaultSample& s, std::string* reason) {
  const char* why = nullptr;
  if (!fault_event_is_valid(s.event, &why)) {
    if (reason) *reason = std::string("FaultEvent: ") + (why ? why : "invalid event");
    return std::nullopt;
  }
  auv_msgs_FaultCommand m{};
  m.vehicle_id = s.vehicle_id;
  m.event_id = s.event_id;
  m.timeline_size = s.timeline_size;
  m.thruster = s.event.thruster;
  m.kind = to_msg(s.event.kind);
  m.value = s.event.value;
  m.start_s = s.event.start_s;
  m.ramp_s = s.event.ramp_s;
  m.duration_s = s.event.duration_s;
  m.period_s = s.event.period_s;
  m.announced = s.event.announced;
  return m;
}

// ---- ControllerStatus -------------------------------------------------------------------------

std::optional<ControllerStatusSample> from_msg(const auv_msgs_ControllerStatus& m, std::string* reason) {
  const Reject reject{reason};
  using S = ControllerStatusSample;
  if (!std::isfinite(m.sim_time) || !std::isfinite(m.beta_hat) || !all_finite(m.eta_err) || !all_finite(m.nu_err) ||
      !all_finite(m.s) || !all_finite(m.tau_model) || !all_finite(m.tau_pi) || !all_finite(m.tau_switch) ||
      !all_finite(m.tau_nn) || !all_finite(m.tau_reach))
    return reject.operator()<S>("ControllerStatus: a number is not finite");
  if (m.compute_time_ns < 0 || m.period_mean_ns < 0 || m.period_max_ns < 0 || m.period_jitter_ns < 0)
    return reject.operator()<S>("ControllerStatus: negative timing");
  S s;
  s.vehicle_id = m.vehicle_id;
  s.seq = m.seq;
  s.sim_time = m.sim_time;
  s.eta_err = to_vec<kDof>(m.eta_err);
  s.nu_err = to_vec<kDof>(m.nu_err);
  s.s = to_vec<kDof>(m.s);
  s.beta_hat = m.beta_hat;
  s.tau_model = to_vec<kDof>(m.tau_model);
  s.tau_pi = to_vec<kDof>(m.tau_pi);
  s.tau_switch = to_vec<kDof>(m.tau_switch);
  s.tau_nn = to_vec<kDof>(m.tau_nn);
  s.tau_reach = to_vec<kDof>(m.tau_reach);
  s.timing.compute_time_ns = m.compute_time_ns;
  s.timing.period_mean_ns = m.period_mean_ns;
  s.timing.period_max_ns = m.period_max_ns;
  s.timing.period_jitter_ns = m.period_jitter_ns;
  s.timing.deadline_misses = m.deadline_misses;
  s.timing.stale_rejected = m.stale_rejected;
  s.timing.nonfinite_rejected = m.nonfinite_rejected;
  s.timing.zero_thrust_failsafe = m.zero_thrust_failsafe;
  return s;
}

auv_msgs_ControllerStatus to_msg(const ControllerStatusSample& s) {
  auv_msgs_ControllerStatus m{};
  m.vehicle_id = s.vehicle_id;
  m.seq = s.seq;
  m.sim_time = s.sim_time;
  from_vec(s.eta_err, m.eta_err);
  from_vec(s.nu_err, m.nu_err);
  from_vec(s.s, m.s);
  m.beta_hat = s.beta_hat;
  from_vec(s.tau_model, m.tau_model);
  from_vec(s.tau_pi, m.tau_pi);
  from_vec(s.tau_switch, m.tau_switch);
  from_vec(s.tau_nn, m.tau_nn);
  from_vec(s.tau_reach, m.tau_reach);
  m.compute_time_ns = s.timing.compute_time_ns;
  m.period_mean_ns = s.timing.period_mean_ns;
  m.period_max_ns = s.timing.period_max_ns;
  m.period_jitter_ns = s.timing.period_jitter_ns;
  m.deadline_misses = s.timing.deadline_misses;
  m.stale_rejected = s.timing.stale_rejected;
  m.nonfinite_rejected = s.timing.nonfinite_rejected;
  m.zero_thrust_failsafe = s.timing.zero_thrust_failsafe;
  return m;
}

auv_msgs_ControllerStatus to_status_msg(const ControlOutput& out, const ControllerTiming& timing,
                                        std::int32_t vehicle_id, std::uint64_t seq, double sim_time) {
  ControllerStatusSample s;
  s.vehicle_id = vehicle_id;
  s.seq = seq;
  s.sim_time = sim_time;
  s.eta_err = out.eta_err;
  s.nu_err = out.nu_err;
  s.s = out.s;
  s.beta_hat = out.beta_hat;
  s.tau_model = out.tau_model;
  s.tau_pi = out.tau_pi;
  s.tau_switch = out.tau_switch;
  s.tau_nn = out.tau_nn;
  s.tau_reach = out.tau_reach;
  s.timing = timing;
  return to_msg(s);
}

// ---- HealthStatus -----------------------------------------------------------------------------

std::optional<HealthSample> from_msg(const auv_msgs_HealthStatus& m, std::string* reason) {
  const Reject reject{reason};
  using S = HealthSample;
  const void* nul = std::memchr(m.message, '\0', sizeof m.message);
  if (!nul) return reject.operator()<S>("HealthStatus: message is not terminated");
  S s;
  if (m.effectiveness_valid) {
    if (!all_finite(m.effectiveness_estimate))
      return reject.operator()<S>("HealthStatus: effectiveness_estimate is not finite");
    if (!all_unit(m.effectiveness_estimate))
      return reject.operator()<S>("HealthStatus: effectiveness_estimate outside [0, 1]");
    s.effectiveness_estimate = to_vec<kThrusters>(m.effectiveness_estimate);
  }
  s.vehicle_id = m.vehicle_id;
  s.seq = m.seq;
  s.stamp_ns = m.stamp_ns;
  s.controller_alive = m.controller_alive;
  s.plant_alive = m.plant_alive;
  s.faults_alive = m.faults_alive;
  s.deadline_misses = m.deadline_misses;
  s.alarms = m.alarms;
  s.message.assign(m.message, static_cast<const char*>(nul));
  return s;
}

auv_msgs_HealthStatus to_msg(const HealthSample& s) {
  auv_msgs_HealthStatus m{};
  m.vehicle_id = s.vehicle_id;
  m.seq = s.seq;
  m.stamp_ns = s.stamp_ns;
  m.controller_alive = s.controller_alive;
  m.plant_alive = s.plant_alive;
  m.faults_alive = s.faults_alive;
  m.deadline_misses = s.deadline_misses;
  m.alarms = s.alarms;
  const std::size_t n = std::min(s.message.size(), kHealthMessageMax);
  std::memcpy(m.message, s.message.data(), n);
  m.message[n] = '\0';
  m.effectiveness_valid = s.effectiveness_estimate.has_value();
  if (s.effectiveness_estimate) from_vec(*s.effectiveness_estimate, m.effectiveness_estimate);
  return m;
}

}  // namespace auv::dds
