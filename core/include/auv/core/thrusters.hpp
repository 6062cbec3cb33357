#pragma once
/// Thruster geometry → configuration matrix B, saturation and the B⁺ pseudo-inverse (spec §2).
#include <array>

#include "auv/core/types.hpp"

namespace auv {

/// ODIN's thruster saturation (N), the paper's 150 N: the one default every umax starts from.
inline constexpr double kDefaultUmaxN = 150.0;

/// Where each thruster sits and which way it pushes (body frame, m; unit vectors).
struct ThrusterGeometry {
  std::array<Vec3, kThrusters> position{};   ///< thruster location relative to the centre (m)
  std::array<Vec3, kThrusters> direction{};  ///< unit thrust direction (positive command)
};

/// ODIN's layout [project]: T1–T4 horizontal and tangential at radius lz, T5–T8 vertical (+z) at
/// radius l, all at azimuths 45°, 135°, 225°, 315°.
ThrusterGeometry odin_geometry(double vertical_radius_m = 0.381, double horizontal_radius_m = 0.508);

/// B (6×8): column i = [dᵢ; rᵢ × dᵢ], a pure function of the geometry.
Mat68 configuration_matrix(const ThrusterGeometry& geometry);

/// B⁺ = Bᵀ(BBᵀ)⁻¹ (8×6), the minimum-norm right inverse; B must have full row rank.
Mat86 pseudo_inverse(const Mat68& b);

/// sat(uᵢ) = uᵢ if |uᵢ| ≤ umax, else umax·sgn(uᵢ) (N).
Vec8 saturate(const Vec8& u, double umax_n);

/// True where |uᵢ| ≥ umax (within 1e-9 N), the thrusters at their limit.
std::array<bool, kThrusters> saturated_flags(const Vec8& u, double umax_n);

}  // namespace auv
