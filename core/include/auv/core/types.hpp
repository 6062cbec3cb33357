#pragma once
/// Fixed-size Eigen types shared by the whole math library (SI units throughout).
#include <Eigen/Core>

namespace auv {

inline constexpr int kDof = 6;        ///< degrees of freedom of the vehicle
inline constexpr int kThrusters = 8;  ///< number of thrusters on ODIN
inline constexpr int kRbfNodes = 20;  ///< hidden nodes of the RBF network (paper, Sec. 4)

using Vec3 = Eigen::Matrix<double, 3, 1>;
using Mat3 = Eigen::Matrix<double, 3, 3>;
using Vec6 = Eigen::Matrix<double, kDof, 1>;   ///< η = [x y z φ θ ψ] (NED, rad) or ν = [u v w p q r] (body)
using Mat6 = Eigen::Matrix<double, kDof, kDof>;
using Vec8 = Eigen::Matrix<double, kThrusters, 1>;  ///< one value per thruster (N, or unitless for E)
using Mat68 = Eigen::Matrix<double, kDof, kThrusters>;  ///< thrust configuration matrix B
using Mat86 = Eigen::Matrix<double, kThrusters, kDof>;  ///< allocation matrix (e.g. B⁺)
using Vec12 = Eigen::Matrix<double, 2 * kDof, 1>;       ///< plant state [η; ν]

/// Pose η (NED frame, m and rad) and body velocity ν (m/s, rad/s) at one instant.
struct VehicleState {
  double t = 0.0;           ///< simulated time (s)
  Vec6 eta = Vec6::Zero();  ///< pose in the NED frame
  Vec6 nu = Vec6::Zero();   ///< velocity in the body frame
};

}  // namespace auv
