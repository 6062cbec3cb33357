// Spec §5 metrics on small hand-computed series.
#include <cmath>
#include <optional>
#include <vector>

#include <catch2/catch.hpp>

#include "auv/core/metrics.hpp"

using namespace auv;

/// The RMS figures as numbers, whether RunMetrics holds them as double or as optional (null when
/// the window is empty): an empty optional reads as NaN, so a comparison with it fails.
inline double value_of(double v) { return v; }
inline double value_of(const std::optional<double>& v) { return v ? *v : std::nan(""); }

namespace {

MetricsSample sample(double t, double pose_err = 0.0, double nu_err = 0.0) {
  MetricsSample s;
  s.t = t;
  s.eta_err(0) = pose_err;
  s.nu_err(0) = nu_err;
  return s;
}

}  // namespace

TEST_CASE("band predicates: pose eps, velocity eps except the yaw rate", "[metrics]") {
  MetricsParams p;
  MetricsSample s;
  CHECK(pose_in_band(s, p));
  s.eta_err(5) = 0.0100001;
  CHECK_FALSE(pose_in_band(s, p));
  s.eta_err(5) = -0.01;
  CHECK(pose_in_band(s, p));
  s.nu_err(5) = 0.19;
  CHECK(velocity_in_band(s, p));
  s.nu_err(5) = -0.21;
  CHECK_FALSE(velocity_in_band(s, p));
  s.nu_err(5) = 0.0;
  s.nu_err(4) = 0.011;
  CHECK_FALSE(velocity_in_band(s, p));
  s.nu_err(4) = 0.0;
  s.eta_err(0) = std::nan("");
  CHECK_FALSE(pose_in_band(s, p));
}

TEST_CASE("settle time, hold_until and RMS windows", "[metrics]") {
  // t = 0..40 s at 1 Hz: out of band before 5 s, in for 5–8 s (too short), out at 9 s,
  // in from 10 s to 30 s, out from 31 s.
  std::vector<MetricsSample> x;
  for (int k = 0; k <= 40; ++k) {
    MetricsSample s;
    s.t = k;
    if (k < 5 || k == 9) {
      s.eta_err(0) = 0.1;
    } else if (k <= 30) {
      s.eta_err(0) = 0.003;
      s.eta_err(3) = 0.004;
    } else {
      s.eta_err(1) = 0.05;
    }
    s.beta_hat = 0.01 * k;
    x.push_back(s);
  }
  const RunMetrics m = compute_metrics(x, std::nullopt);
  REQUIRE(m.settle_time_s);
  CHECK(*m.settle_time_s == 10.0);
  REQUIRE(m.hold_until_s);
  CHECK(*m.hold_until_s == 30.0);
  // RMS from 10 s to the end: 21 samples in band, 10 out.
  CHECK(value_of(m.rms_position_error_m) == Approx(std::sqrt((21 * 0.003 * 0.003 + 10 * 0.05 * 0.05) / 31.0)));
  CHECK(value_of(m.rms_attitude_error_rad) == Approx(std::sqrt(21 * 0.004 * 0.004 / 31.0)));
  CHECK(m.beta_hat_end == Approx(0.4));
  // Healthy run: "after recovery" means after settling.
  REQUIRE(m.max_abs_eta_error_after_recovery);
  CHECK((*m.max_abs_eta_error_after_recovery)[1] == Approx(0.05));
  CHECK((*m.max_abs_eta_error_after_recovery)[0] == Approx(0.003));
  CHECK_FALSE(m.recovery_time_s);

  // A 10 s hold exactly is enough; 9 s is not.
  std::vector<MetricsSample> y;
  for (int k = 0; k <= 12; ++k) y.push_back(sample(k, k == 0 || k == 11 ? 1.0 : 0.0));
  CHECK_FALSE(compute_metrics(y, std::nullopt).settle_time_s);
  y[11].eta_err(0) = 0.0;
  const RunMetrics my = compute_metrics(y, std::nullopt);
  REQUIRE(my.settle_time_s);
  CHECK(*my.settle_time_s == 1.0);
  CHECK(*my.hold_until_s == 12.0);  // never breaks: the run's end
}

TEST_CASE("never settles: nulls and the RMS window from 30 s", "[metrics]") {
  std::vector<MetricsSample> x;
  for (int k = 0; k <= 50; ++k) {
    MetricsSample s;
    s.t = k;
    s.eta_err(2) = k < 30 ? 1.0 : 0.2;
    s.eta_err(5) = k < 30 ? 1.0 : 0.1;
    x.push_back(s);
  }
  const RunMetrics m = compute_metrics(x, std::nullopt);
  CHECK_FALSE(m.settle_time_s);
  CHECK_FALSE(m.hold_until_s);
  CHECK_FALSE(m.max_abs_eta_error_after_recovery);
  CHECK_FALSE(m.max_abs_nu_error_after_recovery);
  CHECK(value_of(m.rms_position_error_m) == Approx(0.2));
  CHECK(value_of(m.rms_attitude_error_rad) == Approx(0.1));
}

TEST_CASE("recovery time: value, zero if never broke, null if never recovers", "[metrics]") {
  const double onset = 20.0;
  auto series = [](int last_bad_pose, int bad_velocity_at, bool bad_end) {
    std::vector<MetricsSample> x;
    for (int k = 0; k <= 60; ++k) {
      MetricsSample s;
      s.t = k;
      if (k >= 20 && k <= last_bad_pose) s.eta_err(0) = 0.05;
      if (k == bad_velocity_at) s.nu_err(0) = 0.02;
      if (k == 3) s.eta_err(4) = 0.5;  // before the onset: ignored by recovery
      if (k >= 30) {
        s.eta_err(2) = k == 45 ? -0.008 : 0.001;
        s.nu_err(5) = k == 50 ? 0.15 : 0.05;  // inside the 0.2 yaw-rate band
        s.nu_err(1) = 0.004;
      }
      if (bad_end && k == 60) s.eta_err(1) = 0.02;
      x.push_back(s);
    }
    return x;
  };
  SECTION("recovers 10 s after the onset (velocity band breaks last at 29 s)") {
    const RunMetrics m = compute_metrics(series(27, 29, false), onset);
    REQUIRE(m.recovery_time_s);
    CHECK(*m.recovery_time_s == 10.0);
    REQUIRE(m.pose_recovery_time_s);
    CHECK(*m.pose_recovery_time_s == 8.0);  // the pose band alone: from 28 s
    REQUIRE(m.max_abs_eta_error_after_recovery);
    REQUIRE(m.max_abs_nu_error_after_recovery);
    const auto& e = *m.max_abs_eta_error_after_recovery;
    const auto& n = *m.max_abs_nu_error_after_recovery;
    CHECK(e[0] == 0.0);
    CHECK(e[2] == Approx(0.008));
    CHECK(e[4] == 0.0);
    CHECK(n[0] == 0.0);
    CHECK(n[1] == Approx(0.004));
    CHECK(n[5] == Approx(0.15));
  }
  SECTION("pose breaks last at 33 s") {
    const RunMetrics m = compute_metrics(series(33, 25, false), onset);
    REQUIRE(m.recovery_time_s);
    CHECK(*m.recovery_time_s == 14.0);
  }
  SECTION("never broke after the onset: 0") {
    const RunMetrics m = compute_metrics(series(0, -1, false), onset);
    REQUIRE(m.recovery_time_s);
    CHECK(*m.recovery_time_s == 0.0);
    REQUIRE(m.max_abs_eta_error_after_recovery);
    CHECK((*m.max_abs_eta_error_after_recovery)[4] == 0.0);  // the pre-onset error is excluded
    CHECK((*m.max_abs_eta_error_after_recovery)[2] == Approx(0.008));
  }
  SECTION("the velocity band broken to the end: no recovery, but the pose recovery stands") {
    const RunMetrics m = compute_metrics(series(27, 60, false), onset);
    CHECK_FALSE(m.recovery_time_s);
    REQUIRE(m.pose_recovery_time_s);
    CHECK(*m.pose_recovery_time_s == 8.0);
  }
  SECTION("never broke after the onset: pose recovery 0 as well") {
    const RunMetrics m = compute_metrics(series(0, -1, false), onset);
    REQUIRE(m.pose_recovery_time_s);
    CHECK(*m.pose_recovery_time_s == 0.0);
  }
  SECTION("out of band at the end: null") {
    const RunMetrics m = compute_metrics(series(27, 29, true), onset);
    CHECK_FALSE(m.recovery_time_s);
    CHECK_FALSE(m.pose_recovery_time_s);
    CHECK_FALSE(m.max_abs_eta_error_after_recovery);
    CHECK_FALSE(m.max_abs_nu_error_after_recovery);
  }
}

TEST_CASE("yaw-rate error only breaks the velocity band above 0.2", "[metrics]") {
  std::vector<MetricsSample> x;
  for (int k = 0; k <= 40; ++k) {
    MetricsSample s;
    s.t = k;
    s.nu_err(5) = k == 25 ? 0.21 : 0.19;
    x.push_back(s);
  }
  const RunMetrics m = compute_metrics(x, 20.0);
  REQUIRE(m.recovery_time_s);
  CHECK(*m.recovery_time_s == 6.0);
}

TEST_CASE("saturation fraction and chatter of the busiest thruster after 10 s", "[metrics]") {
  std::vector<MetricsSample> x;
  for (int k = 0; k <= 30; ++k) {
    MetricsSample s;
    s.t = k;
    s.u_cmd.setConstant(10.0);
    if (k < 10) s.u_cmd(0) = 150.0;          // 10 saturated samples
    if (k >= 25) s.u_cmd(1) = -150.0;        // 6 more
    s.u_cmd(2) = k % 2 == 0 ? 50.0 : -50.0;  // a sign change every second: 20 after 10 s
    s.u_cmd(4) = k < 10 ? (k % 2 == 0 ? 1.0 : -1.0) : 1.0;  // chatter only before 10 s: not counted
    const int r = k % 4;                                    // +, 0, −, 0: zeros do not count
    s.u_cmd(5) = r == 0 ? 5.0 : (r == 2 ? -5.0 : 0.0);
    s.beta_hat = 2.0;
    x.push_back(s);
  }
  const RunMetrics m = compute_metrics(x, std::nullopt);
  CHECK(m.saturation_fraction == Approx(16.0 / (31.0 * 8.0)));
  CHECK(m.chatter_sign_changes_per_s == Approx(20.0 / 20.0));
  CHECK(m.beta_hat_end == 2.0);

  // Without thruster 3's chatter the busiest is thruster 6: 10 changes over 20 s.
  for (auto& s : x) s.u_cmd(2) = 50.0;
  CHECK(compute_metrics(x, std::nullopt).chatter_sign_changes_per_s == Approx(0.5));
  // Left: thruster 2's single change at 25 s (+10 → −150), 1 over 20 s.
  for (auto& s : x) s.u_cmd(5) = 5.0;
  CHECK(compute_metrics(x, std::nullopt).chatter_sign_changes_per_s == Approx(0.05));
  // No sign change at all.
  for (auto& s : x) s.u_cmd(1) = -150.0;
  CHECK(compute_metrics(x, std::nullopt).chatter_sign_changes_per_s == 0.0);
}

TEST_CASE("an empty series gives nulls", "[metrics]") {
  const RunMetrics m = compute_metrics({}, 20.0);
  CHECK_FALSE(m.settle_time_s);
  CHECK_FALSE(m.hold_until_s);
  CHECK_FALSE(m.recovery_time_s);
  CHECK(m.saturation_fraction == 0.0);
}

TEST_CASE("a fault after the last sample has no recovery time, and says why", "[metrics]") {
  // Old code: recovery_time_s = 0 ("never broke") for a fault that never happened in the run.
  std::vector<MetricsSample> x;
  for (int k = 0; k <= 15; ++k) x.push_back(sample(k));
  const RunMetrics m = compute_metrics(x, 20.0);
  CHECK_FALSE(m.recovery_time_s);
  CHECK(m.recovery_note == RecoveryNote::kFaultAfterEnd);
  CHECK_FALSE(m.max_abs_eta_error_after_recovery);
  // A fault at the last sample did happen: it never broke, so 0 and no note.
  const RunMetrics at_end = compute_metrics(x, 15.0);
  REQUIRE(at_end.recovery_time_s);
  CHECK(*at_end.recovery_time_s == 0.0);
  CHECK(at_end.recovery_note == RecoveryNote::kNone);
}

TEST_CASE("the accumulator fed sample by sample gives compute_metrics' figures", "[metrics]") {
  // A series that settles, breaks after a fault and recovers; figures read at every prefix.
  std::vector<MetricsSample> x;
  for (int k = 0; k <= 400; ++k) {
    MetricsSample s = sample(0.1 * k, k < 50 ? 0.05 : 0.001 * std::sin(0.3 * k), 0.002);
    if (k >= 200 && k < 230) s.nu_err(2) = 0.03;
    s.u_cmd(3) = k % 7 < 3 ? 150.0 : -20.0;
    s.beta_hat = 0.01 * k;
    x.push_back(s);
  }
  MetricsAccumulator acc(20.0);
  for (std::size_t n = 0; n < x.size(); ++n) {
    acc.add(x[n]);
    if (n % 97 != 0 && n + 1 != x.size()) continue;
    const RunMetrics a = acc.result();
    const RunMetrics b = compute_metrics(std::vector<MetricsSample>(x.begin(), x.begin() + static_cast<long>(n) + 1), 20.0);
    INFO("after " << n + 1 << " samples");
    CHECK(a.settle_time_s == b.settle_time_s);
    CHECK(a.hold_until_s == b.hold_until_s);
    CHECK(a.recovery_time_s == b.recovery_time_s);
    CHECK(a.rms_position_error_m == b.rms_position_error_m);
    CHECK(a.saturation_fraction == b.saturation_fraction);
  }
  const RunMetrics m = acc.result();
  REQUIRE(m.settle_time_s);
  CHECK(*m.settle_time_s == Approx(5.0));
  REQUIRE(m.recovery_time_s);
  CHECK(*m.recovery_time_s == Approx(3.0));  // the velocity band breaks last at 22.9 s
  CHECK(m.beta_hat_end == Approx(4.0));
}

TEST_CASE("divergence: the first non-finite component of eta or nu, or nu beyond its bound", "[metrics]") {
  Vec6 eta = Vec6::Constant(1.0), nu = Vec6::Zero();
  CHECK_FALSE(check_divergence(1.0, eta, nu));
  eta(5) = 1e6;  // unwrapped yaw and depth grow with a run: no bound on eta
  CHECK_FALSE(check_divergence(1.0, eta, nu));
  nu(3) = -DivergenceBounds{}.max_abs_nu;  // on the bound: still fine
  CHECK_FALSE(check_divergence(1.0, eta, nu));
  nu(3) = -10.5;
  auto d = check_divergence(2.5, eta, nu);
  REQUIRE(d);
  CHECK(d->time_s == 2.5);
  CHECK_FALSE(d->non_finite);
  CHECK(d->in_nu);
  CHECK(d->index == 3);
  CHECK(d->value == -10.5);
  CHECK(d->bound == DivergenceBounds{}.max_abs_nu);
  nu(3) = 0.0;
  eta(2) = std::nan("");
  d = check_divergence(3.0, eta, nu);
  REQUIRE(d);
  CHECK(d->non_finite);
  CHECK_FALSE(d->in_nu);
  CHECK(d->index == 2);
  eta(2) = 0.0;
  nu(1) = -HUGE_VAL;
  d = check_divergence(3.0, eta, nu);
  REQUIRE(d);
  CHECK(d->non_finite);
  CHECK(d->in_nu);
  CHECK(d->index == 1);
}
