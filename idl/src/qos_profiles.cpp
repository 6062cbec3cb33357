#include "auv/dds/qos_profiles.hpp"

#include <cmath>

#include <stdexcept>

namespace auv::dds {

std::vector<std::string> partitions_of(const io::StackParams& stack) {
  if (!stack.own_partition) return {};
  return {"vehicle-" + std::to_string(stack.vehicle_id)};
}

std::chrono::nanoseconds from_seconds(double s) {
  return std::chrono::nanoseconds(static_cast<std::int64_t>(std::llround(s * 1e9)));
}

std::chrono::nanoseconds periodic_deadline(double rate_hz, double periods) {
  return deadline_for(from_seconds(1.0 / rate_hz), static_cast<int>(std::ceil(periods)));
}

std::chrono::nanoseconds deadline_for(std::chrono::nanoseconds period, int periods) {
  if (period.count() <= 0 || periods < 1) throw std::invalid_argument("deadline_for: period and count must be > 0");
  return period * periods;
}

Qos periodic_qos(bool best_effort) {
  Qos q;
  if (best_effort) q.best_effort();
  else q.reliable();
  q.durability_volatile().keep_last(1);
  return q;
}

bool control_best_effort(io::ControlQos control_qos, bool lockstep) {
  return !lockstep && control_qos == io::ControlQos::kSensorData;
}

Qos vehicle_state_qos(std::chrono::nanoseconds deadline, std::chrono::nanoseconds lease, bool best_effort) {
  Qos q = periodic_qos(best_effort);
  q.deadline(deadline).liveliness(DDS_LIVELINESS_AUTOMATIC, lease);
  return q;
}

Qos thruster_command_qos(std::chrono::nanoseconds deadline, std::chrono::nanoseconds lease, bool best_effort) {
  Qos q = periodic_qos(best_effort);
  q.deadline(deadline).liveliness(DDS_LIVELINESS_MANUAL_BY_PARTICIPANT, lease);
  return q;
}

Qos thruster_status_qos(std::chrono::nanoseconds deadline) {
  Qos q = periodic_qos();
  q.deadline(deadline);
  return q;
}

Qos controller_status_qos(std::chrono::nanoseconds deadline, std::chrono::nanoseconds lease) {
  Qos q = periodic_qos();
  q.deadline(deadline).liveliness(DDS_LIVELINESS_MANUAL_BY_PARTICIPANT, lease);
  return q;
}

StackProfiles::StackProfiles(double rate_hz, double deadline_periods, double lease_s, bool best_effort)
    : state(vehicle_state_qos(periodic_deadline(rate_hz, deadline_periods), kPlantLease, best_effort)),
      command(thruster_command_qos(periodic_deadline(rate_hz, deadline_periods), from_seconds(lease_s), best_effort)),
      thruster_status(thruster_status_qos(periodic_deadline(rate_hz, deadline_periods))),
      controller_status(controller_status_qos(periodic_deadline(rate_hz, deadline_periods), from_seconds(lease_s))) {}

StackProfiles::StackProfiles(const io::RunConfig& config, bool lockstep)
    : StackProfiles(config.scenario.controller_rate_hz, config.stack.deadline_periods, config.stack.liveliness_lease_s,
                    control_best_effort(config.stack.control_qos, lockstep)) {
  if (lockstep) recorder_backpressure = from_seconds(config.stack.lockstep_timeout_s);
}

Qos recorded_writer_qos(Qos profile, std::optional<std::chrono::nanoseconds> backpressure) {
  if (!backpressure) {
    profile.keep_last(kRecorderDepth);
    return profile;
  }
  // Lockstep topics are always reliable (control_best_effort); max_blocking bounds the wait. The
  // plant waits stack.lockstep_timeout_s for a command, so a write blocked as long reads as the same
  // stall there. One instance per writer (its vehicle_id).
  profile.reliable(*backpressure).keep_all().resource_limits(kRecorderMaxUnacked, DDS_LENGTH_UNLIMITED, kRecorderMaxUnacked);
  return profile;
}

Qos recorder_reader_qos(Qos profile) {
  profile.keep_all();
  return profile;
}

Qos fault_command_qos() {
  Qos q;
  // No deadline: fault events are sporadic. Keep-last 1 is per (vehicle_id, event_id) instance.
  q.reliable().transient_local().keep_last(1);
  return q;
}

Qos health_status_qos() {
  Qos q;
  q.reliable().transient_local().keep_last(1);
  return q;
}

Qos bridge_request_qos() {
  Qos q;
  q.reliable().durability_volatile().keep_last(8);
  return q;
}

}  // namespace auv::dds
