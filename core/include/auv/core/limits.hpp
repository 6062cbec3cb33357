#pragma once
/// The physical limit of an allocation under a fault (spec §4): the first time at which the
/// thrusters, as degraded, can no longer supply the force the reference needs.
#include <optional>
#include <vector>

#include "auv/core/allocation.hpp"
#include "auv/core/faults.hpp"
#include "auv/core/plant.hpp"
#include "auv/core/reference.hpp"

namespace auv {

/// The generalized force (body) the true plant needs to follow the reference exactly at time t:
/// M ν̇d + C(νd)νd + D(νd)νd + g(ηd) + τd(t), with νd = J⁻¹η̇d.
Vec6 reference_force(const PlantModel& plant, const ReferenceSample& ref, double t);

/// Largest per-thruster command (N) needed to deliver τ through faulty thrusters E with the given
/// allocation: B⁺ (the controller does not know E: u = B⁺(BEB⁺)⁻¹τ) or min-max on BE.
/// Empty when no command at all can deliver τ (BE lost rank).
std::optional<double> thrust_need(const Mat68& b, const Vec8& effectiveness, const Vec6& tau,
                                  AllocationStrategy strategy);

/// First time in [0, t_end] (sampled every dt) at which the need exceeds umax; empty if never.
std::optional<double> physical_limit_time(const PlantModel& plant, const ReferenceParams& reference,
                                          const FaultSchedule& faults, AllocationStrategy strategy,
                                          double t_end, double dt = 0.1);

}  // namespace auv
