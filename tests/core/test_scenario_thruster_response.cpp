// fault1 against emulated real thrusters (label: scenario): the figures docs/hardware-emulation.md
// reports (measured by bench/thruster_lag.sh), asserted with margins. Runs the shipped
// deploy/scenarios/fault1-lag.yaml (0.15 s lag, 5 N dead band, ODIN's curve) and fault1 with the lag alone.
#include <algorithm>
#include <cmath>
#include <iostream>

#include <catch2/catch.hpp>

#include "auv/core/simulation.hpp"
#include "auv/io/config.hpp"
#include "auv/io/run_folder.hpp"

using namespace auv;

namespace {

struct Figures {
  io::RunSummary summary;
  double max_pose_error_from_40s = 0.0;      ///< max |η̃ᵢ| over t ≥ 40 s
  double max_velocity_error_from_40s = 0.0;  ///< max |ν̃ᵢ| over t ≥ 40 s, yaw rate excluded
  bool finite = true;
};

Figures run(const ScenarioConfig& c) {
  io::RunSummaryBuilder summary(c);
  Figures f;
  Simulation sim(c);
  const auto failure = sim.run([&](const StepRecord& r) {
    const io::TimeseriesRow row = io::to_row(r);
    summary.add(row);
    if (row.t >= 40.0) {
      f.max_pose_error_from_40s = std::max(f.max_pose_error_from_40s, row.eta_err.cwiseAbs().maxCoeff());
      f.max_velocity_error_from_40s = std::max(f.max_velocity_error_from_40s, row.nu_err.head<5>().cwiseAbs().maxCoeff());
    }
  });
  f.finite = !failure;
  f.summary = summary.finish();
  return f;
}

/// The paper's fault1 figure (spec §4), as auv-report and the fault1 scenario test judge it.
bool meets_paper_fault1(const RunMetrics& m) {
  if (!m.recovery_time_s || *m.recovery_time_s > 15.0) return false;
  if (!m.max_abs_eta_error_after_recovery || !m.max_abs_nu_error_after_recovery) return false;
  for (std::size_t i = 0; i < 6; ++i)
    if ((*m.max_abs_eta_error_after_recovery)[i] > 0.01 ||
        (*m.max_abs_nu_error_after_recovery)[i] > (i == 5 ? 0.2 : 0.01))
      return false;
  return true;
}

io::RunConfig fault1_with_lag(double lag_s) {
  io::RunConfig rc = io::load_run_config("fault1");
  rc.scenario.plant.thruster_response.enabled = true;
  rc.scenario.plant.thruster_response.lag_s = lag_s;
  return rc;
}

}  // namespace

TEST_CASE("fault1 with a 0.15 s lag, a 5 N dead band and ODIN's curve misses the paper's figure, pose held",
          "[scenario][thruster_response]") {
  const io::RunConfig rc = io::load_run_config("fault1-lag");
  REQUIRE(rc.scenario.plant.thruster_response.enabled);
  REQUIRE(rc.scenario.plant.thruster_response.calibration);
  const Figures f = run(rc.scenario);
  const RunMetrics& m = f.summary.metrics;
  std::cout << "[fault1-lag] settle " << m.settle_time_s.value_or(NAN) << " s, recovery "
            << m.recovery_time_s.value_or(NAN) << " s, max pose error from 40 s " << f.max_pose_error_from_40s
            << ", max velocity error from 40 s " << f.max_velocity_error_from_40s << "\n";
  REQUIRE(f.finite);
  // Reported: recovery 129.6 s (paper: <= 15 s); from 40 s the pose errors stay below 0.014 while
  // the roll and pitch rate errors reach 0.044, four times the 0.01 band: the dead band's limit cycle.
  CHECK_FALSE(meets_paper_fault1(m));
  CHECK((!m.recovery_time_s || *m.recovery_time_s > 60.0));
  CHECK(f.max_velocity_error_from_40s > 0.03);
  CHECK(f.max_pose_error_from_40s < 0.02);
  REQUIRE(m.settle_time_s);
  CHECK(*m.settle_time_s < 60.0);
}

TEST_CASE("fault1 with the lag alone: meets the paper's figure at 0.15 s, misses it at 0.2 s",
          "[scenario][thruster_response]") {
  // Reported: recovery 12.07 s at 0.15 s, 29.49 s at 0.2 s; the last passing lag is 0.154 s.
  const Figures at_015 = run(fault1_with_lag(0.15).scenario);
  REQUIRE(at_015.finite);
  CHECK(meets_paper_fault1(at_015.summary.metrics));
  REQUIRE(at_015.summary.metrics.recovery_time_s);
  CHECK(*at_015.summary.metrics.recovery_time_s < 13.5);
  const Figures at_02 = run(fault1_with_lag(0.2).scenario);
  REQUIRE(at_02.finite);
  CHECK_FALSE(meets_paper_fault1(at_02.summary.metrics));
  CHECK((!at_02.summary.metrics.recovery_time_s || *at_02.summary.metrics.recovery_time_s > 20.0));
  CHECK(at_02.max_pose_error_from_40s < 0.05);  // late, not lost: it settles at 49.5 s
}

namespace {

/// fault1-lag with the plant's lag raised to lag_s (its 5 N dead band and ODIN's curve kept).
ScenarioConfig fault1_lag(double lag_s) {
  ScenarioConfig c = io::load_run_config("fault1-lag").scenario;
  c.plant.thruster_response.lag_s = lag_s;
  return c;
}

/// The robust mode: the thrusters' calibrated lag compensated (controller.lag_compensation) and the null-space dither
/// on (fdi.enabled), which keeps the thrusters out of the dead band.
ScenarioConfig robust(ScenarioConfig c, bool compensate, bool dither) {
  c.thrusters.lag_s = c.plant.thruster_response.lag_s;  // the calibration's figure, as the controller knows it
  c.controller.lag_compensation.enabled = compensate;
  c.fdi.enabled = dither;
  return c;
}

}  // namespace

TEST_CASE("[issue 12 item 4] 0.3 s lag and a 5 N dead band: the robust mode meets the paper's fault1 figure",
          "[scenario][thruster_response]") {
  // Reported (docs/hardware-emulation.md): recovery 8.53 s, RMS 2.8 mm; uncompensated, the vehicle is lost (RMS
  // 453 mm); compensated without the dither, the dead band's limit cycle breaks the velocity band until 129.9 s.
  const Figures f = run(robust(fault1_lag(0.3), true, true));
  REQUIRE(f.finite);
  const RunMetrics& m = f.summary.metrics;
  std::cout << "[fault1 0.3 s lag, robust] recovery " << m.recovery_time_s.value_or(NAN) << " s, rms "
            << m.rms_position_error_m.value_or(NAN) << " m\n";
  CHECK(meets_paper_fault1(m));
  REQUIRE(m.recovery_time_s);
  CHECK(*m.recovery_time_s < 10.0);
  // The positive controls: each half alone fails.
  const RunMetrics none = run(robust(fault1_lag(0.3), false, false)).summary.metrics;
  CHECK_FALSE(meets_paper_fault1(none));
  REQUIRE(none.rms_position_error_m);
  CHECK(*none.rms_position_error_m > 0.1);
  const RunMetrics no_dither = run(robust(fault1_lag(0.3), true, false)).summary.metrics;
  CHECK_FALSE(meets_paper_fault1(no_dither));
  REQUIRE(no_dither.pose_recovery_time_s);
  CHECK(*no_dither.pose_recovery_time_s < 10.0);  // the pose is held: the lag is undone, the dead band is not
}

TEST_CASE("The robust mode holds fault1 from 0.15 s to 0.5 s of lag, its compensation set to the lag",
          "[scenario][thruster_response]") {
  for (const double lag : {0.15, 0.2, 0.25, 0.4, 0.5}) {
    const Figures f = run(robust(fault1_lag(lag), true, true));
    INFO("lag " << lag << " s");
    REQUIRE(f.finite);
    const RunMetrics& m = f.summary.metrics;
    REQUIRE(m.recovery_time_s);
    CHECK(*m.recovery_time_s < 11.0);
    CHECK(meets_paper_fault1(m));
  }
}
