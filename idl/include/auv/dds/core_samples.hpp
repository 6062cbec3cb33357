#pragma once
/// The core samples the processes publish, built from what the core computes: the same builders
/// for the DDS writers (conversion.cpp) and for the offline recording (auv-sim run), so a stack
/// run and an offline run record the same fields the same way. No DDS here.
#include <cstdint>
#include <optional>

#include "auv/core/controller.hpp"
#include "auv/dds/msg_fields.hpp"

namespace auv::dds {

/// A sample of type S with its key and counter set.
template <class S>
S with_header(std::int32_t vehicle_id, std::uint64_t seq) {
  S s;
  s.vehicle_id = vehicle_id;
  s.seq = seq;
  return s;
}

/// The VehicleState sample of a measured state.
inline StateSample state_sample(const VehicleState& state, std::int32_t vehicle_id, std::uint64_t seq,
                                std::int64_t stamp_ns, std::uint32_t source_id) {
  auto s = with_header<StateSample>(vehicle_id, seq);
  s.stamp_ns = stamp_ns;
  s.source_id = source_id;
  s.state = state;
  return s;
}

/// The ThrusterStatus sample of the plant emulator for the period from sim_time (s): it knows its delivered thrust
/// exactly (its model's) and is the only one that knows the ground truth; thruster-level measurements (RPM, current)
/// it does not emulate. truth: the vehicle's true state at sim_time when the state it published was noisy (else
/// empty, the published state being the truth).
inline ThrusterStatusSample emulator_status_sample(std::int32_t vehicle_id, std::uint64_t seq, double sim_time,
                                                   const Vec8& commanded, const Vec8& applied,
                                                   const Vec8& effectiveness, const std::optional<VehicleState>& truth,
                                                   std::int64_t stamp_ns) {
  auto s = with_header<ThrusterStatusSample>(vehicle_id, seq);
  s.sim_time = sim_time;
  s.commanded = commanded;
  s.thrust = applied;
  s.applied = applied;
  s.effectiveness = effectiveness;
  if (truth) {
    s.true_eta = truth->eta;
    s.true_nu = truth->nu;
  }
  s.stamp_ns = stamp_ns;
  return s;
}

/// The ThrusterCommand sample of a control step answering state_seq.
inline CommandSample command_sample(const ControlOutput& out, ControllerMode mode, std::int32_t vehicle_id,
                                    std::uint64_t seq, std::uint64_t state_seq, std::int64_t stamp_ns) {
  auto s = with_header<CommandSample>(vehicle_id, seq);
  s.state_seq = state_seq;
  s.stamp_ns = stamp_ns;
  s.u = out.u;
  s.saturated = out.clipped;
  s.mode = mode;
  s.status = out.status;
  return s;
}

/// The ControllerStatus sample of a control step at sim_time (s).
inline ControllerStatusSample controller_status_sample(const ControlOutput& out, const ControllerTiming& timing,
                                                       std::int32_t vehicle_id, std::uint64_t seq, double sim_time) {
  auto s = with_header<ControllerStatusSample>(vehicle_id, seq);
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
  s.unreachable_axes = out.unreachable_axes;
  s.short_axes = out.short_axes;
  s.given_up_axes = out.given_up_axes;
  s.timing = timing;
  return s;
}

}  // namespace auv::dds
