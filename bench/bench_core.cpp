// Google Benchmark: one controller step, one plant step, one min-max allocation (spec targets:
// controller step ≤ 2 µs median, plant step ≤ 300 ns on the project's 2-core machine), and one update of the
// motion estimator, which --active --fdi runs on the controller's control thread after each step.
#include <benchmark/benchmark.h>

#include "auv/core/allocation.hpp"
#include <utility>
#include <vector>

#include "auv/core/controller.hpp"
#include "auv/core/motion_fdi.hpp"
#include "auv/core/plant.hpp"
#include "auv/core/scenario.hpp"
#include "auv/core/simulation.hpp"

namespace {

auv::ScenarioConfig paper_config() { return auv::ScenarioConfig{}; }

/// Steps the paper's controller along its reference, setup(ctl) once and each(ctl, k) before step k.
template <class Setup, class Each>
void controller_steps(benchmark::State& st, Setup setup, Each each) {
  const auv::ScenarioConfig c = paper_config();
  auv::ApismController ctl(auv::nominal_model(c), auv::thruster_matrix(c), auv::controller_params(c));
  setup(ctl);
  auv::VehicleState x = c.plant.initial;
  double t = 0.0;
  long k = 0;
  for (auto _ : st) {
    each(ctl, k++);
    const auv::ReferenceSample ref = auv::sample_reference(c.reference, t);
    x.t = t;
    auv::ControlOutput out = ctl.step(0.01, x, ref);
    benchmark::DoNotOptimize(out);
    t += 0.01;
    if (t > 100.0) { t = 0.0; ctl.reset(); }
  }
}

void BM_ControllerStep(benchmark::State& st) {
  controller_steps(st, [](auv::ApismController&) {}, [](auv::ApismController&, long) {});
}
BENCHMARK(BM_ControllerStep);

void BM_ControllerStepMinMax(benchmark::State& st) {
  controller_steps(
      st, [](auv::ApismController& ctl) { ctl.allocator().set_strategy(auv::AllocationStrategy::kMinMax); },
      [](auv::ApismController&, long) {});
}
BENCHMARK(BM_ControllerStepMinMax);

void BM_ControllerStepMovingEstimate(benchmark::State& st) {
  // Active FTC while the motion estimate learns: a new ê every step, so the allocation is refactorised every step.
  auv::Vec8 e_hat = auv::Vec8::Ones();
  controller_steps(st, [](auv::ApismController&) {}, [&](auv::ApismController& ctl, long k) {
    e_hat(0) = e_hat(2) = 0.85 + 0.01 * static_cast<double>(k % 2);
    ctl.set_effectiveness_estimate(e_hat);
  });
}
BENCHMARK(BM_ControllerStepMovingEstimate);

void BM_PlantStep(benchmark::State& st) {
  const auv::ScenarioConfig c = paper_config();
  auv::PlantSimulator plant(auv::true_plant_model(c), c.plant.initial, auv::FaultSchedule{});
  auv::Vec8 u;
  u << 20, -10, 5, 15, 40, 38, 41, 39;
  plant.set_command(u);
  long k = 0;
  for (auto _ : st) {
    plant.step(0.001);
    benchmark::DoNotOptimize(plant.state().eta);
    if (++k == 100000) {
      st.PauseTiming();
      plant = auv::PlantSimulator(auv::true_plant_model(c), c.plant.initial, auv::FaultSchedule{});
      plant.set_command(u);
      k = 0;
      st.ResumeTiming();
    }
  }
}
BENCHMARK(BM_PlantStep);

void BM_Rk4Only(benchmark::State& st) {
  const auv::ScenarioConfig c = paper_config();
  const auv::PlantModel m = auv::true_plant_model(c);
  auv::Vec12 x;
  x << c.plant.initial.eta, c.plant.initial.nu;
  auv::Vec6 tau;
  tau << 1, 2, 130, 0.5, 0.2, 0.1;
  double t = 0;
  for (auto _ : st) {
    auv::Vec12 y = auv::rk4_step(m, x, tau, t, 0.001);
    benchmark::DoNotOptimize(y);
    t += 0.001;
  }
}
BENCHMARK(BM_Rk4Only);

void BM_MinMaxAllocate(benchmark::State& st) {
  const auv::ScenarioConfig c = paper_config();
  const auv::Allocator a(auv::thruster_matrix(c), auv::AllocationStrategy::kMinMax);
  auv::Vec6 tau;
  tau << 30, -20, 125, 3, -2, 5;
  for (auto _ : st) {
    auv::Vec8 u = a.allocate(tau);
    benchmark::DoNotOptimize(u);
    tau(0) += 1e-9;
  }
}
BENCHMARK(BM_MinMaxAllocate);

void BM_MotionFdiUpdate(benchmark::State& st) {
  // What the estimator is fed in a fault1 run with --fdi and 1e-3 sensor noise: 40 s of measured states and
  // commands, the fault at 20 s (so the learning window's updates are among them), replayed from the start.
  auv::ScenarioConfig c = paper_config();
  c.faults.clear();
  for (const int thruster : {1, 3}) {  // fault1: T1 and T3 at 0.83
    auv::FaultEvent e;
    e.thruster = thruster;
    e.value = 0.83;
    e.start_s = 20.0;
    (void)c.faults.add(e);
  }
  c.duration_s = 40.0;
  c.plant.sensor_noise.stddev = 1e-3;
  c.fdi.enabled = true;
  std::vector<std::pair<auv::VehicleState, auv::Vec8>> steps;
  auv::Simulation sim(c);
  (void)sim.run([&](const auv::StepRecord& r) { steps.emplace_back(r.state, r.control.u); });
  const double dt = 1.0 / c.controller_rate_hz;
  auto make = [&] { return auv::MotionFdi(auv::nominal_model(c), auv::thruster_matrix(c), auv::motion_fdi_params(c)); };
  auv::MotionFdi fdi = make();
  std::size_t k = 0;
  for (auto _ : st) {
    fdi.update(steps[k].first, steps[k].second, dt);
    benchmark::DoNotOptimize(fdi.estimate().effectiveness);
    if (++k == steps.size()) {
      st.PauseTiming();
      fdi = make();
      k = 0;
      st.ResumeTiming();
    }
  }
  st.counters["states"] = auv::MotionFdi::kStates;
}
BENCHMARK(BM_MotionFdiUpdate);

}  // namespace

BENCHMARK_MAIN();
