// auv-sim sweep (issue 12, item 6): the grid, each run against the same configuration run directly,
// the same results on any number of threads, refused combinations reported, and the tables.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "auv/core/simulation.hpp"
#include "sweep.hpp"
#include "../support/wide_prior.hpp"

using namespace auv;
using namespace auv::sim;

namespace {

/// Everything of sweep.csv but the wall-time column (the last numeric one).
std::string without_wall_time(const std::string& csv) {
  std::string out;
  std::size_t start = 0;
  while (start < csv.size()) {
    const std::size_t end = csv.find('\n', start);
    std::string line = csv.substr(start, end - start);
    const std::size_t last = line.rfind(',');
    const std::size_t wall = line.rfind(',', last - 1);
    out += line.substr(0, wall) + line.substr(last) + '\n';
    start = end + 1;
  }
  return out;
}

/// The cell of sweep.csv's column `name` in data row `row` (0: the first after the header).
std::string csv_cell(const std::string& csv, std::size_t row, const std::string& name) {
  std::vector<std::vector<std::string>> lines;
  std::size_t start = 0;
  while (start < csv.size()) {
    const std::size_t end = csv.find('\n', start);
    std::vector<std::string> cells;
    for (std::size_t a = start;;) {
      const std::size_t b = csv.find(',', a);
      if (b == std::string::npos || b > end) {
        cells.push_back(csv.substr(a, end - a));
        break;
      }
      cells.push_back(csv.substr(a, b - a));
      a = b + 1;
    }
    lines.push_back(cells);
    start = end + 1;
  }
  const auto col = std::find(lines.at(0).begin(), lines.at(0).end(), name) - lines.at(0).begin();
  REQUIRE(static_cast<std::size_t>(col) < lines.at(0).size());
  REQUIRE(lines.at(row + 1).size() == lines.at(0).size());
  return lines.at(row + 1).at(col);
}

/// The summary of rc's scenario run directly, without the sweep: what each sweep run must equal.
io::RunSummary run_direct(const io::RunConfig& rc) {
  io::StepSummaryBuilder summary(rc.scenario);
  Simulation sim(rc.scenario);
  (void)sim.run([&](const StepRecord& rec) { summary.add(rec); });
  return summary.finish();
}

/// The grid's fault1-lag case with --active --fdi and 1e-3 noise, of one seed.
io::RunConfig fault1_lag_motion_config(std::uint64_t seed, ControllerMode controller = ControllerMode::kApism) {
  SweepCase c;
  c.scenario = "fault1-lag";
  c.controller = controller;
  c.ftc = Ftc::kMotion;
  c.seed = seed;
  c.sensor_noise = 1e-3;
  return case_config(c, std::nullopt);
}

}  // namespace

TEST_CASE("expand: every combination, the seed fastest, every mode when none is named", "[sim][sweep]") {
  SweepGrid g;
  g.scenarios = {"healthy", "fault1"};
  g.allocations = {AllocationStrategy::kPseudoInverse, AllocationStrategy::kMinMax};
  g.lags_s = {0.0, 0.2};
  g.seeds = {4, 5, 6};
  const auto cases = expand(g);
  CHECK(cases.size() == 2u * 5u * 2u * 1u * 2u * 3u);
  CHECK(cases[0].seed == 4);
  CHECK(cases[1].seed == 5);
  CHECK(cases[2].seed == 6);
  CHECK(cases[3].lag_s == 0.2);
  g.lags_s.clear();  // each scenario's own lag
  const auto own = expand(g);
  CHECK(own.size() == cases.size() / 2);
  CHECK_FALSE(own[0].lag_s);
  CHECK(cases.back().scenario == "fault1");
  CHECK(cases.back().controller == ControllerMode::kPid);
}

TEST_CASE("a sweep run is the same configuration run directly, on any number of threads", "[sim][sweep]") {
  SweepGrid g;
  g.scenarios = {"fault1"};
  g.controllers = {ControllerMode::kApism, ControllerMode::kPid};
  g.lags_s = {0.0, 0.3};
  g.seeds = {1, 2};
  g.duration_s = 30.0;
  const auto one = run_sweep(g, 1);
  const auto two = run_sweep(g, 2);
  REQUIRE(one.size() == 8);
  CHECK(without_wall_time(sweep_csv(one)) == without_wall_time(sweep_csv(two)));
  for (const SweepResult& r : one) {
    REQUIRE(r.summary);
    const io::RunConfig rc = case_config(r.run, g.duration_s);
    CHECK(rc.scenario.plant.thruster_response.lag_s == *r.run.lag_s);
    CHECK(r.lag_s == *r.run.lag_s);
    CHECK(rc.scenario.controller.seed == r.run.seed);
    std::vector<io::TimeseriesRow> rows;
    Simulation sim(rc.scenario);
    (void)sim.run([&](const StepRecord& rec) { rows.push_back(io::to_row(rec)); });
    CHECK(io::to_json(io::summarize_run(rows, rc.scenario)) == io::to_json(*r.summary));
  }
  // The lag is really in the plant: 0.3 s of it costs the apism run accuracy.
  CHECK(*one[2].summary->metrics.rms_position_error_m > *one[0].summary->metrics.rms_position_error_m);
  // The seed is really the RBF's: two seeds, two different runs.
  CHECK(io::to_json(*one[0].summary) != io::to_json(*one[1].summary));
}

TEST_CASE("a combination the configuration refuses is skipped with the reason, the rest runs", "[sim][sweep]") {
  SweepGrid g;
  g.scenarios = {"healthy"};
  g.controllers = {ControllerMode::kApismPaper, ControllerMode::kApism};
  g.ftc = {Ftc::kTelemetry};
  g.seeds = {1};
  g.duration_s = 5.0;
  const auto r = run_sweep(g, 2);
  REQUIRE(r.size() == 2);
  CHECK_FALSE(r[0].summary);
  CHECK(r[0].skipped.find("controller.active_allocation") != std::string::npos);
  REQUIRE(r[1].summary);
  const std::string csv = sweep_csv(r);
  CHECK(csv.find("healthy,apism-paper,pseudo_inverse,active,null,null,1,0,null") != std::string::npos);
  CHECK(sweep_markdown(r).find("1 runs (1 combinations the configuration refuses skipped)") != std::string::npos);
}

TEST_CASE("sweep.md: median and [min, max] over the seeds, and how many never got there", "[sim][sweep]") {
  auto result = [](std::uint64_t seed, std::optional<double> recovery, double rms) {
    SweepResult r;
    r.run = SweepCase{"fault1", ControllerMode::kSmc, AllocationStrategy::kMinMax, Ftc::kPassive, 0.15, seed, {}};
    r.lag_s = 0.15;
    io::RunSummary s;
    s.fault_onset_s = 20.0;
    s.metrics.recovery_time_s = recovery;
    s.metrics.pose_recovery_time_s = recovery ? std::optional<double>(*recovery - 1.0) : std::nullopt;
    s.metrics.hold_until_s = 150.0;
    s.metrics.rms_position_error_m = rms;
    s.metrics.rms_attitude_error_rad = 0.001;
    r.summary = s;
    return r;
  };
  const std::vector<SweepResult> rs{result(1, 8.0, 0.002), result(2, std::nullopt, 0.004), result(3, 12.0, 0.003)};
  const std::string md = sweep_markdown(rs);
  INFO(md);
  CHECK(md.find("| fault1 | smc | minmax | passive | 0.15 s | 0 | 10 s [8, 12], never 1/3 | 9 s [7, 11], never 1/3 | "
                "150 s [150, 150] | 3 mm [2, 4] | 1 mrad [1, 1] | — | 0/3 | recovery ≤ 15 s |") != std::string::npos);
  CHECK(median({}) == std::nullopt);
  CHECK(median({3.0, 1.0, 2.0}) == 2.0);
  CHECK(median({4.0, 1.0, 2.0, 3.0}) == 2.5);
}

TEST_CASE("without --lags a scenario keeps its own thrust lag, and the tables say which it ran", "[sim][sweep]") {
  SweepGrid g;
  g.scenarios = {"fault1-lag", "fault1"};
  g.controllers = {ControllerMode::kApism};
  g.seeds = {1};
  g.duration_s = 5.0;
  const auto r = run_sweep(g, 2);
  REQUIRE(r.size() == 2);
  CHECK(r[0].lag_s == 0.15);
  CHECK(r[1].lag_s == 0.0);
  CHECK(sweep_csv(r).find("fault1-lag,apism,pseudo_inverse,passive,0.15,0,1,1") != std::string::npos);
  CHECK(sweep_markdown(r).find("| fault1-lag | apism | pseudo_inverse | passive | 0.15 s |") != std::string::npos);
}

TEST_CASE("The fdi FTC mode with sensor noise: each run is its configuration run directly, the seed drives the noise",
          "[sim][sweep]") {
  SweepGrid g;
  g.scenarios = {"fault1"};
  g.controllers = {ControllerMode::kApism};
  g.ftc = {Ftc::kPassive, Ftc::kMotion};
  g.seeds = {1, 2};
  g.sensor_noise = 1e-3;
  g.duration_s = 40.0;
  const auto r = run_sweep(g, 2);
  REQUIRE(r.size() == 4);
  for (const SweepResult& x : r) {
    REQUIRE(x.summary);
    CHECK(x.sensor_noise == 1e-3);
    const io::RunConfig rc = case_config(x.run, g.duration_s);
    CHECK(rc.scenario.plant.sensor_noise.seed == x.run.seed);
    CHECK(rc.scenario.fdi.enabled == (x.run.ftc == Ftc::kMotion));
    CHECK(rc.scenario.controller.active_allocation == (x.run.ftc != Ftc::kPassive));
    CHECK(io::to_json(run_direct(rc)) == io::to_json(*x.summary));
  }
  CHECK_FALSE(r[0].summary->fdi);
  REQUIRE(r[2].summary->fdi);
  REQUIRE(r[2].summary->fdi->isolation_time_s);  // fault1 isolated from the motion
  CHECK(*r[2].summary->fdi->isolation_time_s < 10.0);
  CHECK(io::to_json(*r[2].summary) != io::to_json(*r[3].summary));  // another seed, another noise
  const std::string md = sweep_markdown(r);
  INFO(md);
  CHECK(md.find("| fault1 | apism | pseudo_inverse | fdi | 0 s | 0.001 |") != std::string::npos);
  const std::string csv = sweep_csv(r);
  CHECK(csv.find("fault1,apism,pseudo_inverse,fdi,0,0.001,1,1,") != std::string::npos);
  // The motion estimate's figures, as metrics.json has them; none for the passive run.
  REQUIRE(r[2].summary->fdi->max_error_after_onset);
  CHECK(std::stod(csv_cell(csv, 2, "fdi_max_error_after_onset")) ==
        Approx(*r[2].summary->fdi->max_error_after_onset).epsilon(1e-5));
  CHECK(std::stod(csv_cell(csv, 2, "fdi_isolation_time_s")) ==
        Approx(*r[2].summary->fdi->isolation_time_s).epsilon(1e-5));
  CHECK(csv_cell(csv, 0, "fdi_max_error_after_onset") == "null");
  CHECK(csv_cell(csv, 0, "wall_s") != "null");
}

TEST_CASE("The README's fault1-lag rows: --active --fdi back in the pose band at 12.3 s [12.2, 12.4] with the lag "
          "not told and 4.36 s [4.25, 4.40] told lag and dead band, over the grid's seeds 1-3 with 1e-3 noise",
          "[sim][sweep]") {
  // Each bound is the README's figure widened by its rounding. Told, the estimator raises no false alarm (its weight
  // state w); not told, the start-up guard refuses ê in every seed as the detector arms, at 10 s, so the allocation
  // never acts on it (measured 12.24, 12.36 and 12.32 s; a median of 16.8 s when only the armed guard caught it,
  // seconds after the allocation had begun to act on ê).
  std::vector<double> untold, told;
  int refused = 0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    for (const bool tell : {false, true}) {
      io::RunConfig rc = fault1_lag_motion_config(seed);
      REQUIRE(rc.scenario.thrusters.lag_s == 0.0);  // as shipped, the lag is the plant's alone
      if (tell) {  // the thrusters' calibration: their lag and their dead band
        rc.scenario.thrusters.lag_s = rc.scenario.plant.thruster_response.lag_s;
        rc.scenario.thrusters.dead_band_n = rc.scenario.plant.thruster_response.dead_band_n;
      }
      const io::RunSummary s = run_direct(rc);
      REQUIRE(s.fdi);
      REQUIRE(s.metrics.pose_recovery_time_s);
      INFO("seed " << seed << (tell ? " told" : " not told") << ": pose back at " << *s.metrics.pose_recovery_time_s);
      (tell ? told : untold).push_back(*s.metrics.pose_recovery_time_s);
      if (tell) CHECK_FALSE(s.fdi->false_alarm_s);
      if (!tell) CHECK(s.fdi->false_alarm_s);
      if (!tell && s.fdi->inconsistent_s && *s.fdi->inconsistent_s == 10.0) ++refused;
      // The start-up guard's share, in metrics.json: measured 0.05 told, 0.39 not told (the guard refuses above 0.25).
      CHECK((s.fdi->settle_fire_share > 0.25) == !tell);
      CHECK(io::to_json(s).find("\"settle_fire_share\": " + fmt::format("{}", s.fdi->settle_fire_share)) !=
            std::string::npos);
    }
  }
  auto within = [](double v, double lo, double hi) { return v >= lo && v < hi; };
  INFO("pose back at, seeds 1-3: not told " << untold[0] << ", " << untold[1] << ", " << untold[2] << " s; told "
                                            << told[0] << ", " << told[1] << ", " << told[2] << " s");
  const auto [umin, umax] = std::minmax_element(untold.begin(), untold.end());
  const auto [tmin, tmax] = std::minmax_element(told.begin(), told.end());
  CHECK(within(*median(untold), 12.25, 12.35));
  CHECK(within(*umin, 12.15, 12.25));
  CHECK(within(*umax, 12.35, 12.45));
  CHECK(within(*median(told), 4.355, 4.365));  // 8.95 s [7.66, 12.8] with the wide prior and the lag alone told
  CHECK(within(*tmin, 4.245, 4.255));
  CHECK(within(*tmax, 4.395, 4.405));
  CHECK(refused == 3);
}

TEST_CASE("The README's fault1-lag history: with only the armed guard the lag not told now takes 4.3 s [4.28, 4.50]",
          "[sim][sweep]") {
  // The start-up guard off (settle_fire_share 1) and the wide prior: when the start-up guard came, the armed guard
  // refused ê seconds after the allocation had acted on it, and this took 16.8 s [8.5, 16.9]. That ê leaves the rank
  // guard giving surge and yaw up; since the rank guard keeps the velocity errors of the axes it gives up and holds
  // depth first (2026-12-24), the same runs are back in the pose band in 4.28, 4.50 and 4.28 s, never refused.
  std::vector<double> pose;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    io::RunConfig rc = fault1_lag_motion_config(seed);
    rc.scenario.fdi.estimator.settle_fire_share = 1.0;
    test::use_wide_prior(rc.scenario.fdi.estimator);  // and the prior at the onset of that time
    const io::RunSummary s = run_direct(rc);
    REQUIRE(s.fdi);
    REQUIRE(s.metrics.pose_recovery_time_s);
    pose.push_back(*s.metrics.pose_recovery_time_s);
    CHECK_FALSE(s.fdi->inconsistent_s);
  }
  INFO("pose back at, seeds 1-3: " << pose[0] << ", " << pose[1] << ", " << pose[2] << " s");
  const auto [lo, hi] = std::minmax_element(pose.begin(), pose.end());
  CHECK(*median(pose) >= 4.25);
  CHECK(*median(pose) < 4.35);
  CHECK(*lo >= 4.25);
  CHECK(*hi >= 4.45);
  CHECK(*hi < 4.55);
}

TEST_CASE("docs/fdi.md's smc row: --controller smc --active --fdi on fault1-lag holds 23.5 mm RMS [21.7 24.6] and "
          "never comes back in the band", "[sim][sweep]") {
  // The wrong ê of seeds 1 and 2 engages the rank guard; before it kept the velocity errors of the axes it gives up
  // (2026-12-24) these two runs held 119 and 142 mm RMS. Each bound is the figure widened by its rounding.
  std::vector<double> rms;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const io::RunSummary s = run_direct(fault1_lag_motion_config(seed, ControllerMode::kSmc));
    REQUIRE(s.metrics.rms_position_error_m);
    rms.push_back(*s.metrics.rms_position_error_m);
    CHECK_FALSE(s.metrics.pose_recovery_time_s);
  }
  INFO("RMS position, seeds 1-3: " << rms[0] << ", " << rms[1] << ", " << rms[2] << " m");
  const auto [lo, hi] = std::minmax_element(rms.begin(), rms.end());
  CHECK(*median(rms) >= 0.02345);  // docs/fdi.md said 24.6 mm, the highest seed's, untested until this case
  CHECK(*median(rms) < 0.02355);
  CHECK(*lo >= 0.02165);
  CHECK(*lo < 0.02175);
  CHECK(*hi >= 0.02455);
  CHECK(*hi < 0.02465);
}
