#include "offline_run.hpp"

#include <atomic>
#include <cmath>
#include <exception>
#include <thread>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

namespace auv::sim {

io::RunSummary run_offline(const io::RunConfig& rc, const std::string& out_dir, bool progress) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw std::runtime_error(out_dir + ": cannot create the run folder: " + ec.message());
  io::write_text_file((fs::path(out_dir) / "config.yaml").string(), io::to_yaml(rc));

  const ScenarioConfig& c = rc.scenario;
  const auto steps = static_cast<std::size_t>(std::lround(c.duration_s * c.controller_rate_hz)) + 1;
  std::vector<io::TimeseriesRow> rows(steps);
  io::TimeseriesWriter csv((fs::path(out_dir) / "timeseries.csv").string());

  // The CSV is formatted on the second core while the loop runs: rows are written once, in
  // order, and only after `produced` says they are complete (release/acquire).
  std::atomic<std::size_t> produced{0};
  std::atomic<std::size_t> total{steps};
  std::exception_ptr writer_error;
  std::thread writer([&] {
    try {
      std::size_t done = 0;
      while (done < total.load(std::memory_order_acquire)) {
        const std::size_t ready = produced.load(std::memory_order_acquire);
        if (ready == done) {
          std::this_thread::yield();
          continue;
        }
        for (; done < ready; ++done) csv.write(rows[done]);
      }
      csv.close();
    } catch (...) {
      writer_error = std::current_exception();
    }
  });

  Simulation sim(c);
  double next_report = c.duration_s / 4.0;
  std::size_t bad_steps = 0;
  std::size_t k = 0;
  sim.run([&](const StepRecord& rec) {
    if (k >= steps) return;
    rows[k] = io::to_row(rec);
    produced.store(++k, std::memory_order_release);
    if (rec.control.status != ControlStatus::kOk) ++bad_steps;
    if (progress && rec.state.t >= next_report) {
      spdlog::info("progress: t = {:.0f} / {:.0f} s, max |η̃| = {:.4f}", rec.state.t, c.duration_s,
                   rec.control.eta_err.cwiseAbs().maxCoeff());
      next_report += c.duration_s / 4.0;
    }
  });
  total.store(k, std::memory_order_release);  // k == steps unless the loop ended early
  io::RunSummary summary = io::summarize_run(std::vector<io::TimeseriesRow>(rows.begin(), rows.begin() + static_cast<long>(k)), c);
  writer.join();
  if (writer_error) std::rethrow_exception(writer_error);
  if (bad_steps > 0) spdlog::warn("{} controller steps commanded zero thrust (non-finite or singular state)", bad_steps);
  io::write_text_file((fs::path(out_dir) / "metrics.json").string(), io::to_json(summary));
  return summary;
}

long replay_open_loop(const io::RunConfig& rc, const std::string& thrust_csv, const std::string& out_csv) {
  std::ifstream in(thrust_csv);
  if (!in) throw std::runtime_error(thrust_csv + ": cannot open");
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(thrust_csv + ": empty file");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != "t,u1,u2,u3,u4,u5,u6,u7,u8")
    throw std::runtime_error(thrust_csv + ":1: header must be t,u1,u2,u3,u4,u5,u6,u7,u8");
  std::vector<double> times;
  std::vector<Vec8> thrust;
  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    double v[9];
    int n = 0;
    const char* p = line.c_str();
    while (*p && n < 10) {
      char* end = nullptr;
      const double x = std::strtod(p, &end);
      if (end == p) throw std::runtime_error(fmt::format("{}:{}: not a number", thrust_csv, lineno));
      if (n < 9) v[n] = x;
      ++n;
      p = end;
      if (*p == ',') ++p;
    }
    if (n != 9) throw std::runtime_error(fmt::format("{}:{}: expected 9 columns, got {}", thrust_csv, lineno, n));
    for (double x : v)
      if (!std::isfinite(x)) throw std::runtime_error(fmt::format("{}:{}: non-finite value", thrust_csv, lineno));
    if (!times.empty() && v[0] < times.back())
      throw std::runtime_error(fmt::format("{}:{}: time goes backwards", thrust_csv, lineno));
    times.push_back(v[0]);
    Vec8 u;
    for (int i = 0; i < 8; ++i) u(i) = v[i + 1];
    thrust.push_back(u);
  }
  if (times.empty()) throw std::runtime_error(thrust_csv + ": no data rows");

  const ScenarioConfig& c = rc.scenario;
  PlantSimulator plant(true_plant_model(c), c.plant.initial, FaultSchedule{});
  const double h = 1.0 / c.plant_rate_hz;
  const long steps = std::lround(times.back() * c.plant_rate_hz);
  std::FILE* out = std::fopen(out_csv.c_str(), "w");
  if (!out) throw std::runtime_error(out_csv + ": cannot open for writing");
  std::string buf = "t,x,y,z,phi,theta,psi,u,v,w,p,q,r\n";
  std::size_t row = 0;
  bool held = false;
  for (long k = 0; k <= steps; ++k) {
    const VehicleState x = plant.state();
    io::append_csv_number(buf, static_cast<double>(k) * h, false);
    for (int i = 0; i < 6; ++i) io::append_csv_number(buf, x.eta(i));
    for (int i = 0; i < 6; ++i) io::append_csv_number(buf, x.nu(i));
    buf += '\n';
    if (k == steps) break;
    // Zero-order hold: the last row whose time is not after this step's start (zero before the first).
    const double t = static_cast<double>(k) * h;
    while (row < times.size() && times[row] <= t + 1e-9) {
      ++row;
      held = true;
    }
    plant.set_command(held ? thrust[row - 1] : Vec8::Zero());
    plant.step(h);
    if (buf.size() > (1u << 16)) {
      std::fwrite(buf.data(), 1, buf.size(), out);
      buf.clear();
    }
  }
  const bool ok = std::fwrite(buf.data(), 1, buf.size(), out) == buf.size();
  if (std::fclose(out) != 0 || !ok) throw std::runtime_error(out_csv + ": write failed");
  return steps + 1;
}

}  // namespace auv::sim
