// Closed-loop scenario tests (label: scenario): the paper's acceptance figures for the `apism`
// mode [project: with the reaching term τ5], `apism-paper` reported (never asserted to pass),
// determinism. Uses the shipped deploy/scenarios through auv_io's loader.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>

#include <cmath>
#include <optional>
#include <cstring>
#include <iostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "auv/core/simulation.hpp"
#include "auv/io/config.hpp"
#include "auv/io/run_folder.hpp"

using namespace auv;

/// The RMS figures as numbers, whether RunMetrics holds them as double or as optional (null when
/// the window is empty): an empty optional reads as NaN, so a comparison with it fails.
inline double value_of(double v) { return v; }
inline double value_of(const std::optional<double>& v) { return v ? *v : std::nan(""); }

namespace {

std::vector<io::TimeseriesRow> run_rows(const ScenarioConfig& c) {
  std::vector<io::TimeseriesRow> rows;
  rows.reserve(static_cast<std::size_t>(c.duration_s * c.controller_rate_hz) + 2);
  Simulation sim(c);
  sim.run([&](const StepRecord& r) { rows.push_back(io::to_row(r)); });
  return rows;
}

std::string opt(const std::optional<double>& v) {
  std::ostringstream o;
  if (v) o << *v;
  else o << "null";
  return o.str();
}

std::string describe(const io::RunSummary& s) {
  const RunMetrics& m = s.metrics;
  std::ostringstream o;
  o << s.scenario << " / " << s.controller << " (" << s.allocation << "), " << s.duration_s << " s: settle "
    << opt(m.settle_time_s) << ", hold until " << opt(m.hold_until_s) << ", recovery " << opt(m.recovery_time_s)
    << ", rms pos " << value_of(m.rms_position_error_m) << " m, rms att " << value_of(m.rms_attitude_error_rad) << " rad, saturation "
    << m.saturation_fraction << ", chatter " << m.chatter_sign_changes_per_s << "/s, beta_hat " << m.beta_hat_end;
  if (m.max_abs_eta_error_after_recovery) {
    o << "\n  max|eta~| after recovery:";
    for (double v : *m.max_abs_eta_error_after_recovery) o << ' ' << v;
  }
  if (m.max_abs_nu_error_after_recovery) {
    o << "\n  max|nu~|  after recovery:";
    for (double v : *m.max_abs_nu_error_after_recovery) o << ' ' << v;
  }
  o << "\n  physical limit: B+ " << opt(s.limit_pseudo_inverse_s) << " s, minmax " << opt(s.limit_minmax_s) << " s";
  return o.str();
}

bool all_finite(const std::vector<io::TimeseriesRow>& rows) {
  for (const auto& r : rows)
    if (!std::isfinite(r.t) || !r.eta.allFinite() || !r.nu.allFinite() || !r.eta_err.allFinite() ||
        !r.nu_err.allFinite() || !r.cmd.allFinite() || !r.applied.allFinite() || !std::isfinite(r.beta_hat))
      return false;
  return true;
}

}  // namespace

TEST_CASE("apism passes the paper's fault1 figure", "[scenario]") {
  io::RunConfig rc = io::load_run_config("fault1");
  REQUIRE(rc.scenario.controller.mode == ControllerMode::kApism);
  const auto rows = run_rows(rc.scenario);
  REQUIRE(rows.size() == 15001);
  CHECK(rows.back().t == Approx(150.0));
  REQUIRE(all_finite(rows));
  const io::RunSummary s = io::summarize_run(rows, rc.scenario);
  INFO(describe(s));
  std::cout << "[project mode apism, with the reaching term] " << describe(s) << "\n";
  REQUIRE(s.fault_onset_s);
  CHECK(*s.fault_onset_s == 20.0);
  REQUIRE(s.metrics.recovery_time_s);
  CHECK(*s.metrics.recovery_time_s <= 15.0);
  REQUIRE(s.metrics.max_abs_eta_error_after_recovery);
  REQUIRE(s.metrics.max_abs_nu_error_after_recovery);
  for (int i = 0; i < 6; ++i) {
    INFO("dof " << i);
    CHECK((*s.metrics.max_abs_eta_error_after_recovery)[static_cast<std::size_t>(i)] <= 0.01);
    CHECK((*s.metrics.max_abs_nu_error_after_recovery)[static_cast<std::size_t>(i)] <= (i == 5 ? 0.2 : 0.01));
  }
  // The fault really is in force after 20 s.
  CHECK(rows.back().effectiveness(0) == Approx(0.83));
  CHECK(rows.back().effectiveness(2) == Approx(0.83));
  CHECK(rows.back().effectiveness(1) == 1.0);
}

TEST_CASE("apism holds the pose band under fault2 far past the paper's 95 s", "[scenario]") {
  io::RunConfig rc = io::load_run_config("fault2");
  rc.scenario.duration_s = 300.0;
  io::validate(rc, "fault2 (300 s)");
  const auto rows = run_rows(rc.scenario);
  REQUIRE(all_finite(rows));
  const io::RunSummary s = io::summarize_run(rows, rc.scenario);
  INFO(describe(s));
  std::cout << "[project mode apism, with the reaching term] " << describe(s) << "\n";
  REQUIRE(s.metrics.settle_time_s);
  REQUIRE(s.metrics.hold_until_s);
  CHECK(*s.metrics.hold_until_s >= 290.0);
  // The ramp is in force: a row's E is the one of the last plant step of its hold (t + 9 ms).
  CHECK(rows.back().effectiveness(4) == Approx(1.0 - (300.009 - 20.0) / 600.0).epsilon(1e-9));
  CHECK(rows.back().effectiveness.minCoeff() == rows.back().effectiveness.maxCoeff());
}

TEST_CASE("apism-paper runs fault1 and fault2 to the end (figures reported, not asserted)", "[scenario]") {
  for (const char* name : {"fault1", "fault2"}) {
    io::RunConfig rc = io::load_run_config(name);
    rc.scenario.controller.mode = ControllerMode::kApismPaper;
    rc.scenario.duration_s = 150.0;
    const auto rows = run_rows(rc.scenario);
    REQUIRE(rows.size() == 15001);
    CHECK(rows.back().t == Approx(150.0));
    CHECK(all_finite(rows));
    const io::RunSummary s = io::summarize_run(rows, rc.scenario);
    CHECK(s.controller == "apism-paper");
    CHECK(std::isfinite(value_of(s.metrics.rms_position_error_m)));
    CHECK(std::isfinite(value_of(s.metrics.rms_attitude_error_rad)));
    WARN("[paper-faithful mode apism-paper] " << describe(s));
  }
}

TEST_CASE("the baselines track the healthy helix and fly fault1 to the end (fault figures reported)",
          "[scenario][baseline]") {
  // Healthy RMS position error, measured: pid 5.5 mm, smc 21.6 mm, apism-no-rbf 157 mm (the trim error the
  // network learns is left to β̂ alone) against apism's 3.1 mm. The bounds are about twice the measured.
  const std::vector<std::pair<ControllerMode, double>> laws{
      {ControllerMode::kPid, 0.01}, {ControllerMode::kSmc, 0.05}, {ControllerMode::kApismNoRbf, 0.3}};
  for (const auto& [mode, bound] : laws) {
    for (const char* name : {"healthy", "fault1"}) {
      io::RunConfig rc = io::load_run_config(name);
      rc.scenario.controller.mode = mode;
      rc.scenario.duration_s = 150.0;
      const auto rows = run_rows(rc.scenario);
      REQUIRE(rows.size() == 15001);
      CHECK(all_finite(rows));
      const io::RunSummary s = io::summarize_run(rows, rc.scenario);
      CHECK(s.controller == to_string(mode));
      INFO(name << " " << describe(s));
      if (std::string(name) == "healthy") CHECK(value_of(s.metrics.rms_position_error_m) < bound);
      else WARN("[baseline " << s.controller << "] " << describe(s));
    }
  }
}

TEST_CASE("fault2 beyond the physical limit: the prioritized allocation keeps the depth longest", "[scenario][saturation]") {
  // Past 428 s no allocation can give what the helix needs (spec §4). Measured on fault2 to 600 s, the first time
  // |z̃| > 0.1 m after the initial transient: pseudo_inverse 447.2 s, minmax 450.1 s, scaled 444.6 s, prioritized
  // (depth first) 508.3 s; the pose band itself is held to 387.7 / 434.1 / 432.5 / 433.7 s.
  auto depth_lost_at = [](AllocationStrategy a) {
    io::RunConfig rc = io::load_run_config("fault2");
    rc.scenario.duration_s = 600.0;
    rc.scenario.allocation = a;
    for (const io::TimeseriesRow& r : run_rows(rc.scenario))
      if (r.t > 30.0 && std::abs(r.eta_err(2)) > 0.1) return r.t;
    return 600.0;
  };
  const double pinv = depth_lost_at(AllocationStrategy::kPseudoInverse);
  const double minmax = depth_lost_at(AllocationStrategy::kMinMax);
  const double prioritized = depth_lost_at(AllocationStrategy::kPrioritized);
  INFO("depth lost at: pseudo_inverse " << pinv << " s, minmax " << minmax << " s, prioritized " << prioritized << " s");
  CHECK(prioritized > minmax + 30.0);
  CHECK(prioritized > pinv + 30.0);
}

TEST_CASE("fault2 beyond the physical limit with active FTC: giving lost axes up keeps the path longer and the "
          "pose band about as long", "[scenario][authority]") {
  // Measured to 600 s with --active, give_up_lost_axes off → on. Pose band lost: B⁺ 434.5 → 426.2 s, min-max 434.5,
  // scaled 432.2, prioritized 433.9 s either way. x–y error past 1 m: B⁺ 525.0 → 576.9 s, min-max 525.2 → 576.9 s,
  // scaled 495.5 → 526.9 s, prioritized 507.3 → 510.7 s.
  struct Lost {
    double band = 600.0, path = 600.0;
  };
  auto run = [](AllocationStrategy a, bool give_up) {
    io::RunConfig rc = io::load_run_config("fault2");
    rc.scenario.duration_s = 600.0;
    rc.scenario.allocation = a;
    rc.scenario.controller.active_allocation = true;
    rc.scenario.controller.give_up_lost_axes = give_up;
    Lost lost;
    for (const io::TimeseriesRow& r : run_rows(rc.scenario)) {
      if (r.t < 30.0) continue;
      if (lost.band == 600.0 && r.eta_err.cwiseAbs().maxCoeff() > 0.01) lost.band = r.t;
      if (lost.path == 600.0 && r.eta_err.head<2>().norm() > 1.0) lost.path = r.t;
    }
    return lost;
  };
  for (const AllocationStrategy a : {AllocationStrategy::kPseudoInverse, AllocationStrategy::kMinMax,
                                     AllocationStrategy::kScaled, AllocationStrategy::kPrioritized}) {
    const Lost off = run(a, false), on = run(a, true);
    INFO(to_string(a) << ": band lost at " << off.band << " → " << on.band << " s, x–y past 1 m at " << off.path
                      << " → " << on.path << " s");
    CHECK(on.band >= off.band - 10.0);
    CHECK(on.path >= off.path);
    if (a == AllocationStrategy::kPseudoInverse || a == AllocationStrategy::kMinMax) CHECK(on.path >= off.path + 30.0);
  }
}

TEST_CASE("rank guard: T1 and T2 dead, the active controller declares x and yaw unreachable within 1 s and stops "
          "commanding the dead", "[scenario][rank]") {
  // Measured on dead-pair (60 s): declared 0.62 s after the deaths; after it, T1 and T2 get at most 1.27 N
  // (passive: 150 N for the rest of the run) and 0.13 % of all commands saturate (passive: 25 %); from 30 s roll and
  // pitch stay at RMS 4.5 and 0.7 mrad (passive 162 and 149 mrad: the yaw error leaks into them through J⁻¹), depth
  // within 2.2 mm (3.2 mm without depth_first, heave taking up what the pitched vehicle's lost surge adds to ż),
  // sway within 6.2 mm and x within 12.9 cm (14 cm and 8.4 m while the law dropped the velocity errors of the axes
  // given up).
  auto run = [](bool active) {
    io::RunConfig rc = io::load_run_config("dead-pair");
    rc.scenario.controller.active_allocation = active;
    Simulation sim(rc.scenario);
    std::optional<double> declared;
    double dead_max = 0.0, dead_max_after = 0.0, roll_pitch_sq = 0.0, depth_max = 0.0, sway_max = 0.0, x_max = 0.0;
    std::size_t saturated = 0, commands = 0, late = 0;
    (void)sim.run([&](const StepRecord& r) {
      if (r.state.t < 20.0) return;
      if (r.control.unreachable_axes != 0 && !declared) declared = r.state.t;
      const double dead = std::max(std::abs(r.control.u(0)), std::abs(r.control.u(1)));
      dead_max = std::max(dead_max, dead);
      if (declared && r.state.t > *declared) dead_max_after = std::max(dead_max_after, dead);
      for (int i = 0; i < kThrusters; ++i) saturated += r.control.clipped[static_cast<std::size_t>(i)] ? 1 : 0;
      commands += kThrusters;
      if (r.state.t >= 30.0) {
        roll_pitch_sq += r.control.eta_err.segment<2>(3).squaredNorm();
        depth_max = std::max(depth_max, std::abs(r.control.eta_err(2)));
        sway_max = std::max(sway_max, std::abs(r.control.eta_err(1)));
        x_max = std::max(x_max, std::abs(r.control.eta_err(0)));
        ++late;
      }
    });
    struct Out {
      std::optional<double> declared;
      double dead_max, dead_max_after, saturated_share, roll_pitch_rms, depth_max, sway_max, x_max;
    };
    return Out{declared,
               dead_max,
               dead_max_after,
               static_cast<double>(saturated) / static_cast<double>(commands),
               std::sqrt(roll_pitch_sq / static_cast<double>(late)),
               depth_max,
               sway_max,
               x_max};
  };
  const auto passive = run(false);
  const auto active = run(true);
  INFO("active: declared at " << (active.declared ? *active.declared : -1.0) << " s, dead thrusters' command max "
                              << active.dead_max_after << " N after it, saturated share " << active.saturated_share
                              << ", roll-pitch RMS " << active.roll_pitch_rms << " rad, depth max " << active.depth_max
                              << " m, sway max " << active.sway_max << " m, x max " << active.x_max
                              << " m; passive: dead max "
                              << passive.dead_max << " N, saturated share " << passive.saturated_share
                              << ", roll-pitch RMS " << passive.roll_pitch_rms << " rad");
  CHECK_FALSE(passive.declared);  // passive FTC does not know: it keeps commanding the dead thrusters
  CHECK(passive.dead_max >= 149.0);
  REQUIRE(active.declared);
  CHECK(*active.declared - 20.0 <= 1.0);
  CHECK(*active.declared - 20.0 >= kShortDeclareS);  // beyond for 0.5 s on end first: no step alone declares
  CHECK(active.dead_max_after < 10.0);
  CHECK(active.saturated_share < passive.saturated_share / 4.0);
  // The README's figures as it states them, each widened by its rounding: declared 0.62 s after the deaths, at most
  // 1.27 N to the dead after it, 0.13 % of the commands saturated against 25 %.
  CHECK(*active.declared - 20.0 >= 0.615);
  CHECK(*active.declared - 20.0 < 0.625);
  CHECK(active.dead_max_after >= 1.265);
  CHECK(active.dead_max_after < 1.275);
  CHECK(active.saturated_share >= 0.00125);
  CHECK(active.saturated_share < 0.00135);
  CHECK(passive.saturated_share >= 0.245);
  CHECK(passive.saturated_share < 0.255);
  // The axes left are kept: the vehicle stays upright.
  CHECK(active.roll_pitch_rms < 0.01);
  CHECK(passive.roll_pitch_rms > 0.1);
  CHECK(active.depth_max < 0.01);  // depth and sway inside the 1 cm band
  CHECK(active.depth_max < 0.0027);  // and depth first: 3.2 mm without it
  CHECK(active.sway_max < 0.01);
  CHECK(active.x_max < 0.3);  // and x, given up as a position, follows its reference's velocity
}

TEST_CASE("authority check: when the vertical four come back the give-up ends at once and the declaration once "
          "the demand has fitted for 1 s", "[scenario][authority]") {
  // weak-vertical with the fault cleared after 10 s (at 30 s), --active on telemetry. Measured: depth given up from
  // 20.76 s, roll and pitch from 21.76 s; at 30.26 s the set narrows to depth, at 30.76 s nothing is given up
  // (every level is deliverable alone again) and roll and pitch are only short; the declaration is withdrawn at
  // 32.62 s, kShortClearS after the demand first fitted again, and stays withdrawn.
  io::RunConfig rc = io::load_run_config("weak-vertical");
  rc.scenario.controller.active_allocation = true;
  const FaultSchedule loss = rc.scenario.faults;
  rc.scenario.faults.clear();
  constexpr double kBackAt = 30.0;
  for (int i = 0; i < loss.size(); ++i) {
    FaultEvent e = loss.event(i);
    e.duration_s = kBackAt - e.start_s;
    REQUIRE(rc.scenario.faults.add(e));
  }
  Simulation sim(rc.scenario);
  std::optional<double> given_up_from, given_up_until, declared_until;
  std::uint8_t last_short = 0, last_given_up = 0;
  (void)sim.run([&](const StepRecord& r) {
    if (r.control.given_up_axes != 0 && !given_up_from) given_up_from = r.state.t;
    if (r.control.given_up_axes != 0) given_up_until = r.state.t;
    if (r.control.short_axes != 0) declared_until = r.state.t;
    last_short = r.control.short_axes;
    last_given_up = r.control.given_up_axes;
  });
  INFO("given up from " << given_up_from.value_or(-1.0) << " s until " << given_up_until.value_or(-1.0)
                        << " s, declared until " << declared_until.value_or(-1.0) << " s");
  REQUIRE(given_up_from);
  REQUIRE(given_up_until);
  REQUIRE(declared_until);
  CHECK(*given_up_from < 21.0);
  CHECK(*given_up_until >= kBackAt);
  CHECK(*given_up_until < kBackAt + 1.0);           // nothing is lost once the thrusters are back
  CHECK(*declared_until >= kBackAt + kShortClearS);  // withdrawn only after the demand fitted for kShortClearS
  CHECK(*declared_until < kBackAt + 3.0 + kShortClearS);
  CHECK(last_short == 0);  // and it stays withdrawn to the end (60 s)
  CHECK(last_given_up == 0);
}

TEST_CASE("authority check: the vertical four at 15 %, the active controller declares depth short within 1 s, "
          "gives up what no command can hold and keeps the horizontal path", "[scenario][authority]") {
  // Measured on weak-vertical (60 s): with telemetry (--active) depth is declared short and given up 0.76 s after the
  // loss, roll and pitch 1 s later (their trim alone is beyond 15 %); passive declares 1.79 s after the loss (once its
  // demand outgrows even healthy thrusters) and gives nothing up. The vehicle sinks (6.2 m by 60 s) and pitches
  // (0.31 rad) either way: 90 N cannot hold 125 N. From 30 s the horizontal error's RMS is 56 mm and yaw's 4.2 mrad
  // active (B⁺, minmax, prioritized alike), against 322 mm and 12.7 mrad passive, and 321 mm and 12.3 mrad active
  // before the give-up.
  constexpr std::uint8_t kVerticalAxes = (1u << 2) | (1u << 3) | (1u << 4);
  auto run = [](const std::string& scenario, bool active,
                AllocationStrategy strategy = AllocationStrategy::kPseudoInverse, bool give_up = true) {
    io::RunConfig rc = io::load_run_config(scenario);
    rc.scenario.controller.active_allocation = active;
    rc.scenario.controller.give_up_lost_axes = give_up;
    rc.scenario.allocation = strategy;
    Simulation sim(rc.scenario);
    std::optional<double> declared, given_up;
    std::uint8_t axes = 0, given_up_axes = 0;
    double max_command = 0.0, max_depth_error = 0.0, xy_sq = 0.0, yaw_sq = 0.0;
    std::size_t late = 0;
    (void)sim.run([&](const StepRecord& r) {
      max_depth_error = std::max(max_depth_error, std::abs(r.control.eta_err(2)));
      if (r.control.short_axes != 0 && !declared) declared = r.state.t;
      if (r.control.given_up_axes != 0 && !given_up) given_up = r.state.t;
      axes |= r.control.short_axes;
      given_up_axes |= r.control.given_up_axes;
      max_command = std::max(max_command, r.control.u.cwiseAbs().maxCoeff());
      if (r.state.t >= 30.0) {
        xy_sq += r.control.eta_err.head<2>().squaredNorm();
        yaw_sq += r.control.eta_err(5) * r.control.eta_err(5);
        ++late;
      }
    });
    struct Out {
      std::optional<double> declared, given_up;
      std::uint8_t axes, given_up_axes;
      double max_command, max_depth_error, xy_rms, yaw_rms;
    };
    const double n = static_cast<double>(std::max<std::size_t>(late, 1));
    return Out{declared, given_up, axes, given_up_axes, max_command, max_depth_error, std::sqrt(xy_sq / n),
               std::sqrt(yaw_sq / n)};
  };
  const auto active = run("weak-vertical", true);
  INFO("active: declared at " << active.declared.value_or(-1.0) << " s, axes " << int(active.axes) << ", given up "
                              << int(active.given_up_axes) << " from " << active.given_up.value_or(-1.0)
                              << " s; x/y RMS " << active.xy_rms << " m, yaw RMS " << active.yaw_rms << " rad");
  REQUIRE(active.declared);
  CHECK(*active.declared >= 20.0);
  CHECK(*active.declared - 20.0 <= 1.0);
  CHECK(active.axes == kVerticalAxes);  // the horizontal four still have yaw, surge and sway
  CHECK(active.given_up == active.declared);  // depth alone is beyond 90 N: given up as it is declared
  CHECK(active.given_up_axes == kVerticalAxes);
  CHECK(active.max_command <= 150.0);   // no command beyond what the thrusters can take
  CHECK(active.max_depth_error > 1.0);  // given up, not cured: the vehicle sinks
  // The others are kept: with the lost axes no longer winding the integrals and the adaptation up, the horizontal
  // path stays within 10 cm RMS and the heading within 10 mrad; the same controller giving nothing up
  // (controller.give_up_lost_axes: false) is 32 cm and 12.3 mrad off.
  CHECK(active.xy_rms < 0.1);
  CHECK(active.yaw_rms < 0.01);
  const auto holding_on = run("weak-vertical", true, AllocationStrategy::kPseudoInverse, false);
  INFO("active, nothing given up: x/y RMS " << holding_on.xy_rms << " m, yaw RMS " << holding_on.yaw_rms << " rad");
  CHECK(holding_on.declared == active.declared);  // the same declaration
  CHECK(holding_on.given_up_axes == 0);
  CHECK(holding_on.xy_rms > 3.0 * active.xy_rms);
  CHECK(holding_on.yaw_rms > 2.0 * active.yaw_rms);
  const auto passive = run("weak-vertical", false);
  INFO("passive: declared at " << passive.declared.value_or(-1.0) << " s; x/y RMS " << passive.xy_rms << " m");
  REQUIRE(passive.declared);  // later: only once the demand exceeds even healthy thrusters
  CHECK(*passive.declared > *active.declared);
  CHECK(passive.given_up_axes == 0);  // judged on B alone, short is not a verdict on the thrusters
  // Negative controls, over the whole 150 s: nothing is short on the healthy helix or on fault1, passive or active.
  for (const bool a : {false, true}) {
    CHECK_FALSE(run("healthy", a).declared);
    CHECK_FALSE(run("fault1", a).declared);
    // The pull-in from the initial error is beyond reach for 1.2 s with prioritized allocation (declared at 0.56 s
    // were the check armed from the start): the arming keeps it out.
    CHECK_FALSE(run("healthy", a, AllocationStrategy::kPrioritized).declared);
  }
}

TEST_CASE("the same configuration run twice gives bit-identical results", "[scenario]") {
  io::RunConfig rc = io::load_run_config("fault1");
  rc.scenario.duration_s = 40.0;
  const auto a = run_rows(rc.scenario);
  const auto b = run_rows(rc.scenario);
  REQUIRE(a.size() == b.size());
  std::size_t differing = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const auto& x = a[k];
    const auto& y = b[k];
    const bool same = x.t == y.t && std::memcmp(x.eta.data(), y.eta.data(), sizeof(double) * 6) == 0 &&
                      std::memcmp(x.nu.data(), y.nu.data(), sizeof(double) * 6) == 0 &&
                      std::memcmp(x.nu_err.data(), y.nu_err.data(), sizeof(double) * 6) == 0 &&
                      std::memcmp(x.cmd.data(), y.cmd.data(), sizeof(double) * 8) == 0 &&
                      std::memcmp(x.applied.data(), y.applied.data(), sizeof(double) * 8) == 0 &&
                      std::memcmp(&x.beta_hat, &y.beta_hat, sizeof(double)) == 0;
    if (!same) ++differing;
  }
  CHECK(differing == 0);
  // A different seed of the RBF weights gives a different run (the seed is really used).
  rc.scenario.controller.seed = 2;
  const auto c = run_rows(rc.scenario);
  REQUIRE(c.size() == a.size());
  CHECK((c.back().cmd - a.back().cmd).cwiseAbs().maxCoeff() > 0.0);
}

TEST_CASE("apism tracks the healthy helix and settles", "[scenario]") {
  io::RunConfig rc = io::load_run_config("healthy");
  const auto rows = run_rows(rc.scenario);
  REQUIRE(all_finite(rows));
  const io::RunSummary s = io::summarize_run(rows, rc.scenario);
  INFO(describe(s));
  std::cout << "[project mode apism, with the reaching term] " << describe(s) << "\n";
  CHECK_FALSE(s.fault_onset_s);
  REQUIRE(s.metrics.settle_time_s);
  CHECK(*s.metrics.settle_time_s < 60.0);
  REQUIRE(s.metrics.hold_until_s);
  CHECK(*s.metrics.hold_until_s == Approx(150.0));
  CHECK(s.metrics.saturation_fraction < 0.05);
}

TEST_CASE("[project] active allocation recovers a silently dead thruster the passive law does not", "[scenario]") {
  io::RunConfig passive = io::load_run_config("dead");
  io::RunConfig active = passive;
  active.scenario.controller.active_allocation = true;
  const io::RunSummary p = io::summarize_run(run_rows(passive.scenario), passive.scenario);
  const io::RunSummary a = io::summarize_run(run_rows(active.scenario), active.scenario);
  std::cout << "dead T6, passive: recovery " << opt(p.metrics.recovery_time_s) << " s; active: recovery "
            << opt(a.metrics.recovery_time_s) << " s\n";
  REQUIRE(a.metrics.recovery_time_s.has_value());
  CHECK(*a.metrics.recovery_time_s <= 10.0);
  // Passive FTC with B⁺ does not know E: it either never recovers or takes longer.
  CHECK((!p.metrics.recovery_time_s || *p.metrics.recovery_time_s > *a.metrics.recovery_time_s));
  REQUIRE(a.metrics.max_abs_eta_error_after_recovery.has_value());
  for (double e : *a.metrics.max_abs_eta_error_after_recovery) CHECK(e <= 0.01);
}

TEST_CASE("[project] active allocation keeps fault1 inside the band", "[scenario]") {
  io::RunConfig rc = io::load_run_config("fault1");
  rc.scenario.controller.active_allocation = true;
  const io::RunSummary s = io::summarize_run(run_rows(rc.scenario), rc.scenario);
  REQUIRE(s.metrics.recovery_time_s.has_value());
  CHECK(*s.metrics.recovery_time_s <= 15.0);
  REQUIRE(s.metrics.hold_until_s.has_value());
  CHECK(*s.metrics.hold_until_s >= 149.9);
}

TEST_CASE("a run whose state blows up stops at its first non-finite or diverged sample", "[scenario]") {
  io::RunConfig rc = io::load_run_config("healthy");
  SECTION("1e12 N: non-finite at the first step after the start") {
    rc.scenario.plant.disturbance.amplitude(0) = 1e12;
    std::size_t steps = 0;
    double last_t = -1.0;
    Simulation sim(rc.scenario);
    const std::optional<Divergence> d = sim.run([&](const StepRecord& r) {
      ++steps;
      last_t = r.state.t;
    });
    REQUIRE(d);
    CHECK(d->non_finite);
    CHECK(d->time_s == last_t);  // the failing step is the last one handed to the sink
    CHECK(steps == 2);           // t = 0 is finite, t = 0.01 s is not; nothing after it
    // Old code: the run went on to 150 s and summarize_run reported "settled 0.01 s, rms 0 m".
    const io::RunSummary s = io::summarize_run(run_rows(rc.scenario), rc.scenario);
    REQUIRE(s.failure);
    CHECK_FALSE(s.metrics.settle_time_s);
    CHECK_FALSE(s.metrics.rms_position_error_m);
  }
  SECTION("1e6 N: finite, but faster than any 150 N vehicle moves") {
    rc.scenario.plant.disturbance.amplitude(0) = 1e6;
    Simulation sim(rc.scenario);
    const std::optional<Divergence> d = sim.run([](const StepRecord&) {});
    REQUIRE(d);
    CHECK_FALSE(d->non_finite);
    CHECK(d->in_nu);
    CHECK(std::abs(d->value) > DivergenceBounds{}.max_abs_nu);
    CHECK(d->time_s < 150.0);
  }
  SECTION("the default plant runs to the end") {
    Simulation sim(rc.scenario);
    CHECK_FALSE(sim.run([](const StepRecord&) {}));
  }
}
