#include "sweep.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <thread>
#include <tuple>

#include <fmt/format.h>

#include "auv/core/simulation.hpp"

namespace auv::sim {

std::vector<SweepCase> expand(const SweepGrid& grid) {
  std::vector<ControllerMode> controllers = grid.controllers;
  if (controllers.empty())
    for (const auto& n : enum_names(ControllerMode{})) controllers.push_back(n.value);
  std::vector<SweepCase> out;
  for (const std::string& sc : grid.scenarios)
    for (ControllerMode m : controllers)
      for (AllocationStrategy a : grid.allocations)
        for (Ftc ftc : grid.ftc)
          for (std::size_t l = 0; l < std::max<std::size_t>(1, grid.lags_s.size()); ++l)
            for (std::uint64_t seed : grid.seeds) {
              std::optional<double> lag;
              if (!grid.lags_s.empty()) lag = grid.lags_s[l];
              out.push_back({sc, m, a, ftc, lag, seed, grid.sensor_noise});
            }
  return out;
}

io::RunConfig case_config(const SweepCase& c, const std::optional<double>& duration_s) {
  io::RunConfig rc = io::load_run_config(c.scenario);
  ScenarioConfig& s = rc.scenario;
  s.controller.mode = c.controller;
  s.allocation = c.allocation;
  s.controller.active_allocation = c.ftc != Ftc::kPassive;
  s.fdi.enabled = c.ftc == Ftc::kMotion;
  s.controller.seed = c.seed;
  s.plant.sensor_noise.seed = c.seed;
  if (c.sensor_noise) s.plant.sensor_noise.stddev = *c.sensor_noise;
  // The case's lag replaces the scenario's; a lag turns the emulated response on (its other effects as configured).
  if (c.lag_s) {
    s.plant.thruster_response.lag_s = *c.lag_s;
    if (*c.lag_s > 0.0) s.plant.thruster_response.enabled = true;
  }
  if (duration_s) s.duration_s = *duration_s;
  io::validate(rc, c.scenario + " (sweep case)");
  return rc;
}

namespace {

SweepResult run_case(const SweepCase& c, const std::optional<double>& duration_s) {
  SweepResult r;
  r.run = c;
  const auto t0 = std::chrono::steady_clock::now();
  io::RunConfig rc;
  try {
    rc = case_config(c, duration_s);
  } catch (const io::ConfigError& e) {
    r.skipped = e.what();
    return r;
  }
  const ThrusterResponseParams& response = rc.scenario.plant.thruster_response;
  r.lag_s = response.enabled ? response.lag_s : 0.0;
  r.sensor_noise = rc.scenario.plant.sensor_noise.stddev;
  io::StepSummaryBuilder summary(rc.scenario);
  Simulation sim(rc.scenario);
  (void)sim.run([&](const StepRecord& rec) { summary.add(rec); });
  r.summary = summary.finish();
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::string num(const std::optional<double>& v) { return v ? fmt::format("{:.6g}", *v) : std::string("null"); }

/// "median [min, max]" of the present values, with "never k/n" when some are absent.
std::string spread(const std::vector<std::optional<double>>& values, double scale, const char* unit) {
  std::vector<double> present;
  for (const auto& v : values)
    if (v) present.push_back(*v * scale);
  const std::size_t absent = values.size() - present.size();
  std::string out;
  if (!present.empty()) {
    const auto [lo, hi] = std::minmax_element(present.begin(), present.end());
    out = present.size() == 1 ? fmt::format("{:.3g}{}", present[0], unit)
                              : fmt::format("{:.3g}{} [{:.3g}, {:.3g}]", *median(present), unit, *lo, *hi);
  }
  if (absent > 0) out += fmt::format("{}never {}/{}", out.empty() ? "" : ", ", absent, values.size());
  return out;
}

/// The paper's own figure for a scenario (spec §5), beside ours.
const char* paper_figure(const std::string& scenario) {
  if (scenario == "fault1") return "recovery ≤ 15 s";
  if (scenario == "fault2") return "band held ≈ 95 s";
  return "—";
}

}  // namespace

std::optional<double> median(std::vector<double> v) {
  if (v.empty()) return std::nullopt;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::vector<SweepResult> run_sweep(const SweepGrid& grid, int jobs,
                                   const std::function<void(std::size_t, std::size_t)>& on_done) {
  const std::vector<SweepCase> cases = expand(grid);
  std::vector<SweepResult> results(cases.size());
  std::atomic<std::size_t> next{0};
  std::size_t done = 0;
  std::mutex m;
  std::exception_ptr error;
  auto worker = [&] {
    for (std::size_t k; (k = next.fetch_add(1)) < cases.size();) {
      try {
        results[k] = run_case(cases[k], grid.duration_s);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(m);
        if (!error) error = std::current_exception();
        next = cases.size();  // stop handing out cases
        return;
      }
      const std::lock_guard<std::mutex> lock(m);
      ++done;
      if (on_done) on_done(done, cases.size());
    }
  };
  std::vector<std::thread> threads;
  for (int j = 0; j < std::max(1, jobs); ++j) threads.emplace_back(worker);
  for (std::thread& t : threads) t.join();
  if (error) std::rethrow_exception(error);
  return results;
}

namespace {

/// One of sweep.csv's figures of a run that was not skipped (null when it does not exist).
struct MetricColumn {
  const char* name;
  std::optional<double> (*get)(const io::RunSummary&);
};

/// sweep.csv's figures between `valid` and `wall_s`, each named once: the header and every row come from here.
const std::array kMetricColumns{
    MetricColumn{"settle_time_s", [](const io::RunSummary& s) { return s.metrics.settle_time_s; }},
    MetricColumn{"hold_until_s", [](const io::RunSummary& s) { return s.metrics.hold_until_s; }},
    MetricColumn{"recovery_time_s", [](const io::RunSummary& s) { return s.metrics.recovery_time_s; }},
    MetricColumn{"pose_recovery_time_s", [](const io::RunSummary& s) { return s.metrics.pose_recovery_time_s; }},
    MetricColumn{"rms_position_error_m",
                 [](const io::RunSummary& s) -> std::optional<double> { return s.metrics.rms_position_error_m; }},
    MetricColumn{"rms_attitude_error_rad",
                 [](const io::RunSummary& s) -> std::optional<double> { return s.metrics.rms_attitude_error_rad; }},
    MetricColumn{"saturation_fraction",
                 [](const io::RunSummary& s) -> std::optional<double> { return s.metrics.saturation_fraction; }},
    MetricColumn{"fdi_detection_time_s",
                 [](const io::RunSummary& s) { return s.fdi ? s.fdi->detection_time_s : std::nullopt; }},
    MetricColumn{"fdi_isolation_time_s",
                 [](const io::RunSummary& s) { return s.fdi ? s.fdi->isolation_time_s : std::nullopt; }},
    MetricColumn{"fdi_isolation_tight_time_s",
                 [](const io::RunSummary& s) { return s.fdi ? s.fdi->isolation_tight_time_s : std::nullopt; }},
    MetricColumn{"fdi_max_error_after_onset",
                 [](const io::RunSummary& s) { return s.fdi ? s.fdi->max_error_after_onset : std::nullopt; }},
};

}  // namespace

std::string sweep_csv(const std::vector<SweepResult>& results) {
  std::string out = "scenario,controller,allocation,ftc,lag_s,sensor_noise,seed,valid,";
  for (const MetricColumn& col : kMetricColumns) out += std::string(col.name) + ",";
  out += "wall_s,skipped\n";
  for (const SweepResult& r : results) {
    const SweepCase& c = r.run;
    out += fmt::format("{},{},{},{},{},{},{},", c.scenario, to_string(c.controller), to_string(c.allocation),
                       enum_name(c.ftc), r.summary ? fmt::format("{:g}", r.lag_s) : num(c.lag_s),
                       r.summary ? fmt::format("{:g}", r.sensor_noise) : num(c.sensor_noise), c.seed);
    if (r.summary) {
      out += r.summary->failure ? "0," : "1,";
      for (const MetricColumn& col : kMetricColumns) out += num(col.get(*r.summary)) + ",";
      out += fmt::format("{:.3f},\n", r.wall_s);
    } else {
      std::string why = r.skipped;
      std::replace(why.begin(), why.end(), ',', ';');
      std::replace(why.begin(), why.end(), '\n', ' ');
      out += "0,";
      for (std::size_t k = 0; k < kMetricColumns.size(); ++k) out += "null,";
      out += "0," + why + "\n";
    }
  }
  return out;
}

std::string sweep_markdown(const std::vector<SweepResult>& results) {
  using Key = std::tuple<std::string, std::string, std::string, std::string, double, double>;
  std::vector<Key> order;
  std::map<Key, std::vector<const SweepResult*>> groups;
  std::size_t skipped = 0, runs = 0;
  for (const SweepResult& r : results) {
    if (!r.summary) {
      ++skipped;
      continue;
    }
    ++runs;
    const SweepCase& c = r.run;
    const Key k{c.scenario, to_string(c.controller), to_string(c.allocation), enum_name(c.ftc), r.lag_s,
                r.sensor_noise};
    if (groups.find(k) == groups.end()) order.push_back(k);
    groups[k].push_back(&r);
  }
  std::string out = fmt::format(
      "# Sweep: {} runs ({} combinations the configuration refuses skipped)\n\n"
      "Median [min, max] over the seeds (RBF initial weights and sensor noise); \"never k/n\": k of the n seeds "
      "never reached it. Recovery and the pose band as spec §5 (ε = 0.01); pose recovery: the pose band alone "
      "(under sensor noise the velocity band breaks). FTC: passive, active (Ê from telemetry) or fdi (Ê from "
      "motion, with its isolation time: all eight within ±0.05).\n\n"
      "| scenario | controller | allocation | FTC | thrust lag | sensor noise | recovery after fault | pose recovery | "
      "band held until | RMS position | RMS attitude | FDI isolation | diverged | paper |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
      runs, skipped);
  for (const Key& k : order) {
    std::vector<std::optional<double>> rec, pose_rec, hold, pos, att, iso;
    std::size_t diverged = 0;
    for (const SweepResult* r : groups[k]) {
      const RunMetrics& m = r->summary->metrics;
      rec.push_back(m.recovery_time_s);
      pose_rec.push_back(m.pose_recovery_time_s);
      if (r->summary->fdi) iso.push_back(r->summary->fdi->isolation_time_s);
      hold.push_back(m.hold_until_s);
      pos.push_back(m.rms_position_error_m);
      att.push_back(m.rms_attitude_error_rad);
      if (r->summary->failure) ++diverged;
    }
    const bool faulted = groups[k].front()->summary->fault_onset_s.has_value();
    out += fmt::format("| {} | {} | {} | {} | {:g} s | {:g} | {} | {} | {} | {} | {} | {} | {}/{} | {} |\n",
                       std::get<0>(k), std::get<1>(k), std::get<2>(k), std::get<3>(k), std::get<4>(k), std::get<5>(k),
                       faulted ? spread(rec, 1.0, " s") : std::string("—"),
                       faulted ? spread(pose_rec, 1.0, " s") : std::string("—"), spread(hold, 1.0, " s"),
                       spread(pos, 1e3, " mm"), spread(att, 1e3, " mrad"),
                       faulted && !iso.empty() ? spread(iso, 1.0, " s") : std::string("—"), diverged,
                       groups[k].size(), paper_figure(std::get<0>(k)));
  }
  return out;
}

}  // namespace auv::sim
