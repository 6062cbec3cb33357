#pragma once
/// Thruster calibration: newtons ↔ PWM pulse width (µs) through a measured thrust curve, with the
/// ESC's dead band around neutral, mounting direction, output limits and a slew limit. The
/// conversions are pure functions (no allocation, no exceptions); the YAML loader (auv/io/calibration.hpp)
/// validates in the project's style (file, key, reason). bridge/config/t200.yaml is a T200 at 16 V.
/// In core because the bridge and the plant emulator share it: the same curve drives both.
#include <array>
#include <cstddef>
#include <optional>
#include <string>

#include "auv/core/types.hpp"

namespace auv {

inline constexpr std::size_t kMaxCurvePoints = 32;  ///< points per direction (fixed, no allocation)

/// One measured point of a thrust curve.
struct CurvePoint {
  double thrust_n = 0.0;  ///< thrust along the thruster's axis (N; negative in reverse)
  double pwm_us = 0.0;    ///< pulse width giving it (µs)
  double rpm = 0.0;       ///< shaft speed there (rev/min, the curve's own sign); meaningful when Curve::has_rpm
};

/// The measured points of one direction, from neutral outwards.
struct Curve {
  std::array<CurvePoint, kMaxCurvePoints> points{};  ///< first `size` valid
  std::size_t size = 0;                              ///< points given
  bool has_rpm = false;                              ///< every point carries its rpm (the optional third value)
};

/// One thruster's calibration. The curve is implicitly anchored at (0 N, neutral ± dead band):
/// any non-zero thrust starts at the dead band's edge, zero thrust is neutral exactly.
struct ThrusterCalibration {
  double neutral_us = 1500.0;     ///< pulse width of zero thrust (µs)
  double dead_band_us = 25.0;     ///< half-width of the band around neutral giving no thrust (µs)
  double min_us = 1100.0;         ///< lowest pulse width ever sent (µs)
  double max_us = 1900.0;         ///< highest pulse width ever sent (µs)
  double slew_us_per_s = 4000.0;  ///< fastest change of the pulse width (µs/s)
  bool reversed = false;          ///< mounted or wired backwards: +N of the vehicle is the curve's reverse
  Curve forward;                  ///< thrust > 0 rising with pulse width > neutral + dead band
  Curve reverse;                  ///< thrust < 0 falling with pulse width < neutral − dead band
};

/// The calibration of every thruster of the vehicle (index i is thruster i + 1).
struct Calibration {
  std::array<ThrusterCalibration, kThrusters> thrusters{};  ///< per thruster
  std::string source;                                       ///< where it was loaded from
};

/// Pulse width (µs) for a thrust (N, the vehicle's sign convention): dead band skipped, curve
/// interpolated linearly, clamped to the curve's end and to [min_us, max_us]. Zero and non-finite
/// thrust give neutral.
double thrust_to_pwm(const ThrusterCalibration& c, double thrust_n) noexcept;

/// Thrust (N, the vehicle's sign convention) a pulse width gives: the inverse of thrust_to_pwm
/// (0 inside the dead band, clamped to the curve's ends; NaN for a non-finite width). Exact
/// (to rounding) on thrust_to_pwm's results that the limits did not clamp.
double pwm_to_thrust(const ThrusterCalibration& c, double pwm_us) noexcept;

/// The pulse width after dt_s of moving from prev_us towards target_us at most slew_us_per_s;
/// prev_us when dt_s is not a finite positive number or target_us is not finite.
double slew_step(const ThrusterCalibration& c, double prev_us, double target_us, double dt_s) noexcept;

/// Shaft speed (rev/min, the curve's own sign: > 0 on the forward curve) a pulse width gives, through
/// the curve's rpm column: 0 inside the dead band, linear from (0 N, 0 rpm) through the points,
/// clamped to the curve's end. Empty when the calibration has no rpm column or the width is not finite.
std::optional<double> pwm_to_rpm(const ThrusterCalibration& c, double pwm_us) noexcept;

/// Thrust (N, the vehicle's sign convention) a measured shaft speed (rev/min, the curve's own sign)
/// gives, through the curve's rpm column: linear from (0 rpm, 0 N) through the points, clamped to
/// the curve's end. The inverse of pwm_to_rpm. Empty without an rpm column or for a non-finite rpm.
std::optional<double> rpm_to_thrust(const ThrusterCalibration& c, double rpm) noexcept;

/// A pulse width as a normalised actuator control (SET_ACTUATOR_CONTROL_TARGET): −1 at min_us,
/// 0 at neutral, +1 at max_us, linear on each side (the sides may differ in length); clamped.
double pwm_to_normalised(const ThrusterCalibration& c, double pwm_us) noexcept;

/// Greatest forward and reverse thrust (N, the curve's own sign) within [min_us, max_us].
struct ThrustLimits {
  double forward_n;  ///< > 0
  double reverse_n;  ///< < 0
};
/// The thrust a calibration can deliver at its pulse-width limits (in the thruster's own direction).
ThrustLimits thrust_limits(const ThrusterCalibration& c) noexcept;

}  // namespace auv
