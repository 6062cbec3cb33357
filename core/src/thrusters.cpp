#include "auv/core/thrusters.hpp"

#include <cmath>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "auv/core/angles.hpp"

namespace auv {

ThrusterGeometry odin_geometry(double l, double lz) {
  ThrusterGeometry g;
  for (int i = 0; i < 4; ++i) {
    const double az = kPi / 4.0 + kPi / 2.0 * i;
    const double c = std::cos(az), s = std::sin(az);
    g.position[i] = Vec3(lz * c, lz * s, 0.0);
    g.direction[i] = Vec3(-s, c, 0.0);  // tangential: a positive command turns the vehicle +yaw
    g.position[i + 4] = Vec3(l * c, l * s, 0.0);
    g.direction[i + 4] = Vec3(0.0, 0.0, 1.0);  // vertical, pushing +z (down, NED)
  }
  return g;
}

Mat68 configuration_matrix(const ThrusterGeometry& g) {
  Mat68 b;
  for (int i = 0; i < kThrusters; ++i) {
    b.block<3, 1>(0, i) = g.direction[i];
    b.block<3, 1>(3, i) = g.position[i].cross(g.direction[i]);
  }
  return b;
}

Mat86 pseudo_inverse(const Mat68& b) { return b.transpose() * (b * b.transpose()).inverse(); }

Vec8 saturate(const Vec8& u, double umax) { return u.cwiseMax(-umax).cwiseMin(umax); }

std::array<bool, kThrusters> saturated_flags(const Vec8& u, double umax) {
  std::array<bool, kThrusters> f{};
  for (int i = 0; i < kThrusters; ++i) f[i] = std::abs(u(i)) >= umax - 1e-9;
  return f;
}

}  // namespace auv
