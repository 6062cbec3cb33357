#include "auv/core/reference.hpp"

#include <cmath>

namespace auv {

ReferenceSample sample_reference(const ReferenceParams& p, double t) {
  ReferenceSample r;
  if (p.kind == ReferenceKind::kSetpoint) {
    r.eta = p.setpoint;
    return r;
  }
  const HelixParams& h = p.helix;
  const double w = h.omega_radps;
  const double s = std::sin(w * t), c = std::cos(w * t);
  r.eta << h.radius_m * s, -h.radius_m * c, h.z0_m + h.climb_mps * t, 0.0, h.pitch_rad, h.yaw0_rad + w * t;
  r.eta_dot << h.radius_m * w * c, h.radius_m * w * s, h.climb_mps, 0.0, 0.0, w;
  r.eta_ddot << -h.radius_m * w * w * s, h.radius_m * w * w * c, 0.0, 0.0, 0.0, 0.0;
  return r;
}

}  // namespace auv
