// The lead-lag against the thrusters' lag (issue 12 item 4): what it does on its own, and cascaded with the lag it
// compensates, at the stack's rates (commands at 100 Hz held over a 1 kHz first-order lag).
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "auv/core/lag_compensator.hpp"

using namespace auv;

namespace {

constexpr double kDt = 0.01;     // control period (s)
constexpr double kH = 0.001;     // plant step (s)
constexpr double kUmax = 150.0;  // N

/// Time (s) for the delivered thrust of thruster 0 to reach 63 % of a 20 N step, with the command through c (or
/// as allocated when c is null) and a first-order lag of lag_s at 1 kHz.
double rise_time(LagCompensator* c, double lag_s) {
  const Vec8 step = Vec8::Constant(20.0);
  Vec8 delivered = Vec8::Zero();
  if (c) (void)c->apply(Vec8::Zero(), kDt, kUmax);
  for (int k = 0; k < 500; ++k) {
    const Vec8 cmd = (c ? c->apply(step, kDt, kUmax) : step).cwiseMax(-kUmax).cwiseMin(kUmax);
    for (int j = 0; j < 10; ++j) {
      delivered += (1.0 - std::exp(-kH / lag_s)) * (cmd - delivered);
      if (delivered(0) >= 0.632 * 20.0) return k * kDt + (j + 1) * kH;
    }
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace

TEST_CASE("LagCompensator: identity without a lag, unity gain at rest, no kick on the first command") {
  const Vec8 u = Vec8::LinSpaced(-40.0, 40.0);
  LagCompensator none(0.0, 0.2);
  CHECK(none.apply(u, kDt, kUmax) == u);
  LagCompensator c(0.3, 0.2);
  CHECK(c.apply(u, kDt, kUmax).isApprox(u));  // as if commanded for ever
  for (int k = 0; k < 50; ++k) CHECK(c.apply(u, kDt, kUmax).isApprox(u, 1e-12));
}

TEST_CASE("LagCompensator: a step is led by 1/alpha at once, then settles to the step") {
  LagCompensator c(0.3, 0.2);
  (void)c.apply(Vec8::Zero(), kDt, kUmax);
  const Vec8 first = c.apply(Vec8::Constant(10.0), kDt, kUmax);
  // Tustin's (2τ + dt)/(2ατ + dt): 0.61 / 0.13 ≈ 4.7, the 1/α = 5 of the continuous lead less the half period.
  CHECK(first(0) == Approx(10.0 * (0.6 + kDt) / (0.12 + kDt)));
  Vec8 y = first;
  for (int k = 0; k < 200; ++k) y = c.apply(Vec8::Constant(10.0), kDt, kUmax);
  CHECK(y(0) == Approx(10.0).margin(1e-6));
}

TEST_CASE("LagCompensator: cascaded with the lag it compensates, the thrust rises about 1/alpha times faster") {
  const double plain = rise_time(nullptr, 0.3);
  LagCompensator c(0.3, 0.2);
  const double led = rise_time(&c, 0.3);
  INFO("63 % rise: " << plain << " s as allocated, " << led << " s compensated");
  CHECK(plain == Approx(0.3).margin(0.01));
  CHECK(led < 0.1);  // ατ = 0.06 s, plus the command's hold
}

TEST_CASE("LagCompensator: a clipped command does not wind it up, a non-finite one never enters it") {
  LagCompensator c(0.3, 0.2);
  (void)c.apply(Vec8::Zero(), kDt, kUmax);
  const Vec8 big = Vec8::Constant(140.0);
  const Vec8 first = c.apply(big, kDt, kUmax);
  CHECK(first(0) > kUmax);  // asked for more than a thruster gives: clipped by the controller
  // Its state holds the clipped command, so it comes back to the request from above without dipping below it.
  double low = std::numeric_limits<double>::infinity();
  Vec8 y = first;
  for (int k = 0; k < 300; ++k) {
    y = c.apply(big, kDt, kUmax);
    low = std::min(low, y(0));
  }
  CHECK(low >= 140.0 - 1e-9);
  CHECK(y(0) == Approx(140.0).margin(1e-6));

  Vec8 nan = big;
  nan(3) = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(c.apply(nan, kDt, kUmax).allFinite());  // passed through: the controller refuses it
  CHECK(c.apply(big, kDt, kUmax).allFinite());        // and the state was not poisoned
}
