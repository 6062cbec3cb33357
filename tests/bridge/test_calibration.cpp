// Thruster calibration: N ↔ µs through the T200 table, dead band, direction, clamps, slew, and
// the YAML loader's refusals (file, key, reason).
#include <cmath>
#include <string>

#include <catch2/catch.hpp>

#include "auv/core/thruster_curve.hpp"
#include "auv/io/calibration.hpp"
#include "auv/io/config.hpp"

using Catch::Matchers::Contains;

namespace {

const std::string kT200 = std::string(AUV_TEST_BRIDGE_CONFIG_DIR) + "/t200.yaml";

auv::ThrusterCalibration t200() { return auv::io::load_calibration(kT200).thrusters[0]; }

/// A small valid file; `extra` is appended inside `thruster:`, `tail` after it.
std::string doc(const std::string& extra = "", const std::string& tail = "") {
  return "thruster:\n"
         "  forward: [[1, 1550], [10, 1700], [40, 1900]]\n"
         "  reverse: [[-1, 1450], [-8, 1300], [-30, 1100]]\n" +
         extra + tail;
}

/// The ConfigError a document raises (its file is "cal.yaml").
auv::io::ConfigError error_of(const std::string& yaml) {
  try {
    auv::io::load_calibration_from_string(yaml, "cal.yaml");
  } catch (const auv::io::ConfigError& e) {
    return e;
  }
  FAIL("accepted:\n" << yaml);
  throw;  // not reached
}

}  // namespace

TEST_CASE("The shipped T200 table loads for every thruster", "[bridge][calibration]") {
  const auv::Calibration cal = auv::io::load_calibration(kT200);
  CHECK(cal.source == kT200);
  for (const auv::ThrusterCalibration& c : cal.thrusters) {
    CHECK(c.neutral_us == 1500);
    CHECK(c.dead_band_us == 25);
    CHECK(c.forward.size == 9);
    CHECK(c.reverse.size == 9);
    CHECK_FALSE(c.reversed);
  }
  const auv::ThrustLimits lim = auv::thrust_limits(cal.thrusters[0]);
  CHECK(lim.forward_n == Approx(51.48));  // ≈ 5.25 kgf
  CHECK(lim.reverse_n == Approx(-40.21)); // ≈ 4.1 kgf
}

TEST_CASE("Newtons to microseconds: neutral, dead band, interpolation, clamps", "[bridge][calibration]") {
  const auv::ThrusterCalibration c = t200();
  CHECK(auv::thrust_to_pwm(c, 0.0) == 1500.0);
  CHECK(auv::thrust_to_pwm(c, std::nan("")) == 1500.0);
  CHECK(auv::thrust_to_pwm(c, INFINITY) == 1500.0);
  // Any thrust skips the ESC's dead band: it starts at its edge.
  CHECK(auv::thrust_to_pwm(c, 1e-9) == Approx(1525.0));
  CHECK(auv::thrust_to_pwm(c, -1e-9) == Approx(1475.0));
  CHECK(auv::thrust_to_pwm(c, 0.59) == Approx(1540.0));           // a table point
  CHECK(auv::thrust_to_pwm(c, (11.47 + 18.63) / 2) == Approx(1675.0));  // half way between two
  CHECK(auv::thrust_to_pwm(c, -15.0) == Approx(1300.0));
  CHECK(auv::thrust_to_pwm(c, 1000.0) == 1900.0);   // beyond the curve: its end
  CHECK(auv::thrust_to_pwm(c, -1000.0) == 1100.0);
  auv::ThrusterCalibration limited = c;
  limited.max_us = 1700;
  limited.min_us = 1350;
  CHECK(auv::thrust_to_pwm(limited, 40.0) == 1700.0);  // the limits cut the curve
  CHECK(auv::thrust_to_pwm(limited, -30.0) == 1350.0);
  CHECK(auv::thrust_limits(limited).forward_n == Approx(18.63));
  CHECK(auv::thrust_limits(limited).reverse_n == Approx(-9.22));
}

TEST_CASE("Microseconds to newtons inverts it exactly where it is invertible", "[bridge][calibration]") {
  const auv::ThrusterCalibration c = t200();
  for (double f = -40.21; f <= 51.48; f += 0.0731) {
    if (f == 0.0) continue;
    INFO("thrust " << f);
    CHECK(std::abs(auv::pwm_to_thrust(c, auv::thrust_to_pwm(c, f)) - f) <= 1e-6);
  }
  for (double us = 1100; us <= 1900; us += 0.37) {
    if (std::abs(us - 1500) <= 25) continue;
    INFO("width " << us);
    CHECK(std::abs(auv::thrust_to_pwm(c, auv::pwm_to_thrust(c, us)) - us) <= 1e-6);
  }
  for (double us = 1475; us <= 1525; us += 0.5) CHECK(auv::pwm_to_thrust(c, us) == 0.0);  // the dead band
  CHECK(auv::pwm_to_thrust(c, 2100) == Approx(51.48));  // past the curve: its end
  CHECK(auv::pwm_to_thrust(c, 900) == Approx(-40.21));
  CHECK(std::isnan(auv::pwm_to_thrust(c, std::nan(""))));
}

TEST_CASE("Normalised controls: −1 at min_us, 0 at neutral, +1 at max_us, each side on its own", "[bridge][calibration]") {
  auv::ThrusterCalibration c = t200();
  c.min_us = 1300;  // a shorter reverse side
  CHECK(auv::pwm_to_normalised(c, 1500) == 0.0);
  CHECK(auv::pwm_to_normalised(c, 1900) == 1.0);
  CHECK(auv::pwm_to_normalised(c, 1700) == Approx(0.5));
  CHECK(auv::pwm_to_normalised(c, 1300) == -1.0);
  CHECK(auv::pwm_to_normalised(c, 1400) == Approx(-0.5));
  CHECK(auv::pwm_to_normalised(c, 1000) == -1.0);
  CHECK(auv::pwm_to_normalised(c, 2500) == 1.0);
  CHECK(auv::pwm_to_normalised(c, std::nan("")) == 0.0);
}

TEST_CASE("A reversed thruster uses the other side of its curve", "[bridge][calibration]") {
  const auv::ThrusterCalibration c = t200();
  auv::ThrusterCalibration r = c;
  r.reversed = true;
  for (double f : {-30.0, -2.0, 0.4, 5.0, 20.0}) {
    CHECK(auv::thrust_to_pwm(r, f) == auv::thrust_to_pwm(c, -f));
    CHECK(auv::pwm_to_thrust(r, auv::thrust_to_pwm(r, f)) == Approx(f).margin(1e-9));
  }
  CHECK(auv::thrust_to_pwm(r, 45.0) == 1100.0);  // +45 N asked: the reverse side tops out at 40.21 N
  CHECK(auv::thrust_limits(r).forward_n == auv::thrust_limits(c).forward_n);  // in its own direction
}

TEST_CASE("Slew limiting moves at most slew_us_per_s towards the target", "[bridge][calibration]") {
  const auv::ThrusterCalibration c = t200();  // 4000 µs/s
  CHECK(auv::slew_step(c, 1500, 1900, 0.01) == Approx(1540));
  CHECK(auv::slew_step(c, 1500, 1100, 0.01) == Approx(1460));
  CHECK(auv::slew_step(c, 1500, 1520, 0.01) == 1520);  // within reach: exactly there
  CHECK(auv::slew_step(c, 1500, 1900, 1.0) == 1900);
  CHECK(auv::slew_step(c, 1600, 1900, 0.0) == 1600);
  CHECK(auv::slew_step(c, 1600, 1900, -0.1) == 1600);
  CHECK(auv::slew_step(c, 1600, std::nan(""), 0.01) == 1600);
  CHECK(auv::slew_step(c, 1600, 1900, std::nan("")) == 1600);
  double us = 1100;
  int steps = 0;
  while (us < 1900 && steps < 1000) us = auv::slew_step(c, us, 1900, 0.001), ++steps;
  CHECK(steps == 200);  // 800 µs at 4000 µs/s: 0.2 s
}

TEST_CASE("Per-thruster entries override the common calibration", "[bridge][calibration]") {
  const auv::Calibration cal = auv::io::load_calibration_from_string(
      doc("", "thrusters:\n  - {id: 3, reversed: true}\n  - id: 8\n    max_us: 1800\n"), "cal.yaml");
  CHECK(cal.thrusters[2].reversed);
  CHECK_FALSE(cal.thrusters[1].reversed);
  CHECK(cal.thrusters[7].max_us == 1800);
  CHECK(cal.thrusters[0].max_us == 1900);
  CHECK(cal.thrusters[2].forward.size == 3);
}

TEST_CASE("A calibration that does not validate names the file, the key and the reason", "[bridge][calibration]") {
  struct Case {
    std::string yaml, key, reason;
  };
  const Case cases[] = {
      {"thruster:\n  forward: [[1, 1550], [0.5, 1700]]\n  reverse: [[-1, 1450]]\n", "thruster.forward[1]",
       "thrust must rise"},
      {"thruster:\n  forward: [[1, 1550], [2, 1540]]\n  reverse: [[-1, 1450]]\n", "thruster.forward[1]",
       "pulse width must rise"},
      {"thruster:\n  forward: [[1, 1550]]\n  reverse: [[-1, 1450], [-2, 1460]]\n", "thruster.reverse[1]",
       "pulse width must fall"},
      {"thruster:\n  forward: [[1, 1550]]\n  reverse: [[-1, 1450], [-0.5, 1300]]\n", "thruster.reverse[1]",
       "thrust must fall"},
      {"thruster:\n  forward: [[1, 1510]]\n  reverse: [[-1, 1450]]\n", "thruster.forward[0]",
       "above the dead band's edge 1525"},
      {"thruster:\n  forward: [[-1, 1550]]\n  reverse: [[-1, 1450]]\n", "thruster.forward[0]", "thrust must be > 0"},
      {"thruster:\n  forward: [[1, 1550]]\n  reverse: [[1, 1450]]\n", "thruster.reverse[0]", "thrust must be < 0"},
      {"thruster:\n  forward: []\n  reverse: [[-1, 1450]]\n", "thruster.forward", "at least one point"},
      {"thruster:\n  reverse: [[-1, 1450]]\n", "thruster.forward", "at least one point"},
      // rpm on every point of both curves or on none: forward has it, reverse does not.
      {"thruster:\n  forward: [[1, 1550, 3]]\n  reverse: [[-1, 1450]]\n", "thruster.forward[0]",
       "expected [thrust N, pulse width µs]"},
      {"thruster:\n  forward: [[1, 1550, 3, 4]]\n  reverse: [[-1, 1450]]\n", "thruster.forward[0]",
       "or [thrust N, pulse width µs, rpm]"},
      {"thruster:\n  forward: [[1, 1550, 300], [2, 1600]]\n  reverse: [[-1, 1450, -300]]\n", "thruster.forward[1]",
       "rpm: every point or none"},
      {"thruster:\n  forward: 5\n  reverse: [[-1, 1450]]\n", "thruster.forward", "expected a list"},
      {"thruster:\n  forward: [[.nan, 1550]]\n  reverse: [[-1, 1450]]\n", "thruster.forward[0]", "finite"},
      {doc("  min_us: 1480\n"), "thruster.min_us", "below neutral_us − dead_band_us = 1475"},
      {doc("  max_us: 1520\n"), "thruster.max_us", "above neutral_us + dead_band_us = 1525"},
      {doc("  neutral_us: 3000\n"), "thruster.neutral_us", "within [500, 2500] µs, got 3000"},
      {doc("  slew_us_per_s: 0\n"), "thruster.slew_us_per_s", "within (0, 1000000] µs/s, got 0"},
      {doc("  dead_band_us: abc\n"), "thruster.dead_band_us", "expected a number, got 'abc'"},
      {doc("  reversed: 2\n"), "thruster.reversed", "expected true or false"},
      {doc("  slew: 100\n"), "thruster.slew", "unknown key"},
      {doc("  max_us:\n"), "thruster.max_us", "has no value"},
      {doc("", "extra: 1\n"), "extra", "unknown key"},
      {"thrusters: []\n", "thruster", "missing"},
      {doc("", "thrusters:\n  - {reversed: true}\n"), "thrusters[0].id", "missing"},
      {doc("", "thrusters:\n  - {id: 9}\n"), "thrusters[0].id", "within [1, 8]"},
      {doc("", "thrusters:\n  - {id: 2}\n  - {id: 2}\n"), "thrusters[1].id", "given twice"},
      {doc("", "thrusters:\n  - {id: 2, max_us: 1510}\n"), "thrusters[0].max_us", "above neutral_us"},
      {doc("", "thrusters:\n  - {id: 2, revers: true}\n"), "thrusters[0].revers", "unknown key"},
      {doc("", "thrusters: {id: 2}\n"), "thrusters", "expected a list"},
  };
  for (const Case& c : cases) {
    INFO(c.yaml);
    const auv::io::ConfigError e = error_of(c.yaml);
    CHECK(e.file() == "cal.yaml");
    CHECK(e.key() == c.key);
    CHECK_THAT(e.reason(), Contains(c.reason));
  }
  std::string many = "thruster:\n  forward: [";
  for (int i = 1; i <= 33; ++i) many += (i > 1 ? ", [" : "[") + std::to_string(i) + ", " + std::to_string(1525 + i) + "]";
  many += "]\n  reverse: [[-1, 1450]]\n";
  CHECK_THAT(error_of(many).reason(), Contains("at most 32"));
  CHECK_THAT(error_of("thruster:\n  neutral_us: 1500\n  neutral_us: 1400\n").reason(), Contains("duplicate key"));
  CHECK_THROWS_AS(auv::io::load_calibration("/nonexistent/cal.yaml"), auv::io::ConfigError);
}
