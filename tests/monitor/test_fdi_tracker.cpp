// The monitor's motion estimate from the stack's topics (FdiTracker, and HealthEvaluator around it): each command
// paired with the state it answers, whichever came first, gives the offline run's estimate exactly; what cannot be
// paired is ignored; HealthStatus carries ê and the thruster-fault alarm.
#include <catch2/catch.hpp>

#include <vector>

#include <fmt/format.h>

#include "auv/core/simulation.hpp"
#include "auv/io/config.hpp"
#include "fdi_tracker.hpp"
#include "health_evaluator.hpp"

using namespace auv;
using auv::monitor::FdiTracker;
using auv::monitor::HealthEvaluator;

namespace {

/// fault1 (T1 and T3 at 0.83 from 20 s) with the estimator on, for duration_s.
ScenarioConfig fault1_with_fdi(double duration_s) {
  ScenarioConfig c = io::load_run_config("fault1").scenario;
  c.duration_s = duration_s;
  c.fdi.enabled = true;
  return c;
}

/// What the plant and the controller would publish for one offline step, and the offline estimate after it.
struct Step {
  dds::StateSample state;
  dds::CommandSample command;
  FdiEstimate offline;
};

std::vector<Step> offline_steps(const ScenarioConfig& c) {
  std::vector<Step> out;
  Simulation sim(c);
  (void)sim.run([&](const StepRecord& r) {
    Step s;
    s.state.seq = out.size() + 1;
    s.state.state = r.state;
    s.command.seq = s.state.seq;
    s.command.state_seq = s.state.seq;
    s.command.u = r.control.u;
    REQUIRE(r.fdi);
    s.offline = *r.fdi;
    out.push_back(s);
  });
  return out;
}

bool same(const FdiEstimate& a, const FdiEstimate& b) {
  return a.effectiveness == b.effectiveness && a.sigma == b.sigma && a.alarm == b.alarm && a.cusum == b.cusum &&
         a.last_detection_s == b.last_detection_s;
}

}  // namespace

TEST_CASE("FdiTracker: state first or command first, every pair gives the offline estimate exactly",
          "[monitor][fdi]") {
  const ScenarioConfig c = fault1_with_fdi(30.0);
  const std::vector<Step> steps = offline_steps(c);
  REQUIRE(steps.size() == 3001);
  for (const bool command_first : {false, true}) {
    FdiTracker t(c);
    CHECK_FALSE(t.estimate());  // no value yet: empty, never a made-up 1
    std::size_t equal = 0;
    for (const Step& s : steps) {
      const auto first = command_first ? t.observe(s.command) : t.observe(s.state);
      CHECK_FALSE(first);
      const auto second = command_first ? t.observe(s.state) : t.observe(s.command);
      REQUIRE(second);
      CHECK(second->t == s.state.state.t);
      if (same(*t.estimate(), s.offline) && same(second->estimate, s.offline)) ++equal;
    }
    CHECK(equal == steps.size());
    CHECK(t.updates() == steps.size());
    CHECK(t.estimate()->effectiveness(0) < 0.9);  // T1 found weak
  }
}

TEST_CASE("FdiTracker: a failsafe command, a duplicate and an evicted state do not update", "[monitor][fdi]") {
  const ScenarioConfig c = fault1_with_fdi(1.0);
  const std::vector<Step> steps = offline_steps(c);
  FdiTracker t(c);
  (void)t.observe(steps[0].state);
  REQUIRE(t.observe(steps[0].command));
  dds::CommandSample failsafe = steps[1].command;
  failsafe.status = ControlStatus::kNoFreshState;
  (void)t.observe(steps[1].state);
  CHECK_FALSE(t.observe(failsafe));          // zero thrust answers no new state
  CHECK_FALSE(t.observe(steps[0].command));  // its state was used already
  CHECK(t.updates() == 1);
  // More unanswered states than it keeps: the oldest is dropped, so its late command finds nothing.
  dds::StateSample s = steps[1].state;
  for (std::size_t k = 0; k < FdiTracker::kMaxPending; ++k) {
    ++s.seq;
    (void)t.observe(s);
  }
  CHECK_FALSE(t.observe(steps[1].command));
  CHECK(t.updates() == 1);
}

TEST_CASE("HealthStatus carries the motion estimate and the thruster-fault alarm (fdi.enabled)", "[monitor][fdi]") {
  const ScenarioConfig c = fault1_with_fdi(30.0);
  const std::vector<Step> steps = offline_steps(c);
  io::StackParams params;
  params.alarm_position_error_m = 1e9;  // this test is about the estimate alone
  monitor::Liveliness alive;
  alive.controller_alive = alive.plant_alive = alive.faults_alive = true;

  ScenarioConfig no_fdi = c;
  no_fdi.fdi.enabled = false;
  HealthEvaluator without(params, no_fdi);
  HealthEvaluator e(params, c);
  CHECK_FALSE(e.evaluate(alive).motion_effectiveness);  // nothing observed yet
  bool alarm_before_fault = false;
  std::size_t updates = 0, updates_without = 0;
  for (const Step& s : steps) {
    const auto u = e.observe(s.state);
    const auto v = e.observe(s.command);  // the pair's update, handed to the run's score
    if (!u && v && v->t == s.state.state.t && same(v->estimate, s.offline)) ++updates;
    if (without.observe(s.state) || without.observe(s.command)) ++updates_without;
    if (s.state.state.t < 20.0 && (e.evaluate(alive).alarms & dds::kAlarmThrusterFault)) alarm_before_fault = true;
  }
  CHECK_FALSE(alarm_before_fault);
  CHECK(updates == steps.size());
  CHECK(updates_without == 0);
  const dds::HealthSample h = e.evaluate(alive);
  REQUIRE(h.motion_effectiveness);
  REQUIRE(h.motion_effectiveness_sigma);
  CHECK(*h.motion_effectiveness == steps.back().offline.effectiveness);
  CHECK(*h.motion_effectiveness_sigma == steps.back().offline.sigma);
  CHECK((h.alarms & dds::kAlarmThrusterFault) != 0u);
  INFO(h.message);
  CHECK(h.message.find("thruster fault: T1 0.8") != std::string::npos);
  CHECK(h.message.find("T3 0.8") != std::string::npos);
  CHECK(h.message.find("T2") == std::string::npos);
  const dds::HealthSample w = without.evaluate(alive);
  CHECK_FALSE(w.motion_effectiveness);
  CHECK((w.alarms & dds::kAlarmThrusterFault) == 0u);
}

TEST_CASE("HealthStatus says why the start-up guard refused the motion estimate", "[monitor][fdi]") {
  // fault1-lag with its 0.15 s lag not told: the unarmed detector fires on 38 % of the settling's last quarter, and
  // the estimate is refused as the detector arms (10 s), while the armed detector's own rate is still near 0.
  ScenarioConfig c = io::load_run_config("fault1-lag").scenario;
  c.duration_s = 10.5;
  c.fdi.enabled = true;
  const std::vector<Step> steps = offline_steps(c);
  io::StackParams params;
  params.alarm_position_error_m = 1e9;
  monitor::Liveliness alive;
  alive.controller_alive = alive.plant_alive = alive.faults_alive = true;
  HealthEvaluator e(params, c);
  for (const Step& s : steps) {
    (void)e.observe(s.state);
    (void)e.observe(s.command);
  }
  REQUIRE(e.evaluate(alive).motion_effectiveness);
  REQUIRE_FALSE(steps.back().offline.consistent);
  const double share = steps.back().offline.settle_fire_share;
  CHECK(share > 0.25);
  const dds::HealthSample h = e.evaluate(alive);
  CHECK((h.alarms & dds::kAlarmThrusterFault) != 0u);
  INFO(h.message);
  CHECK(h.message.find("motion estimate inconsistent") != std::string::npos);
  CHECK(h.message.find(fmt::format("{:.0f}% while settling", 100.0 * share)) != std::string::npos);
}
