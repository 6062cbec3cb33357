#pragma once
/// Rigid-body model of the near-spherical ODIN vehicle: M, C(ν), D(ν), g(η) (spec §1).
#include "auv/core/kinematics.hpp"
#include "auv/core/types.hpp"

namespace auv {

/// Physical parameters of one model (the controller's nominal one, or the plant's "true" one).
struct RigidBodyParams {
  double mass_kg = 125.0;            ///< rigid-body mass m (kg); weight W = m g
  double added_mass_kg = 0.0;        ///< added mass of the hull (kg), added to m on the diagonal of M
  double inertia_kgm2 = 0.0;         ///< I = Ix = Iy = Iz (kg·m²)
  double cg_below_centre_m = 0.05;   ///< zd: centre of gravity below the centre of buoyancy (m)
  double gravity_mps2 = 9.81;        ///< g (m/s²)
  double buoyancy_n = 0.0;           ///< Bf, buoyancy force (N)
  double lin_quad_damping = 148.0;   ///< dt1: translational quadratic damping (N·s²/m²)
  double lin_damping = 100.0;        ///< dt2: translational linear damping (N·s/m)
  double ang_quad_damping = 280.0;   ///< d1: angular quadratic damping (N·m·s²)
  double ang_damping = 230.0;        ///< d2: angular linear damping (N·m·s)
};

/// Geometry and densities from which ODIN's nominal parameters are derived (spec §1).
struct OdinHull {
  double mass_kg = 125.0;            ///< m̄ (kg)
  double radius_m = 0.31;            ///< r0 (m)
  double cg_below_centre_m = 0.05;   ///< zd (m)
  double water_density = 1000.0;     ///< ρ1 (kg/m³)
  double vehicle_density = 965.0;    ///< ρ2 (kg/m³)
  double gravity_mps2 = 9.81;        ///< g (m/s²)
  double lin_quad_damping = 148.0;   ///< dt1
  double lin_damping = 100.0;        ///< dt2
  double ang_quad_damping = 280.0;   ///< d1
  double ang_damping = 230.0;        ///< d2
};

/// Nominal parameters: ma = m̄ + 2πρ1r0³/3, I = 8πρ2r0⁵/15, Bf = 4πρ1r0³g/3.
RigidBodyParams nominal_params(const OdinHull& hull);

/// Scaling from the nominal to the [project] true plant of spec §1.
struct PlantScaling {
  double mass = 1.10;     ///< factor on the rigid-body mass wherever m̄ appears (added mass unscaled)
  double inertia = 1.10;  ///< factor on I
  double damping = 1.20;  ///< factor on all four damping coefficients
};

/// The true plant's parameters: nominal ones scaled (buoyancy unchanged).
RigidBodyParams scaled_params(const RigidBodyParams& nominal, const PlantScaling& scale);

/// M (6×6, constant, symmetric positive definite).
Mat6 mass_matrix(const RigidBodyParams& p);

/// C(ν) with the paper's 2m factors (skew-symmetric, so νᵀCν = 0).
Mat6 coriolis_matrix(const RigidBodyParams& p, const Vec6& nu);

/// C(ν)ν without forming C (the plant's hot path).
Vec6 coriolis_force(const RigidBodyParams& p, const Vec6& nu);

/// D(ν) = diag(dt1|u|+dt2, …, d1|r|+d2).
Mat6 damping_matrix(const RigidBodyParams& p, const Vec6& nu);

/// D(ν)ν without forming D.
Vec6 damping_force(const RigidBodyParams& p, const Vec6& nu);

/// g(η): restoring forces and moments of weight and buoyancy (body frame).
Vec6 restoring_force(const RigidBodyParams& p, const Vec6& eta);

/// g(η) from precomputed trigonometry (shared with J in the plant's hot path).
Vec6 restoring_force(const RigidBodyParams& p, const EulerTrig& trig);

}  // namespace auv
