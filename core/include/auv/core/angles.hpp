#pragma once
/// Angle helpers.
#include <cmath>

namespace auv {

inline constexpr double kPi = 3.14159265358979323846;

/// Wraps an angle (rad) into (−π, π].
inline double wrap_angle(double a) {
  double w = std::remainder(a, 2.0 * kPi);  // in [−π, π]
  if (w <= -kPi) w += 2.0 * kPi;
  return w;
}

}  // namespace auv
