// Fault detection and isolation from motion (issue 12, item 1): the null-space dither, the estimator's
// figures on the closed loop with 1e-3 sensor noise, its positive controls (no dither, no damping error, a
// filter that never detects), and the scorer that turns a run into metrics.json's "fdi".
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "../support/allocation_counter.hpp"
#include "auv/core/motion_fdi.hpp"
#include "auv/core/sensor_noise.hpp"
#include "auv/core/simulation.hpp"
#include "auv/io/config.hpp"
#include "auv/io/run_folder.hpp"
#include "../support/wide_prior.hpp"

using namespace auv;

namespace {

constexpr double kNoise = 1e-3;  // issue 12: about 1e-3 in each state unit

/// A shipped scenario with the plant's sensor noise and the estimator on.
ScenarioConfig with_fdi(const std::string& scenario, double duration_s, bool active = false) {
  io::RunConfig rc = io::load_run_config(scenario);
  ScenarioConfig c = rc.scenario;
  c.duration_s = duration_s;
  c.plant.sensor_noise.stddev = kNoise;
  c.fdi.enabled = true;
  c.controller.active_allocation = active;
  return c;
}

struct FdiRun {
  FdiMetrics fdi;
  RunMetrics metrics;
  bool any_alarm = false;
  double lowest_estimate = 1.0;    // the smallest ê_i of any step
  double lowest_at_s = 0.0;        // and when
  double settle_fire_share = 0.0;  // the estimator's, at the end
};

FdiRun run(const ScenarioConfig& c) {
  io::StepSummaryBuilder summary(c);
  FdiRun out;
  Simulation sim(c);
  (void)sim.run([&](const StepRecord& r) {
    REQUIRE(r.fdi);
    out.any_alarm = out.any_alarm || r.fdi->alarm;
    if (r.fdi->effectiveness.minCoeff() < out.lowest_estimate) {
      out.lowest_estimate = r.fdi->effectiveness.minCoeff();
      out.lowest_at_s = r.state.t;
    }
    out.settle_fire_share = r.fdi->settle_fire_share;
    summary.add(r);
  });
  const io::RunSummary s = summary.finish();
  REQUIRE(s.fdi);
  out.fdi = *s.fdi;
  out.metrics = s.metrics;
  return out;
}

/// The uniform-loss mode on a shipped scenario: the felt yaw moment and the walking common factor, both taken from
/// deploy/scenarios/fault2-felt.yaml.
ScenarioConfig with_felt(const std::string& scenario, double duration_s, bool active = false) {
  ScenarioConfig c = with_fdi(scenario, duration_s, active);
  const ScenarioConfig felt = io::load_run_config("fault2-felt").scenario;
  c.fdi.dither = felt.fdi.dither;
  c.fdi.estimator = felt.fdi.estimator;
  return c;
}

/// [lo, hi): a figure's range widened by its rounding.
struct Range {
  double lo, hi;
};

/// fault1 (as configured in c) over noise seeds 1-6: detected in 0.02-0.03 s, and within ±0.05 and ±0.03 of the truth
/// after times inside `loose` and `tight`, with no false alarm.
void check_fault1_seeds(ScenarioConfig c, Range loose, Range tight) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    c.plant.sensor_noise.seed = seed;
    const FdiRun r = run(c);
    INFO("seed " << seed << ": detection " << r.fdi.detection_time_s.value_or(-1) << " s, isolation "
                 << r.fdi.isolation_time_s.value_or(-1) << " s, tight " << r.fdi.isolation_tight_time_s.value_or(-1));
    REQUIRE(r.fdi.detection_time_s);
    CHECK(*r.fdi.detection_time_s >= 0.015);
    CHECK(*r.fdi.detection_time_s < 0.035);
    REQUIRE(r.fdi.isolation_time_s);
    CHECK(*r.fdi.isolation_time_s >= loose.lo);
    CHECK(*r.fdi.isolation_time_s < loose.hi);
    REQUIRE(r.fdi.isolation_tight_time_s);
    CHECK(*r.fdi.isolation_tight_time_s >= tight.lo);
    CHECK(*r.fdi.isolation_tight_time_s < tight.hi);
    CHECK(!r.fdi.false_alarm_s);
  }
}

FaultEvent dead(int thruster, double at) {
  FaultEvent e;
  e.thruster = thruster;
  e.kind = FaultKind::kDead;
  e.start_s = at;
  e.announced = false;
  return e;
}

}  // namespace

TEST_CASE("The null-space dither pushes no healthy vehicle and stays within its amplitude on every thruster") {
  const ScenarioConfig c;
  const Mat68 b = thruster_matrix(c);
  const NullSpaceDither dither(b, DitherParams{10.0, 1.3});
  double peak = 0.0;
  for (double t = 0.0; t < 20.0; t += 0.001) {
    const Vec8 u = dither.at(t);
    CHECK((b * u).norm() < 1e-9);
    peak = std::max(peak, u.cwiseAbs().maxCoeff());
  }
  CHECK(peak <= 10.0 + 1e-12);
  CHECK(peak > 9.0);  // the two tones do reach the bound
  CHECK(NullSpaceDither(b, DitherParams{0.0, 1.3}).at(1.234).isZero());
}

TEST_CASE("The felt yaw moment: B u_d is a pure yaw moment of its peak and every thruster stays within 10 N") {
  const ScenarioConfig c;
  const Mat68 b = thruster_matrix(c);
  const NullSpaceDither dither(b, DitherParams{10.0, 1.3, 0.5});
  double peak = 0.0, yaw_peak = 0.0;
  for (double t = 0.0; t < 40.0; t += 0.001) {
    const Vec8 u = dither.at(t);
    const Vec6 w = b * u;
    CHECK(w.head<5>().norm() < 1e-9);  // no force, no roll or pitch moment
    yaw_peak = std::max(yaw_peak, std::abs(w(5)));
    peak = std::max(peak, u.cwiseAbs().maxCoeff());
  }
  CHECK(yaw_peak <= 0.5 + 1e-12);
  CHECK(yaw_peak > 0.499);
  CHECK(peak <= 10.0 + 1e-12);  // the null-space tones make room for the felt moment's thrust
  CHECK(peak > 9.0);
  CHECK(felt_peak_n(b, 0.5) == Approx(0.246).margin(0.001));
  CHECK(felt_peak_n(b, 1.0) == Approx(0.492).margin(0.001));  // docs/fdi.md
  // The felt thrust is a pure yaw moment: B·felt = [0 0 0 0 0 M].
  CHECK((b * felt_yaw_thrust(b, 0.5) - 0.5 * Vec6::Unit(5)).cwiseAbs().maxCoeff() < 1e-12);
  // Off, the dither is the null-space one exactly.
  const NullSpaceDither plain(b, DitherParams{10.0, 1.3});
  CHECK(felt_peak_n(b, 0.0) == 0.0);
  CHECK(plain.at(1.234) == NullSpaceDither(b, DitherParams{10.0, 1.3, 0.0}).at(1.234));
}

TEST_CASE("The controller adds the dither only when fdi is enabled") {
  ScenarioConfig c;
  CHECK(controller_params(c).dither.amplitude_n == 0.0);
  c.fdi.enabled = true;
  CHECK(controller_params(c).dither.amplitude_n == c.fdi.dither.amplitude_n);
}

TEST_CASE("The scorer: detection from the onset, isolation once every estimate holds the tolerance to the end") {
  FdiScorer s(20.0);
  FdiEstimate e;
  const Vec8 truth = (Vec8() << 0.83, 1, 0.83, 1, 1, 1, 1, 1).finished();
  const Vec8 healthy = Vec8::Ones();
  s.add(19.0, e, healthy);
  e.last_detection_s = 20.05;
  e.effectiveness = Vec8::Ones();
  s.add(21.0, e, truth);  // 0.17 off
  e.effectiveness = truth;
  e.effectiveness(0) = 0.87;  // 0.04 off: within ±0.05, not ±0.03
  s.add(23.0, e, truth);
  e.effectiveness(0) = 0.90;  // breaks again
  s.add(24.0, e, truth);
  e.effectiveness(0) = 0.85;
  s.add(26.0, e, truth);
  e.effectiveness(0) = 0.835;
  s.add(30.0, e, truth);
  const FdiMetrics m = s.finish();
  REQUIRE(m.detection_time_s);
  CHECK(*m.detection_time_s == Approx(0.05));
  REQUIRE(m.isolation_time_s);
  CHECK(*m.isolation_time_s == Approx(6.0));  // from 26 s: the break at 24 s restarted it
  REQUIRE(m.isolation_tight_time_s);
  CHECK(*m.isolation_tight_time_s == Approx(6.0));
  CHECK(!m.false_alarm_s);
  CHECK(m.final_estimate(0) == Approx(0.835));
  REQUIRE(m.max_error_after_onset);
  CHECK(*m.max_error_after_onset == Approx(0.17));  // at 21 s; the sample at 19 s is before the onset

  FdiScorer healthy_run(std::nullopt);
  e.last_detection_s = 40.0;
  healthy_run.add(41.0, e, healthy);
  const FdiMetrics h = healthy_run.finish();
  REQUIRE(h.false_alarm_s);
  CHECK(*h.false_alarm_s == 40.0);
  CHECK(!h.detection_time_s);
  CHECK(!h.isolation_time_s);
  CHECK(!h.max_error_after_onset);
}

TEST_CASE("The motion estimator skips non-finite input and allocates nothing in an update") {
  const ScenarioConfig c;
  MotionFdi fdi(nominal_model(c), thruster_matrix(c), MotionFdiParams{});
  VehicleState x;
  const Vec8 u = Vec8::Constant(10.0);
  fdi.update(x, u, 0.01);
  const std::size_t before = g_allocations.load();
  for (int k = 1; k < 200; ++k) {
    x.t = 0.01 * k;
    fdi.update(x, u, 0.01);
  }
  if (AUV_COUNT_ALLOCATIONS) CHECK(g_allocations.load() == before);
  const Vec8 e = fdi.estimate().effectiveness;
  x.nu(2) = std::numeric_limits<double>::quiet_NaN();
  fdi.update(x, u, 0.01);
  CHECK(fdi.estimate().effectiveness == e);
  CHECK(fdi.estimate().effectiveness.allFinite());
}

TEST_CASE("Sensor noise: σ as configured, reproducible from its seed, the true state when off") {
  VehicleState x;
  x.eta << 1, 2, 3, 0.1, 0.2, 0.3;
  CHECK(SensorNoise(SensorNoiseParams{0.0, 7}).measure(x).eta == x.eta);
  SensorNoise a(SensorNoiseParams{1e-3, 7}), b(SensorNoiseParams{1e-3, 7}), other(SensorNoiseParams{1e-3, 8});
  double sum_sq = 0.0;
  int n = 0;
  bool differs = false;
  for (int k = 0; k < 5000; ++k) {
    const VehicleState ma = a.measure(x), mb = b.measure(x), mo = other.measure(x);
    CHECK(ma.nu == mb.nu);
    differs = differs || mo.nu != ma.nu;
    sum_sq += (ma.eta - x.eta).squaredNorm() + ma.nu.squaredNorm();
    n += 12;
  }
  CHECK(differs);
  CHECK(std::sqrt(sum_sq / n) == Approx(1e-3).epsilon(0.03));
}

TEST_CASE("With sensor noise the controller sees the noisy state and the run folder the true one") {
  ScenarioConfig c = with_fdi("healthy", 2.0);
  c.fdi.enabled = false;
  Simulation sim(c);
  int steps = 0;
  (void)sim.run([&](const StepRecord& r) {
    CHECK(r.state.t == r.truth.t);
    CHECK((r.state.nu - r.truth.nu).cwiseAbs().maxCoeff() > 0.0);
    const io::TimeseriesRow row = io::to_row(r);
    CHECK(row.eta == r.truth.eta);
    CHECK(row.nu == r.truth.nu);
    CHECK(row.eta_err == pose_error(r.truth.eta, r.reference.eta));
    ++steps;
  });
  CHECK(steps == 201);
}

TEST_CASE("Healthy, 300 s with 1e-3 sensor noise: no alarm, and every estimate stays at 1") {
  const FdiRun r = run(with_fdi("healthy", 300.0));
  CHECK(!r.fdi.false_alarm_s);
  CHECK(!r.any_alarm);
  CHECK(r.fdi.final_estimate.isApprox(Vec8::Ones(), 1e-12));
  CHECK(!r.fdi.inconsistent_s);
}

TEST_CASE("fault1 from motion alone: detected within 0.5 s, all eight within ±0.05 in 5 s and ±0.03 in 15 s") {
  const FdiRun r = run(with_fdi("fault1", 60.0));
  INFO("detection " << r.fdi.detection_time_s.value_or(-1) << " s, isolation " << r.fdi.isolation_time_s.value_or(-1)
                    << " s, tight " << r.fdi.isolation_tight_time_s.value_or(-1) << " s, estimate "
                    << r.fdi.final_estimate.transpose());
  REQUIRE(r.fdi.detection_time_s);
  CHECK(*r.fdi.detection_time_s < 0.5);
  REQUIRE(r.fdi.isolation_time_s);
  CHECK(*r.fdi.isolation_time_s <= 5.0);
  REQUIRE(r.fdi.isolation_tight_time_s);
  CHECK(*r.fdi.isolation_tight_time_s <= 15.0);
  CHECK(!r.fdi.false_alarm_s);
  CHECK(!r.fdi.inconsistent_s);  // the consistency guard leaves a model that explains the motion alone
}

TEST_CASE("The README's ranges over noise seeds 1-6: fault1 detected in 0.02-0.03 s, within 0.05 in 0.11-0.94 s and "
          "0.03 in 0.24-3.02 s, and over seeds 1-3 no alarm in 300 s healthy and the active pose band never broken") {
  // Each bound is the README's figure widened by its rounding (half a control period), so a change of tuning that
  // moves any seed outside what the README says fails here. With the wide prior at the onset (onset_variance 0.01,
  // learn_rate 0.003, shipped until 2026-12-24) the same seeds took 2.42-5.63 s and 3.95-8.20 s, and the active pose
  // came back in 4.9-5.5 s.
  check_fault1_seeds(with_fdi("fault1", 60.0), {0.105, 0.945}, {0.235, 3.025});
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    INFO("seed " << seed);
    ScenarioConfig healthy = with_fdi("healthy", 300.0);
    healthy.plant.sensor_noise.seed = seed;
    const FdiRun h = run(healthy);
    CHECK(!h.any_alarm);
    CHECK(h.fdi.final_estimate.isApprox(Vec8::Ones(), 1e-12));
    ScenarioConfig active = with_fdi("fault1", 60.0, /*active=*/true);
    active.plant.sensor_noise.seed = seed;
    const FdiRun a = run(active);
    REQUIRE(a.metrics.pose_recovery_time_s);
    CHECK(*a.metrics.pose_recovery_time_s == 0.0);  // the README's "never leaves the pose band"
  }
}

TEST_CASE("The prior at the onset: (0.045)^2 lands fault1's first jump near the truth where (0.1)^2 overshot to 0 "
          "and it needs the thrusters' dead band told") {
  // docs/fdi.md, "The prior at the onset". The first innovations after a detection still carry the onset's
  // transient. With the wide prior (onset_variance 0.01, learn_rate 0.003) they pull fault1's T1 and T3 (truth 0.83)
  // to the clamp at 0 within 0.2 s, and seed 3 is within 0.05 only after 5.63 s; with the shipped one, 0.73 s.
  // Where the model is not exact the narrow prior is the more exposed: fault1-lag with its lag told but its 5 N dead
  // band not, seeds 3 and 5 find T1 and T3 and then lose them to later false detections, and never get back into the
  // pose band in 150 s (the wide prior: 7.46 and 7.56 s). Told the dead band too: 4.38 and 4.26 s.
  auto wide = [](ScenarioConfig c) {
    test::use_wide_prior(c.fdi.estimator);
    return c;
  };
  ScenarioConfig f1 = with_fdi("fault1", 60.0);
  f1.plant.sensor_noise.seed = 3;
  auto lowest_after_onset = [](const ScenarioConfig& c) {
    ScenarioConfig first = c;
    first.duration_s = 21.0;
    double lowest = 1.0;
    Simulation sim(first);
    (void)sim.run([&](const StepRecord& r) {
      if (r.state.t >= 20.0) lowest = std::min(lowest, r.fdi->effectiveness.minCoeff());
    });
    return lowest;
  };
  const FdiRun shipped = run(f1);
  const FdiRun widened = run(wide(f1));
  REQUIRE(shipped.fdi.isolation_time_s);
  REQUIRE(widened.fdi.isolation_time_s);
  INFO("fault1 seed 3 within 0.05 after " << *shipped.fdi.isolation_time_s << " s shipped, "
                                          << *widened.fdi.isolation_time_s << " s wide");
  CHECK(*shipped.fdi.isolation_time_s >= 0.725);  // the README's 0.73 s and 5.63 s
  CHECK(*shipped.fdi.isolation_time_s < 0.735);
  CHECK(*widened.fdi.isolation_time_s >= 5.625);
  CHECK(*widened.fdi.isolation_time_s < 5.635);
  CHECK(lowest_after_onset(f1) > 0.75);
  CHECK(lowest_after_onset(wide(f1)) < 0.05);
  for (const std::uint64_t seed : {3u, 5u}) {
    ScenarioConfig lag = with_fdi("fault1-lag", 150.0, /*active=*/true);
    lag.plant.sensor_noise.seed = seed;
    lag.thrusters.lag_s = lag.plant.thruster_response.lag_s;
    const FdiRun lag_only = run(lag);
    const FdiRun lag_only_wide = run(wide(lag));
    lag.thrusters.dead_band_n = lag.plant.thruster_response.dead_band_n;
    const FdiRun both = run(lag);
    INFO("fault1-lag, seed " << seed << ", pose back at: lag told "
                             << lag_only.metrics.pose_recovery_time_s.value_or(-1) << " s, the same, wide prior "
                             << lag_only_wide.metrics.pose_recovery_time_s.value_or(-1)
                             << " s, lag and dead band told " << both.metrics.pose_recovery_time_s.value_or(-1)
                             << " s");
    CHECK_FALSE(lag_only.metrics.pose_recovery_time_s);
    REQUIRE(lag_only_wide.metrics.pose_recovery_time_s);
    CHECK(*lag_only_wide.metrics.pose_recovery_time_s < 10.0);
    REQUIRE(both.metrics.pose_recovery_time_s);
    CHECK(*both.metrics.pose_recovery_time_s < 5.0);
  }
}

TEST_CASE("fault1-robust with --active --fdi: 0.3 s of lag compensated and the dead band told keep the pose band") {
  // The README's robust-mode row. Passive, the same scenario is back in the band in 8.5 s; allocating on the motion
  // estimate it never leaves it without noise, and with 1e-3 noise it is back within 1.5 s (measured 0, 0, 1.46 s).
  ScenarioConfig c = with_fdi("fault1-robust", 150.0, /*active=*/true);
  REQUIRE(c.thrusters.dead_band_n == c.plant.thruster_response.dead_band_n);
  c.plant.sensor_noise.stddev = 0.0;
  const FdiRun clean = run(c);
  REQUIRE(clean.metrics.pose_recovery_time_s);
  CHECK(*clean.metrics.pose_recovery_time_s == 0.0);
  REQUIRE(clean.fdi.isolation_time_s);
  CHECK(*clean.fdi.isolation_time_s < 0.5);
  c.plant.sensor_noise.stddev = kNoise;
  // The README's figures, each widened by its rounding: seeds 1 and 2 never leave the band, seed 3 is back at 1.46 s.
  const double lo[] = {0.0, 0.0, 1.455}, hi[] = {0.0, 0.0, 1.465};
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    c.plant.sensor_noise.seed = seed;
    const FdiRun r = run(c);
    INFO("seed " << seed << ": pose back at " << r.metrics.pose_recovery_time_s.value_or(-1) << " s");
    REQUIRE(r.metrics.pose_recovery_time_s);
    CHECK(*r.metrics.pose_recovery_time_s < 1.5);
    CHECK(*r.metrics.pose_recovery_time_s >= lo[seed - 1]);
    CHECK(*r.metrics.pose_recovery_time_s <= hi[seed - 1]);
    CHECK(!r.fdi.false_alarm_s);
    CHECK(!r.fdi.inconsistent_s);
  }
}

TEST_CASE("w and the heave of d together find how heavy the true plant is in water, learnt as the attitude moves") {
  // The true mass is 1.10 × the nominal: the vehicle is 0.1 m̄ g heavy in water (122.6 N) where the nominal model
  // thinks it neutral. At a level attitude only the sum w + d_z is seen; the start-up's pitch and roll tell them
  // apart, and once the attitude settles w keeps its value (it has no walk of its own).
  ScenarioConfig c = with_fdi("healthy", 60.0);
  c.plant.sensor_noise.stddev = 0.0;
  const double heavy_n = (c.plant.scaling.mass - 1.0) * nominal_model(c).mass_kg * nominal_model(c).gravity_mps2;
  REQUIRE(heavy_n == Approx(122.6).epsilon(0.001));
  std::optional<FdiEstimate> at_20, last;
  Simulation sim(c);
  (void)sim.run([&](const StepRecord& r) {
    if (!at_20 && r.state.t >= 20.0) at_20 = r.fdi;
    last = r.fdi;
  });
  REQUIRE(last);
  REQUIRE(at_20);
  INFO("w " << last->weight_error_n << " N, d_z " << last->model_error(2) << " N");
  CHECK(std::abs(last->weight_error_n + last->model_error(2) - heavy_n) < 8.0);
  CHECK(last->weight_error_n > 50.0);  // most of it charged to w, the world-vertical force
  CHECK(std::abs(last->weight_error_n - at_20->weight_error_n) < 0.5);
  c.fdi.estimator.weight_error_sigma_n = 0.0;  // trusting the nominal weight: d carries it all
  Simulation trusting(c);
  (void)trusting.run([&](const StepRecord& r) { last = r.fdi; });
  CHECK(last->weight_error_n == 0.0);
}

TEST_CASE("Positive controls: without the dither, or trusting the nominal damping, fault1 is not isolated") {
  ScenarioConfig no_dither = with_fdi("fault1", 60.0);
  no_dither.fdi.dither.amplitude_n = 0.0;
  const FdiRun a = run(no_dither);
  CHECK(a.fdi.detection_time_s);  // the onset's jump is still seen
  CHECK(!a.fdi.isolation_time_s);

  ScenarioConfig nominal_damping = with_fdi("fault1", 60.0);
  nominal_damping.fdi.estimator.damping_error_sigma = 0.0;  // the true plant's damping is 20 % higher
  const FdiRun b = run(nominal_damping);
  CHECK(!b.fdi.isolation_time_s);
}

TEST_CASE("T1 dead at 20 s: isolated from motion, and --active --fdi keeps the pose band with telemetry unused") {
  ScenarioConfig c = with_fdi("healthy", 60.0);
  c.name = "dead-t1";
  c.faults.clear();
  REQUIRE(c.faults.add(dead(1, 20.0)));
  // Passive: T1 keeps being commanded, so the estimator keeps seeing it.
  const FdiRun p = run(c);
  REQUIRE(p.fdi.detection_time_s);
  CHECK(*p.fdi.detection_time_s < 0.5);
  REQUIRE(p.fdi.isolation_time_s);
  CHECK(*p.fdi.isolation_time_s <= 10.0);
  CHECK(!p.metrics.pose_recovery_time_s);  // the positive control: passive FTC never gets back into the band

  // Active on the motion estimate (issue 12 item 2: recovered within 10 s, peak |η̃| ≤ 0.05). Under 1e-3 noise the
  // controller's jitter breaks the 0.01 rad/s velocity band whatever the allocation, so the pose alone is judged.
  // Once T1 is allocated nothing, its ê stays where the window left it (0.06 here); its dither alone still excites
  // it, which is how its return is seen (the test below).
  c.controller.active_allocation = true;
  const FdiRun a = run(c);
  REQUIRE(a.fdi.detection_time_s);
  REQUIRE(a.metrics.pose_recovery_time_s);
  CHECK(*a.metrics.pose_recovery_time_s == 0.0);  // measured: the pose band is never broken (target: back in 10 s)
  CHECK(a.fdi.final_estimate(0) < 0.1);
  CHECK(!p.fdi.inconsistent_s);
  CHECK(!a.fdi.inconsistent_s);
}

TEST_CASE("T1 and T2 dead from motion alone: the rank guard declares x and yaw within 1 s and keeps depth and "
          "attitude") {
  // dead-pair with --active --fdi under 1e-3 noise (issue 12 item 2 on the motion estimate). Measured (seed 1):
  // declared 0.09 s after the deaths; from 30 s the measured depth error within 5.4 mm, sway within 8.6 mm, roll and
  // pitch within 9.8 mrad (noise included); the dead thrusters get the dither (10 N: it is added, not allocated) and
  // at most 0.62 N more.
  ScenarioConfig c = with_fdi("dead-pair", 60.0, /*active=*/true);
  c.plant.sensor_noise.seed = 1;
  Simulation sim(c);
  std::optional<double> declared;
  double dead_after = 0.0, depth = 0.0, roll_pitch = 0.0, sway = 0.0;
  (void)sim.run([&](const StepRecord& r) {
    if (r.state.t < 20.0) return;
    if (r.control.unreachable_axes != 0 && !declared) declared = r.state.t;
    if (declared && r.state.t > *declared + 1.0)
      dead_after = std::max({dead_after, std::abs(r.control.u(0)), std::abs(r.control.u(1))});
    if (r.state.t >= 30.0) {
      depth = std::max(depth, std::abs(r.control.eta_err(2)));
      sway = std::max(sway, std::abs(r.control.eta_err(1)));
      roll_pitch = std::max(roll_pitch, r.control.eta_err.segment<2>(3).cwiseAbs().maxCoeff());
    }
  });
  INFO("declared at " << declared.value_or(-1.0) << " s; dead thrusters after it at most " << dead_after
                      << " N; from 30 s depth within " << depth << " m, sway within " << sway
                      << " m, roll and pitch within " << roll_pitch);
  REQUIRE(declared);
  CHECK(*declared - 20.0 <= 1.0);
  CHECK(dead_after <= c.fdi.dither.amplitude_n + 1.0);  // little beyond the dither reaches the dead thrusters
  CHECK(depth < 0.01);
  CHECK(sway < 0.015);
  CHECK(roll_pitch < 0.015);
  // The README's figures as it states them, widened by their rounding.
  CHECK(*declared - 20.0 >= 0.085);
  CHECK(*declared - 20.0 < 0.095);
  CHECK(dead_after >= 10.615);
  CHECK(dead_after < 10.625);
  CHECK(depth >= 0.00535);
  CHECK(depth < 0.00545);
  CHECK(sway >= 0.00855);
  CHECK(sway < 0.00865);
  CHECK(roll_pitch >= 0.00975);
  CHECK(roll_pitch < 0.00985);
}

TEST_CASE("fault1 with --active --fdi: back in the pose band within 6 s under 1e-3 sensor noise") {
  const FdiRun r = run(with_fdi("fault1", 60.0, /*active=*/true));
  REQUIRE(r.metrics.pose_recovery_time_s);
  CHECK(*r.metrics.pose_recovery_time_s <= 6.0);
  CHECK(!r.fdi.inconsistent_s);
}

TEST_CASE("With its lag told fault1-lag raises no false alarm: w follows the heavy vehicle's weight as it rings") {
  // The lag told (thrusters.lag_s 0.15), no noise, passive, 30 s. The true plant is about 125 N heavy in water where
  // the nominal model thinks it neutral: a world-vertical force whose body-frame components turn with the pitch and
  // roll that ring for ~15 s behind a 0.15 s lag, faster than d's body-frame walk follows. Measured first detections:
  // 20.03 s (the fault's) with w, and with the curve and dead band or without; trusting the nominal weight
  // (weight_error_sigma_n 0: the 26-state filter before w) 10.39 and 10.29 s, 0.4 s after the detector arms.
  auto first_alarm = [](bool curve, double dead_band_n, double weight_sigma_n) {
    ScenarioConfig c = with_fdi("fault1-lag", 30.0);
    c.plant.sensor_noise.stddev = 0.0;
    if (!curve) c.plant.thruster_response.calibration.reset();
    c.plant.thruster_response.dead_band_n = dead_band_n;
    c.thrusters.lag_s = c.plant.thruster_response.lag_s;
    c.fdi.estimator.weight_error_sigma_n = weight_sigma_n;
    const FdiRun r = run(c);
    REQUIRE(r.fdi.detection_time_s);  // the fault is still found
    CHECK(*r.fdi.detection_time_s < 0.5);
    return r.fdi.false_alarm_s;
  };
  CHECK_FALSE(first_alarm(true, 5.0, 200.0));  // as shipped, the lag told
  CHECK_FALSE(first_alarm(false, 0.0, 200.0));  // the lag alone
  // The positive controls: trusting the nominal weight, the detector fires within a second of arming (at 10 s).
  const auto shipped = first_alarm(true, 5.0, 0.0);
  REQUIRE(shipped);
  CHECK(*shipped < 11.0);
  const auto lag_alone = first_alarm(false, 0.0, 0.0);
  REQUIRE(lag_alone);
  CHECK(*lag_alone < 11.0);
}

TEST_CASE("A lagging thruster must be known to the estimator, and the consistency guard catches it when it is not") {
  ScenarioConfig c = with_fdi("fault1-lag", 150.0, /*active=*/true);
  c.plant.sensor_noise.stddev = 0.0;
  c.plant.thruster_response.lag_s = 0.2;
  c.thrusters.lag_s = 0.2;  // the calibrated lag the estimator is told
  const FdiRun known = run(c);
  REQUIRE(known.metrics.rms_position_error_m);
  CHECK(*known.metrics.rms_position_error_m < 0.01);
  CHECK(known.fdi.final_estimate.minCoeff() > 0.7);
  CHECK(!known.fdi.inconsistent_s);
  CHECK(known.settle_fire_share < 0.25);  // measured 0.09: the start-up guard lets it through
  // Told nothing, the estimator takes the thrust as immediate and cannot explain even the healthy vehicle: unarmed,
  // over the settling's last quarter, its detector would have fired on most steps (measured 0.74). The start-up guard
  // refuses the estimate as the detector arms, at 10 s, and the allocation is B⁺ from then on: the vehicle holds.
  c.thrusters.lag_s = 0.0;
  const FdiRun unknown = run(c);
  REQUIRE(unknown.fdi.inconsistent_s);
  CHECK(*unknown.fdi.inconsistent_s == Approx(10.0).margin(1e-6));
  CHECK(unknown.settle_fire_share > 0.5);
  REQUIRE(unknown.metrics.rms_position_error_m);
  CHECK(*unknown.metrics.rms_position_error_m < 0.01);
  // The positive control, and the hazard the guards stop. At 0.3 s unknown, unguarded, the active allocation acts on
  // an ê collapsed towards 0 and loses the vehicle (measured: 1.51 m RMS, min ê 0.005). Refused at 10 s, the run is
  // the passive one with the same dither, which the lag alone already takes 0.45 m off the path.
  c.plant.thruster_response.lag_s = 0.3;
  const FdiRun slower = run(c);
  REQUIRE(slower.fdi.inconsistent_s);
  CHECK(*slower.fdi.inconsistent_s == Approx(10.0).margin(1e-6));
  REQUIRE(slower.metrics.rms_position_error_m);
  ScenarioConfig passive = c;
  passive.controller.active_allocation = false;
  const FdiRun fallback = run(passive);
  REQUIRE(fallback.metrics.rms_position_error_m);
  CHECK(*slower.metrics.rms_position_error_m == *fallback.metrics.rms_position_error_m);
  CHECK(*slower.metrics.rms_position_error_m >= 0.445);  // the README's 0.45 m
  CHECK(*slower.metrics.rms_position_error_m < 0.455);
  c.fdi.estimator.inconsistent_fire_share = 1.0;
  c.fdi.estimator.settle_fire_share = 1.0;
  const FdiRun unguarded = run(c);
  CHECK(!unguarded.fdi.inconsistent_s);
  REQUIRE(unguarded.metrics.rms_position_error_m);
  CHECK(*unguarded.metrics.rms_position_error_m > 1.0);
  CHECK(*unguarded.metrics.rms_position_error_m > 2.0 * *slower.metrics.rms_position_error_m);
  CHECK(unguarded.fdi.final_estimate.minCoeff() < 0.05);
  // The armed guard alone (the start-up one off) still catches it, 3.5 s after arming (measured 13.53 s).
  c.fdi.estimator.inconsistent_fire_share = 0.5;
  const FdiRun late = run(c);
  REQUIRE(late.fdi.inconsistent_s);
  CHECK(*late.fdi.inconsistent_s > 11.0);
  CHECK(*late.fdi.inconsistent_s < 20.0);
}

TEST_CASE("fault2's uniform loss: tracked within 0.08 with the felt yaw moment (docs/fdi.md: 0.025-0.028) and not "
          "at all without it") {
  // The target: the ramp tracked within ±0.08. Each bound is docs/fdi.md's figure widened by its rounding.
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    for (const bool active : {false, true}) {
      INFO("seed " << seed << (active ? ", --active" : ""));
      ScenarioConfig c = with_felt("fault2", 150.0, active);
      c.plant.sensor_noise.seed = seed;
      const FdiRun r = run(c);
      INFO("max error " << r.fdi.max_error_after_onset.value_or(-1) << ", final " << r.fdi.final_estimate.transpose());
      REQUIRE(r.fdi.max_error_after_onset);
      CHECK(*r.fdi.max_error_after_onset <= 0.08);
      CHECK(*r.fdi.max_error_after_onset >= 0.0245);
      CHECK(*r.fdi.max_error_after_onset < 0.0285);
      CHECK((r.fdi.final_estimate.array() - (1.0 - 130.0 / 600.0)).abs().maxCoeff() < 0.03);  // truth 0.783 at 150 s
      CHECK(!r.fdi.false_alarm_s);
      CHECK(!r.fdi.inconsistent_s);
    }
  }
  // The positive control: without the felt moment (the shipped --fdi) nothing sees the loss: ê stays at 1.
  const FdiRun plain = run(with_fdi("fault2", 150.0));
  REQUIRE(plain.fdi.max_error_after_onset);
  CHECK(*plain.fdi.max_error_after_onset > 0.2);
  CHECK(plain.fdi.final_estimate.isApprox(Vec8::Ones(), 1e-12));
}

TEST_CASE("The felt mode keeps fault1's targets over seeds 1-6 and raises no alarm in 300 s healthy over seeds 1-3") {
  // docs/fdi.md's figures: detection 0.02-0.03 s, ±0.05 in 0.11-0.97 s, ±0.03 in 0.98-3.12 s; in the healthy run ê
  // never below 0.978 and 0.999 at the end.
  check_fault1_seeds(with_felt("fault1", 60.0), {0.105, 0.975}, {0.975, 3.125});
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    INFO("seed " << seed);
    ScenarioConfig healthy = with_felt("healthy", 300.0);
    healthy.plant.sensor_noise.seed = seed;
    const FdiRun h = run(healthy);
    CHECK(!h.any_alarm);
    CHECK(!h.fdi.false_alarm_s);
    INFO("lowest " << h.lowest_estimate << " at " << h.lowest_at_s << " s");
    CHECK(h.lowest_estimate >= 0.9775);  // the README's "lowest ê 0.978"
    CHECK(h.lowest_estimate < 0.9805);
    CHECK(h.fdi.final_estimate.minCoeff() >= 0.9985);
    if (seed == 1) {
      // What the vehicle feels: the README's "about 5 % of attitude RMS" (1.44 against 1.38 mrad, passive).
      ScenarioConfig plain = with_fdi("healthy", 300.0);
      plain.plant.sensor_noise.seed = seed;
      const FdiRun p = run(plain);
      REQUIRE(h.metrics.rms_attitude_error_rad);
      REQUIRE(p.metrics.rms_attitude_error_rad);
      const double ratio = *h.metrics.rms_attitude_error_rad / *p.metrics.rms_attitude_error_rad;
      INFO("attitude RMS " << *h.metrics.rms_attitude_error_rad << " against " << *p.metrics.rms_attitude_error_rad);
      CHECK(ratio > 1.035);
      CHECK(ratio < 1.055);
      CHECK(*h.metrics.rms_attitude_error_rad >= 1.435e-3);
      CHECK(*h.metrics.rms_attitude_error_rad < 1.445e-3);  // the README's 1.44 against 1.38 mrad
      CHECK(*p.metrics.rms_attitude_error_rad >= 1.375e-3);
      CHECK(*p.metrics.rms_attitude_error_rad < 1.385e-3);
    }
  }
}

TEST_CASE("Positive control of the felt mode: without the felt moment the common factor drifts in a healthy run") {
  // Why the configuration refuses common_rate without felt_yaw_moment_nm: along the steady helix the common factor
  // is unobservable, and its walk alone moves it (measured: 0.938 after 300 s, the alarm raised).
  ScenarioConfig no_felt = with_felt("healthy", 300.0);
  no_felt.fdi.dither.felt_yaw_moment_nm = 0.0;
  const FdiRun a = run(no_felt);
  INFO("without the felt moment: final " << a.fdi.final_estimate.transpose());
  CHECK(a.fdi.final_estimate.maxCoeff() < 0.95);
  CHECK(a.any_alarm);
  // The felt mode's healthy run, for comparison: its lowest estimate stays above 0.975 (the test above).
  const FdiRun b = run(with_felt("healthy", 300.0));
  CHECK(b.lowest_estimate > a.fdi.final_estimate.maxCoeff() + 0.03);
}

TEST_CASE("freeze_damping: θ keeps its value from the arming on, and moves without it") {
  // Its own key, apart from the common factor's walk: θ alone may be frozen, or c walked with θ free.
  auto theta_after_arming = [](bool freeze) {
    ScenarioConfig c = with_fdi("fault1", 30.0);
    c.fdi.estimator.freeze_damping = freeze;
    std::optional<Vec6> at_arming;
    Vec6 last = Vec6::Zero();
    Simulation sim(c);
    (void)sim.run([&](const StepRecord& r) {
      REQUIRE(r.fdi);
      if (r.state.t < c.fdi.estimator.settle_s + 0.5) return;  // the arming step itself may still update θ
      if (!at_arming) at_arming = r.fdi->damping_error;
      last = r.fdi->damping_error;
    });
    REQUIRE(at_arming);
    return (last - *at_arming).cwiseAbs().maxCoeff();
  };
  CHECK(theta_after_arming(true) == 0.0);
  CHECK(theta_after_arming(false) > 1e-4);  // fault1 at 20 s: the learning window moves θ with ê
}

TEST_CASE("A dead T1 that comes back is seen again from the motion: within 0.05 of the truth under a second after") {
  // Why a thruster declared dead keeps its dither (10 N, added, not allocated) under --active --fdi: once the
  // allocation gives it nothing, the dither is what still excites it, so its return makes a residual, the detector
  // fires and a new window learns it back. Measured over seeds 1-3 (T1 dead from 20 to 50 s, 1e-3 noise): all eight
  // within ±0.05 of the truth 0.68, 0.46 and 0.42 s after the return, no false alarm, no inconsistency.
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    ScenarioConfig c = with_fdi("healthy", 90.0, /*active=*/true);
    c.controller.seed = seed;
    c.plant.sensor_noise.seed = seed;
    c.faults.clear();
    FaultEvent e = dead(1, 20.0);
    e.duration_s = 30.0;
    REQUIRE(c.faults.add(e));
    const FdiRun r = run(c);
    INFO("seed " << seed << ": final " << r.fdi.final_estimate.transpose());
    REQUIRE(r.fdi.isolation_time_s);
    // isolation_time_s runs from the onset (20 s) until all eight are within ±0.05 for good: after the return at 50 s.
    CHECK(*r.fdi.isolation_time_s > 30.0);
    CHECK(*r.fdi.isolation_time_s < 30.0 + 1.0);
    CHECK(!r.fdi.false_alarm_s);
    CHECK(!r.fdi.inconsistent_s);
    CHECK(r.fdi.final_estimate.minCoeff() > 0.95);
  }
}

TEST_CASE("The felt mode with θ free: c walks without freeze_damping and the figures stay near the frozen ones") {
  // docs/fdi.md's figures, seeds 1-3, 1e-3 noise: a healthy 300 s run raises no alarm with θ free, its lowest ê
  // 0.975-0.977 (frozen 0.978-0.980) and its final ê at least 0.993 (0.999); fault2's ramp tracked within
  // 0.026-0.028 either way. Freezing θ is what keeps c from trading against it: the frozen run's lowest ê is above the
  // free one's in every seed.
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    INFO("seed " << seed);
    auto healthy = [&](bool freeze) {
      ScenarioConfig h = with_felt("healthy", 300.0);
      h.fdi.estimator.freeze_damping = freeze;
      h.plant.sensor_noise.seed = seed;
      return run(h);
    };
    const FdiRun free = healthy(false);
    const FdiRun frozen = healthy(true);
    INFO("lowest " << free.lowest_estimate << " (frozen " << frozen.lowest_estimate << "), final "
                   << free.fdi.final_estimate.transpose());
    CHECK(!free.any_alarm);
    CHECK(!free.fdi.false_alarm_s);
    CHECK(free.lowest_estimate >= 0.9745);
    CHECK(free.lowest_estimate < 0.9775);
    CHECK(free.fdi.final_estimate.minCoeff() >= 0.9925);
    CHECK(frozen.lowest_estimate > free.lowest_estimate);
    ScenarioConfig f = with_felt("fault2", 150.0);
    f.fdi.estimator.freeze_damping = false;
    f.plant.sensor_noise.seed = seed;
    const FdiRun ramp = run(f);
    REQUIRE(ramp.fdi.max_error_after_onset);
    INFO("fault2 max error " << *ramp.fdi.max_error_after_onset);
    CHECK(*ramp.fdi.max_error_after_onset >= 0.0255);
    CHECK(*ramp.fdi.max_error_after_onset < 0.0285);
    CHECK(!ramp.fdi.false_alarm_s);
    CHECK(!ramp.fdi.inconsistent_s);
  }
}
