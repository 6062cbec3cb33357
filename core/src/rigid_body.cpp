#include "auv/core/rigid_body.hpp"

#include <cmath>

#include "auv/core/angles.hpp"

namespace auv {

RigidBodyParams nominal_params(const OdinHull& h) {
  RigidBodyParams p;
  const double r3 = h.radius_m * h.radius_m * h.radius_m;
  p.mass_kg = h.mass_kg;
  p.added_mass_kg = 2.0 * kPi * h.water_density * r3 / 3.0;
  p.inertia_kgm2 = 8.0 * kPi * h.vehicle_density * r3 * h.radius_m * h.radius_m / 15.0;
  p.cg_below_centre_m = h.cg_below_centre_m;
  p.gravity_mps2 = h.gravity_mps2;
  p.buoyancy_n = 4.0 * kPi * h.water_density * r3 * h.gravity_mps2 / 3.0;
  p.lin_quad_damping = h.lin_quad_damping;
  p.lin_damping = h.lin_damping;
  p.ang_quad_damping = h.ang_quad_damping;
  p.ang_damping = h.ang_damping;
  return p;
}

RigidBodyParams scaled_params(const RigidBodyParams& n, const PlantScaling& s) {
  RigidBodyParams p = n;
  p.mass_kg = n.mass_kg * s.mass;
  p.inertia_kgm2 = n.inertia_kgm2 * s.inertia;
  p.lin_quad_damping = n.lin_quad_damping * s.damping;
  p.lin_damping = n.lin_damping * s.damping;
  p.ang_quad_damping = n.ang_quad_damping * s.damping;
  p.ang_damping = n.ang_damping * s.damping;
  return p;
}

Mat6 mass_matrix(const RigidBodyParams& p) {
  const double ma = p.mass_kg + p.added_mass_kg;
  const double mz = p.mass_kg * p.cg_below_centre_m;
  const double i = p.inertia_kgm2;
  Mat6 m;
  m << ma, 0, 0, 0, mz, 0,
      0, ma, 0, -mz, 0, 0,
      0, 0, ma, 0, 0, 0,
      0, -mz, 0, i, 0, 0,
      mz, 0, 0, 0, i, 0,
      0, 0, 0, 0, 0, i;
  return m;
}

Mat6 coriolis_matrix(const RigidBodyParams& par, const Vec6& nu) {
  const double m = par.mass_kg;
  const double mz = m * par.cg_below_centre_m;
  const double i = par.inertia_kgm2;
  const double u = nu(0), v = nu(1), w = nu(2), p = nu(3), q = nu(4), r = nu(5);
  Mat6 c;
  c << 0, 0, 0, mz * r, 2 * m * w, -2 * m * v,
      0, 0, 0, -2 * m * w, mz * r, 2 * m * u,
      0, 0, 0, 2 * m * v - mz * p, -2 * m * u - mz * q, 0,
      -mz * r, 2 * m * w, -2 * m * v + mz * p, 0, i * r, -i * q,
      -2 * m * w, -mz * r, 2 * m * u + mz * q, -i * r, 0, i * p,
      2 * m * v, -2 * m * u, 0, i * q, -i * p, 0;
  return c;
}

Vec6 coriolis_force(const RigidBodyParams& par, const Vec6& nu) {
  const double m = par.mass_kg;
  const double mz = m * par.cg_below_centre_m;
  const double i = par.inertia_kgm2;
  const double u = nu(0), v = nu(1), w = nu(2), p = nu(3), q = nu(4), r = nu(5);
  Vec6 f;
  f(0) = mz * r * p + 2 * m * w * q - 2 * m * v * r;
  f(1) = -2 * m * w * p + mz * r * q + 2 * m * u * r;
  f(2) = (2 * m * v - mz * p) * p + (-2 * m * u - mz * q) * q;
  f(3) = -mz * r * u + 2 * m * w * v + (-2 * m * v + mz * p) * w + i * r * q - i * q * r;
  f(4) = -2 * m * w * u - mz * r * v + (2 * m * u + mz * q) * w - i * r * p + i * p * r;
  f(5) = 2 * m * v * u - 2 * m * u * v + i * q * p - i * p * q;
  return f;
}

Mat6 damping_matrix(const RigidBodyParams& p, const Vec6& nu) {
  Vec6 d;
  for (int k = 0; k < 3; ++k) d(k) = p.lin_quad_damping * std::abs(nu(k)) + p.lin_damping;
  for (int k = 3; k < 6; ++k) d(k) = p.ang_quad_damping * std::abs(nu(k)) + p.ang_damping;
  return d.asDiagonal();
}

Vec6 damping_force(const RigidBodyParams& p, const Vec6& nu) {
  Vec6 f;
  for (int k = 0; k < 3; ++k) f(k) = (p.lin_quad_damping * std::abs(nu(k)) + p.lin_damping) * nu(k);
  for (int k = 3; k < 6; ++k) f(k) = (p.ang_quad_damping * std::abs(nu(k)) + p.ang_damping) * nu(k);
  return f;
}

Vec6 restoring_force(const RigidBodyParams& p, const Vec6& eta) { return restoring_force(p, EulerTrig(eta)); }

Vec6 restoring_force(const RigidBodyParams& p, const EulerTrig& c) {
  const double weight = p.mass_kg * p.gravity_mps2;
  const double net = weight - p.buoyancy_n;
  const double sphi = c.sphi, cphi = c.cphi, sth = c.sth, cth = c.cth;
  Vec6 g;
  g << net * sth, -net * cth * sphi, -net * cth * cphi, p.cg_below_centre_m * weight * cth * sphi,
      p.cg_below_centre_m * weight * sth, 0.0;
  return g;
}

}  // namespace auv
