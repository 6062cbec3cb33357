#include "sample_format.hpp"

#include <cstring>

#include <spdlog/fmt/fmt.h>

#include "auv/dds/conversion.hpp"
#include "auv/node/runtime.hpp"

namespace auv::tap {
namespace {

template <std::size_t N>
std::string vec(const double (&a)[N]) {
  std::string s = "[";
  for (std::size_t i = 0; i < N; ++i) s += fmt::format("{}{:.4g}", i ? "," : "", a[i]);
  return s + "]";
}

template <std::size_t N>
std::string bits(const bool (&a)[N]) {
  std::string s = "[";
  for (bool b : a) s += b ? '1' : '0';
  return s + "]";
}

const char* yes_no(bool b) { return b ? "true" : "false"; }
const char* alive(bool b) { return b ? "alive" : "lost"; }

// Enums straight off the wire may hold any value: name the known ones, print the rest as numbers.
template <class E>
std::int32_t raw(const E& e) {
  std::int32_t v = 0;
  std::memcpy(&v, &e, sizeof v);
  return v;
}

std::string mode_name(const auv_msgs_ControllerMode& m) {
  switch (raw(m)) {
    case auv_msgs_APISM_PAPER: return "APISM_PAPER";
    case auv_msgs_APISM: return "APISM";
    default: return fmt::format("?{}", raw(m));
  }
}

std::string status_name(const auv_msgs_ControlStatus& s) {
  switch (raw(s)) {
    case auv_msgs_STATUS_OK: return "OK";
    case auv_msgs_STATUS_NON_FINITE_INPUT: return "NON_FINITE_INPUT";
    case auv_msgs_STATUS_SINGULAR_ATTITUDE: return "SINGULAR_ATTITUDE";
    case auv_msgs_STATUS_NON_FINITE_OUTPUT: return "NON_FINITE_OUTPUT";
    default: return fmt::format("?{}", raw(s));
  }
}

std::string kind_name(const auv_msgs_FaultKind& k) {
  switch (raw(k)) {
    case auv_msgs_EFFECTIVENESS: return "effectiveness";
    case auv_msgs_BIAS: return "bias";
    case auv_msgs_STUCK: return "stuck";
    case auv_msgs_DEAD: return "dead";
    case auv_msgs_INTERMITTENT: return "intermittent";
    default: return fmt::format("?{}", raw(k));
  }
}

std::string alarm_names(std::uint32_t a) {
  static constexpr std::pair<std::uint32_t, const char*> kNames[] = {
      {dds::kAlarmControllerLost, "controller_lost"}, {dds::kAlarmPlantLost, "plant_lost"},
      {dds::kAlarmFaultsLost, "faults_lost"},         {dds::kAlarmDeadlineMissed, "deadline_missed"},
      {dds::kAlarmTracking, "tracking"},              {dds::kAlarmSaturation, "saturation"},
      {dds::kAlarmNonFinite, "non_finite"},           {dds::kAlarmFailsafe, "failsafe"},
  };
  std::string s;
  for (const auto& [bit, name] : kNames)
    if (a & bit) s += fmt::format("{}{}", s.empty() ? "" : ",", name);
  return s;
}

// Wall-clock age of a stamp (same host, or hosts with synchronised clocks).
std::string age(std::int64_t stamp_ns) {
  if (stamp_ns <= 0) return "n/a";  // writer left it unset
  return fmt::format("{:.2f}ms", static_cast<double>(node::wall_ns() - stamp_ns) / 1e6);
}

// " INVALID(reason)" when the stack's own conversion refuses the sample, else "".
template <class M>
std::string verdict(const M& m) {
  std::string why;
  return dds::from_msg(m, &why) ? std::string() : " INVALID(" + why + ")";
}

}  // namespace

std::string format_sample(const auv_msgs_VehicleState& m) {
  return fmt::format("VehicleState vid={} seq={} t={:.3f} eta={} nu={} age={}", m.vehicle_id, m.seq, m.sim_time,
                     vec(m.eta), vec(m.nu), age(m.stamp_ns)) +
         verdict(m);
}

std::string format_sample(const auv_msgs_ThrusterCommand& m) {
  return fmt::format("ThrusterCommand vid={} seq={} state_seq={} mode={} status={} u={} sat={}", m.vehicle_id, m.seq,
                     m.state_seq, mode_name(m.mode), status_name(m.status), vec(m.u), bits(m.saturated)) +
         verdict(m);
}

std::string format_sample(const auv_msgs_ThrusterStatus& m) {
  return fmt::format("ThrusterStatus vid={} seq={} t={:.3f} failsafe={} cmd={} applied={} e={}", m.vehicle_id, m.seq,
                     m.sim_time, yes_no(m.failsafe), vec(m.commanded), vec(m.applied), vec(m.effectiveness)) +
         verdict(m);
}

std::string format_sample(const auv_msgs_FaultCommand& m) {
  const std::string thruster = m.thruster == 0 ? std::string("all") : std::to_string(m.thruster);
  return fmt::format("FaultCommand vid={} event={}/{} thruster={} kind={} value={:g} start={:g} ramp={:g} "
                     "duration={:g} period={:g} announced={}",
                     m.vehicle_id, m.event_id, m.timeline_size, thruster, kind_name(m.kind), m.value, m.start_s,
                     m.ramp_s, m.duration_s, m.period_s, yes_no(m.announced)) +
         verdict(m);
}

std::string format_sample(const auv_msgs_ControllerStatus& m) {
  return fmt::format("ControllerStatus vid={} seq={} t={:.3f} eta_err={} nu_err={} s={} beta_hat={:.4g} "
                     "compute={:.1f}us period_mean={:.3f}ms period_max={:.3f}ms jitter={:.3f}ms deadline_misses={} "
                     "stale_rejected={} nonfinite_rejected={} failsafe={}",
                     m.vehicle_id, m.seq, m.sim_time, vec(m.eta_err), vec(m.nu_err), vec(m.s), m.beta_hat,
                     static_cast<double>(m.compute_time_ns) / 1e3, static_cast<double>(m.period_mean_ns) / 1e6,
                     static_cast<double>(m.period_max_ns) / 1e6, static_cast<double>(m.period_jitter_ns) / 1e6,
                     m.deadline_misses, m.stale_rejected, m.nonfinite_rejected, yes_no(m.zero_thrust_failsafe)) +
         verdict(m);
}

std::string format_sample(const auv_msgs_HealthStatus& m) {
  // Bounded string<128>: print at most its capacity even if the terminator is missing (from_msg flags that).
  const std::string msg(m.message, strnlen(m.message, sizeof m.message));
  return fmt::format("HealthStatus vid={} seq={} controller={} plant={} faults={} deadline_misses={} alarms=0x{:x}[{}] "
                     "msg=\"{}\" E={} age={}",
                     m.vehicle_id, m.seq, alive(m.controller_alive), alive(m.plant_alive), alive(m.faults_alive),
                     m.deadline_misses, m.alarms, alarm_names(m.alarms), msg,
                     m.effectiveness_valid ? vec(m.effectiveness_estimate) : std::string("n/a"), age(m.stamp_ns)) +
         verdict(m);
}

}  // namespace auv::tap
