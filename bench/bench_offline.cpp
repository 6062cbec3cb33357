// The whole offline fault1 run (simulation, metrics, physical limits, run-folder files: with and
// without run.mcap), the simulation alone, and the files alone (written on one thread from the
// run's steps held in memory, as the writer thread does), printed as real-time factors. The files
// alone is the figure to watch on a loaded machine: its CPU time does not depend on the other core. The runs
// with several threads report the process's CPU time (every thread's), the work a schedule must fit on the cores.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <vector>

#include <spdlog/spdlog.h>

#include "offline_run.hpp"

namespace {

/// With and without run.mcap, timed against wall time, with the process's CPU time (every thread's).
void recording_both_ways(benchmark::internal::Benchmark* b) {
  b->ArgName("recording")->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->MinTime(2.0)->MeasureProcessCPUTime();
  b->UseRealTime();
}

void BM_OfflineFault1(benchmark::State& st) {
  const bool record = st.range(0) != 0;
  spdlog::set_level(spdlog::level::warn);
  const auv::io::RunConfig rc = auv::io::load_run_config("fault1");
  const std::string dir = (std::filesystem::temp_directory_path() / "auv_bench_offline").string();
  double simulated = 0.0;
  for (auto _ : st) {
    auv::io::RunSummary s = auv::sim::run_offline(rc, dir, false, record);
    benchmark::DoNotOptimize(s);
    simulated += rc.scenario.duration_s;
  }
  st.counters["realtime_factor"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_OfflineFault1)->Apply(recording_both_ways);

void BM_SimulationOnly(benchmark::State& st) {
  const auv::io::RunConfig rc = auv::io::load_run_config("fault1");
  double simulated = 0.0;
  for (auto _ : st) {
    auv::Simulation sim(rc.scenario);
    double acc = 0.0;
    sim.run([&](const auv::StepRecord& r) { acc += r.control.u(0); });
    benchmark::DoNotOptimize(acc);
    simulated += rc.scenario.duration_s;
  }
  st.counters["realtime_factor"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimulationOnly)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_FilesOnly(benchmark::State& st) {
  const bool record = st.range(0) != 0;
  const auv::io::RunConfig rc = auv::io::load_run_config("fault1");
  std::vector<auv::StepRecord> steps;
  auv::Simulation(rc.scenario).run([&](const auv::StepRecord& r) { steps.push_back(r); });
  const std::string dir = (std::filesystem::temp_directory_path() / "auv_bench_files").string();
  std::filesystem::create_directories(dir);
  double simulated = 0.0;
  for (auto _ : st) {
    auv::sim::RunFilesWriter files(rc, dir, record);
    for (std::size_t k = 0; k < steps.size(); ++k) files.write(steps[k], k);
    files.close();
    simulated += rc.scenario.duration_s;
  }
  st.counters["realtime_factor"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_FilesOnly)->Apply(recording_both_ways);

}  // namespace

BENCHMARK_MAIN();
