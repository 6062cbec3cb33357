// The calibration's optional rpm column: pwm_to_rpm, rpm_to_thrust (the bridge's "thrust estimated
// from RPM") and the loader's rules for it (every point or none, moving away from 0).
#include <cmath>
#include <string>

#include <catch2/catch.hpp>

#include "auv/core/thruster_curve.hpp"
#include "auv/io/calibration.hpp"
#include "auv/io/config.hpp"

using Catch::Matchers::Contains;

namespace {

const std::string kT200 = std::string(AUV_TEST_BRIDGE_CONFIG_DIR) + "/t200.yaml";

/// A file with an rpm column; `fwd` / `rev` replace the curves.
std::string doc(const std::string& fwd = "[[1, 1550, 500], [10, 1700, 1500], [40, 1900, 3000]]",
                const std::string& rev = "[[-1, 1450, -500], [-30, 1100, -3000]]") {
  return "thruster:\n  forward: " + fwd + "\n  reverse: " + rev + "\n";
}

std::string reason_of(const std::string& yaml, const std::string& key) {
  try {
    auv::io::load_calibration_from_string(yaml, "cal.yaml");
  } catch (const auv::io::ConfigError& e) {
    CHECK(e.key() == key);
    return e.reason();
  }
  FAIL("accepted:\n" << yaml);
  return "";
}

}  // namespace

TEST_CASE("The shipped T200 table carries an rpm for every point", "[bridge][calibration][rpm]") {
  const auv::ThrusterCalibration c = auv::io::load_calibration(kT200).thrusters[0];
  REQUIRE(c.forward.has_rpm);
  REQUIRE(c.reverse.has_rpm);
  CHECK(c.forward.points[8].rpm == 3700);
  CHECK(c.reverse.points[8].rpm == -3650);
  // Table points map exactly, both ways.
  CHECK(*auv::pwm_to_rpm(c, 1700) == Approx(2230));
  CHECK(*auv::pwm_to_rpm(c, 1300) == Approx(-2230));
  CHECK(*auv::rpm_to_thrust(c, 2230) == Approx(18.63));
  CHECK(*auv::rpm_to_thrust(c, -3080) == Approx(-28.64));
  // Dead band: no rotation; between (0, 0) and the first point: linear.
  CHECK(*auv::pwm_to_rpm(c, 1510) == 0.0);
  CHECK(*auv::rpm_to_thrust(c, 0.0) == 0.0);
  CHECK(*auv::rpm_to_thrust(c, 200) == Approx(0.59 / 2));
  // Beyond the curve: its end.
  CHECK(*auv::rpm_to_thrust(c, 9000) == Approx(51.48));
  CHECK(*auv::rpm_to_thrust(c, -9000) == Approx(-40.21));
  CHECK_FALSE(auv::rpm_to_thrust(c, std::nan("")));
  CHECK_FALSE(auv::pwm_to_rpm(c, INFINITY));
}

TEST_CASE("rpm_to_thrust inverts the curve: the thrust a width's rpm gives is the width's thrust", "[bridge][calibration][rpm]") {
  auv::ThrusterCalibration c = auv::io::load_calibration(kT200).thrusters[0];
  for (const bool reversed : {false, true}) {
    c.reversed = reversed;
    for (double us = 1100; us <= 1900; us += 3.7) {
      INFO(us << " reversed " << reversed);
      const double rpm = *auv::pwm_to_rpm(c, us);
      CHECK(*auv::rpm_to_thrust(c, rpm) == Approx(auv::pwm_to_thrust(c, us)).margin(1e-9));
      CHECK((rpm > 0) == (us > 1525));  // the shaft's own sign, whatever the mounting
    }
  }
}

TEST_CASE("Without an rpm column the estimate is empty, and the old two-value files still load", "[bridge][calibration][rpm]") {
  const auv::Calibration cal = auv::io::load_calibration_from_string(
      "thruster:\n  forward: [[1, 1550], [40, 1900]]\n  reverse: [[-1, 1450], [-30, 1100]]\n", "cal.yaml");
  const auv::ThrusterCalibration& c = cal.thrusters[0];
  CHECK_FALSE(c.forward.has_rpm);
  CHECK_FALSE(auv::rpm_to_thrust(c, 1000));
  CHECK_FALSE(auv::pwm_to_rpm(c, 1700));
  CHECK(auv::pwm_to_thrust(c, 1900) == Approx(40));
}

TEST_CASE("The rpm column is validated: every point or none, moving away from 0", "[bridge][calibration][rpm]") {
  CHECK_NOTHROW(auv::io::load_calibration_from_string(doc(), "cal.yaml"));
  CHECK_THAT(reason_of(doc("[[1, 1550, 500], [10, 1700]]"), "thruster.forward[1]"),
             Contains("like thruster.forward[0] (rpm: every point or none)"));
  CHECK_THAT(reason_of(doc("[[1, 1550], [10, 1700, 900]]"), "thruster.forward[1]"), Contains("every point or none"));
  CHECK_THAT(reason_of(doc("[[1, 1550], [10, 1700]]"), "thruster.reverse[0]"),
             Contains("or an rpm on every point of both curves"));
  CHECK_THAT(reason_of(doc("[[1, 1550, 500], [10, 1700, 400]]"), "thruster.forward[1]"),
             Contains("rpm must rise from 0 and from point to point (got 400 after 500)"));
  CHECK_THAT(reason_of(doc("[[1, 1550, -5]]"), "thruster.forward[0]"), Contains("rpm must rise"));
  CHECK_THAT(reason_of(doc("[[1, 1550, 500]]", "[[-1, 1450, -500], [-30, 1100, -400]]"), "thruster.reverse[1]"),
             Contains("rpm must fall"));
  CHECK_THAT(reason_of(doc("[[1, 1550, .inf]]"), "thruster.forward[0]"), Contains("finite"));
  CHECK_THAT(reason_of(doc("[[1, 1550, 5, 6]]"), "thruster.forward[0]"),
             Contains("or [thrust N, pulse width µs, rpm]"));
}
