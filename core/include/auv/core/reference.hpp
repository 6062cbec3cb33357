#pragma once
/// Reference trajectories ηd(t) with their first and second derivatives (spec §4).
#include "auv/core/types.hpp"

namespace auv {

/// ηd, η̇d, η̈d at one instant (NED frame).
struct ReferenceSample {
  Vec6 eta = Vec6::Zero();       ///< desired pose (m, rad)
  Vec6 eta_dot = Vec6::Zero();   ///< its rate (m/s, rad/s)
  Vec6 eta_ddot = Vec6::Zero();  ///< its acceleration (m/s², rad/s²)
};

/// The paper's helix [project signs]: xd = R sin ωt, yd = −R cos ωt, zd = z0 + ċ t, φd = 0,
/// θd = pitch, ψd = ωt + ψ0.
struct HelixParams {
  double radius_m = 1.0;                    ///< R (m)
  double omega_radps = 0.15707963267948966;  ///< ω = 0.05π (rad/s)
  double z0_m = 1.0;                        ///< depth at t = 0 (m)
  double climb_mps = 0.05;                  ///< depth rate ċ (m/s, positive is deeper)
  double pitch_rad = -0.30816907111598496;  ///< θd = −arctan(1/π) (rad)
  double yaw0_rad = 0.0;                    ///< ψd at t = 0 (rad)
};

/// The trajectory kinds the project ships.
enum class ReferenceKind { kHelix, kSetpoint };

/// A reference: either the helix or a constant set-point.
struct ReferenceParams {
  ReferenceKind kind = ReferenceKind::kHelix;  ///< which trajectory
  HelixParams helix{};                         ///< used when kind is kHelix
  Vec6 setpoint = Vec6::Zero();                ///< used when kind is kSetpoint (m, rad)
};

/// Samples the reference at time t (s).
ReferenceSample sample_reference(const ReferenceParams& p, double t);

}  // namespace auv
