#include "offline_run.hpp"

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <cmath>
#include <exception>
#include <thread>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <optional>
#include <string_view>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "auv/dds/core_samples.hpp"
#include "auv/record/run_recording.hpp"

namespace auv::sim {
namespace {

/// Steps in flight between the loop and the writer thread (about 3 MB).
constexpr std::size_t kRingRows = 4096;
/// Rows the loop hands over before it wakes a sleeping writer: one wake-up per batch, not per row.
constexpr std::size_t kWakeRows = 256;
/// Steps per recording flush (one MCAP chunk each, about 10 s of simulated time).
constexpr std::size_t kStepsPerFlush = 1000;

/// The wall clock (ns), the recording's publish time.
std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// The run's recording: the samples each process of a stack would publish for one step, recorded
/// as the monitor records them (same channels, same builders), so offline and stack runs open alike.
class OfflineRecording {
 public:
  OfflineRecording(const io::RunConfig& rc, const std::string& path) : rc_(rc) {
    std::vector<record::RunAttachment> attachments;
    for (const io::RunConfigFile& f : io::run_config_files(rc)) attachments.push_back({f.name, "application/yaml", f.text});
    // Each chunk's CRC, zstd and write on a thread of the recording's own: the writer thread keeps the JSON and
    // the CSV (in bench_offline its CPU time fell from 215 to 131 ms a run, 2026-12-25).
    record::McapWriterOptions options = record::RunRecording::run_writer_options();
    options.background = true;
    mcap_.open(path, "auv-sim", attachments, options);
    const FaultSchedule& faults = rc.scenario.faults;
    for (int i = 0; i < faults.size(); ++i) {  // the fault service's timeline, event ids from 1
      dds::FaultSample f;
      f.vehicle_id = rc.stack.vehicle_id;
      f.event_id = i + 1;
      f.timeline_size = faults.size();
      f.event = faults.event(i);
      mcap_.write<auv_msgs_FaultCommand>(f, 0.0, wall_ns());
    }
  }
  /// Records step k (0, 1, …).
  void write(const StepRecord& rec, std::size_t k) {
    const std::int32_t vid = rc_.stack.vehicle_id;
    const std::uint64_t seq = k + 1;
    const double t = rec.state.t;
    const std::int64_t now = wall_ns();
    mcap_.write<auv_msgs_VehicleState>(
        dds::state_sample(rec.state, vid, seq, now, static_cast<std::uint32_t>(rc_.stack.state_source_id)), t, now);
    mcap_.write<auv_msgs_ThrusterCommand>(
        dds::command_sample(rec.control, rc_.scenario.controller.mode, vid, seq, seq, now), t, now);
    // What the plant emulator reports for the step (plant_node.cpp), the truth included when the state was noisy.
    const bool noisy = has_sensor_noise(rc_.scenario);
    mcap_.write<auv_msgs_ThrusterStatus>(
        dds::emulator_status_sample(vid, seq, t, rec.control.u, rec.applied, rec.effectiveness,
                                    noisy ? std::optional<VehicleState>(rec.truth) : std::nullopt, now),
        t, now);
    mcap_.write<auv_msgs_ControllerStatus>(dds::controller_status_sample(rec.control, {}, vid, seq, t), t, now);
    if (seq % kStepsPerFlush == 0) mcap_.end_chunk();
  }
  /// Completes the file.
  void close() { mcap_.close(); }

 private:
  const io::RunConfig& rc_;
  record::RunRecording mcap_;
};

}  // namespace

struct RunFilesWriter::Impl {
  Impl(const io::RunConfig& rc, const std::string& out_dir, bool with_recording)
      : csv((std::filesystem::path(out_dir) / "timeseries.csv").string()) {
    if (with_recording) recording.emplace(rc, (std::filesystem::path(out_dir) / record::kRunMcapFile).string());
  }
  io::TimeseriesWriter csv;
  std::optional<OfflineRecording> recording;
};

RunFilesWriter::RunFilesWriter(const io::RunConfig& rc, const std::string& out_dir, bool with_recording)
    : impl_(std::make_unique<Impl>(rc, out_dir, with_recording)) {}

RunFilesWriter::~RunFilesWriter() = default;

void RunFilesWriter::write(const StepRecord& rec, std::size_t k) {
  impl_->csv.write(io::to_row(rec));
  if (impl_->recording) impl_->recording->write(rec, k);
}

void RunFilesWriter::close() {
  impl_->csv.close();
  if (impl_->recording) impl_->recording->close();
}


io::RunSummary run_offline(const io::RunConfig& rc, const std::string& out_dir, bool progress, bool with_recording) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw std::runtime_error(out_dir + ": cannot create the run folder: " + ec.message());
  io::write_run_config(out_dir, rc);

  const ScenarioConfig& c = rc.scenario;
  RunFilesWriter files(rc, out_dir, with_recording);

  // The CSV and the recording are written on the second core while the loop runs. Rows pass through a ring of
  // kRingRows (memory does not grow with the run): each is written once, in order, only after
  // `produced` says it is complete, and its slot is reused only after `consumed` has passed it. The metrics are
  // accumulated on the loop's side. A side that finds nothing to do sleeps on `wake` instead of spinning, since the
  // recording's own thread needs the core too. The other side notifies only when it sees that side's flag set;
  // flags and counters are seq_cst, so of "set my flag, then check the counter" and "move the counter, then check
  // the flag", one always sees the other's store.
  std::vector<StepRecord> ring(kRingRows);
  std::atomic<std::size_t> produced{0}, consumed{0};
  std::atomic<bool> finished{false}, writer_failed{false}, loop_sleeps{false}, writer_sleeps{false};
  std::mutex wake_mutex;
  std::condition_variable wake;
  auto sleep_until = [&](std::atomic<bool>& flag, auto ready) {
    if (ready()) return;
    std::unique_lock<std::mutex> lock(wake_mutex);
    flag.store(true);
    wake.wait(lock, ready);
    flag.store(false);
  };
  auto wake_if = [&](const std::atomic<bool>& flag) {
    if (!flag.load()) return;
    { const std::lock_guard<std::mutex> lock(wake_mutex); }  // the sleeper is in wait(), or past its check
    wake.notify_all();
  };
  std::exception_ptr writer_error;
  std::thread writer([&] {
    try {
      std::size_t done = 0;
      for (;;) {
        sleep_until(writer_sleeps, [&] { return produced.load() - done >= kWakeRows || finished.load(); });
        const std::size_t ready = produced.load();
        if (ready == done) break;  // finished, and every row written
        for (; done < ready; ++done) files.write(ring[done % kRingRows], done);
        consumed.store(done);
        wake_if(loop_sleeps);
      }
      files.close();
    } catch (...) {
      writer_error = std::current_exception();
      writer_failed.store(true);
      wake_if(loop_sleeps);
    }
  });

  io::StepSummaryBuilder summary(c);
  double next_report = c.duration_s / 4.0;
  std::size_t bad_steps = 0;
  std::size_t k = 0;
  std::optional<Divergence> failure;
  try {
    Simulation sim(c);
    failure = sim.run([&](const StepRecord& rec) {
      summary.add(rec);
      sleep_until(loop_sleeps, [&] { return k - consumed.load() < kRingRows || writer_failed.load(); });
      if (writer_failed.load()) throw std::runtime_error("the CSV writer stopped");
      ring[k % kRingRows] = rec;
      produced.store(++k);
      if (k - consumed.load() >= kWakeRows) wake_if(writer_sleeps);
      if (rec.control.status != ControlStatus::kOk) ++bad_steps;
      if (progress && rec.state.t >= next_report) {
        spdlog::info("progress: t = {:.0f} / {:.0f} s, max |η̃| = {:.4f}", rec.state.t, c.duration_s,
                     rec.control.eta_err.cwiseAbs().maxCoeff());
        next_report += c.duration_s / 4.0;
      }
    });
  } catch (...) {
    finished.store(true);
    wake_if(writer_sleeps);
    writer.join();
    if (writer_error) std::rethrow_exception(writer_error);
    throw;
  }
  finished.store(true);
  wake_if(writer_sleeps);
  const io::RunSummary result = summary.finish();
  writer.join();
  if (writer_error) std::rethrow_exception(writer_error);
  if (bad_steps > 0) spdlog::warn("{} controller steps commanded zero thrust (non-finite or singular state)", bad_steps);
  if (failure)
    spdlog::error("run stopped: {} (timeseries.csv ends with that row; metrics.json has \"valid\": false)",
                  io::describe(*failure));
  io::write_text_file((fs::path(out_dir) / "metrics.json").string(), io::to_json(result));
  return result;
}

namespace {

/// Splits a CSV line at every comma (an empty field stays an empty field).
std::vector<std::string_view> split_csv(std::string_view line) {
  std::vector<std::string_view> f;
  for (std::size_t start = 0;;) {
    const std::size_t comma = line.find(',', start);
    f.push_back(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) return f;
    start = comma + 1;
  }
}

/// The columns of t and the eight thrusts: a thrust table's u1..u8, or a run folder's cmd1..cmd8.
std::array<std::size_t, 9> thrust_columns(const std::vector<std::string_view>& header, const std::string& file) {
  auto find = [&](const std::string& name) -> std::optional<std::size_t> {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    return std::nullopt;
  };
  for (const char* prefix : {"u", "cmd"}) {
    std::array<std::size_t, 9> col{};
    bool all = true;
    for (int i = 0; i < 9 && all; ++i) {
      const auto c = find(i == 0 ? std::string("t") : prefix + std::to_string(i));
      if (c) col[static_cast<std::size_t>(i)] = *c;
      all = c.has_value();
    }
    if (all) return col;
  }
  throw ReplayInputError(file + ":1: the header must name t and u1..u8 (a thrust table) or t and cmd1..cmd8 "
                         "(a run folder's timeseries.csv)");
}

}  // namespace

ThrustTable parse_thrust_table(std::istream& in, const std::string& thrust_csv, double max_duration_s) {
  std::string header_line;
  if (!std::getline(in, header_line)) throw ReplayInputError(thrust_csv + ": empty file");
  if (!header_line.empty() && header_line.back() == '\r') header_line.pop_back();
  const std::vector<std::string_view> header = split_csv(header_line);
  const std::array<std::size_t, 9> col = thrust_columns(header, thrust_csv);
  std::vector<double> times;
  std::vector<Vec8> thrust;
  std::string line;
  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    auto fail = [&](const std::string& why) {
      return ReplayInputError(fmt::format("{}:{}: {}", thrust_csv, lineno, why));
    };
    const std::vector<std::string_view> f = split_csv(line);
    for (std::size_t i = 0; i < f.size(); ++i)
      if (f[i].empty()) throw fail(fmt::format("column {} is empty (a trailing or doubled comma?)", i + 1));
    if (f.size() != header.size())
      throw fail(fmt::format("expected {} columns (as the header), got {}", header.size(), f.size()));
    double v[9];
    for (std::size_t i = 0; i < 9; ++i) {
      const std::string field(f[col[i]]);
      char* end = nullptr;
      v[i] = std::strtod(field.c_str(), &end);
      if (field.empty() || end != field.c_str() + field.size())
        throw fail(fmt::format("column {} ({}): not a number: '{}'", col[i] + 1, header[col[i]], field));
      if (!std::isfinite(v[i])) throw fail(fmt::format("column {} ({}): non-finite value", col[i] + 1, header[col[i]]));
    }
    if (times.empty() && v[0] < 0.0) throw fail(fmt::format("the first time must be >= 0 s, got {}", v[0]));
    if (!times.empty() && v[0] < times.back()) throw fail("time goes backwards");
    if (v[0] > max_duration_s)
      throw fail(fmt::format("time {} s is beyond the replay limit of {} s (--max-duration, at most {} s)", v[0],
                             max_duration_s, kReplayMaxDurationS));
    times.push_back(v[0]);
    Vec8 u;
    for (int i = 0; i < 8; ++i) u(i) = v[i + 1];
    thrust.push_back(u);
  }
  if (times.empty()) throw ReplayInputError(thrust_csv + ": no data rows");
  return ThrustTable{std::move(times), std::move(thrust)};
}

long replay_open_loop(const io::RunConfig& rc, const std::string& thrust_csv, const std::string& out_csv,
                      double max_duration_s) {
  std::ifstream in(thrust_csv);
  if (!in) throw ReplayInputError(thrust_csv + ": cannot open");
  const ThrustTable table = parse_thrust_table(in, thrust_csv, max_duration_s);
  const std::vector<double>& times = table.times;
  const std::vector<Vec8>& thrust = table.thrust;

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
