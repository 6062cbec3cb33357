#pragma once
/// The offline run and the open-loop replay behind `auv-sim` (files in, files out).
#include <cstddef>
#include <iosfwd>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "auv/io/config.hpp"
#include "auv/io/run_folder.hpp"

namespace auv::sim {

/// Runs a scenario closed loop and writes the run folder (config.yaml, timeseries.csv, metrics.json,
/// and, with_recording, run.mcap with every topic a stack would publish).
io::RunSummary run_offline(const io::RunConfig& config, const std::string& out_dir, bool progress, bool with_recording = true);

/// The files a run writes step by step (timeseries.csv and, with_recording, run.mcap), on one thread:
/// what the offline run's writer thread does, apart so bench_offline can time it alone.
class RunFilesWriter {
 public:
  /// Creates DIR/timeseries.csv and (with_recording) DIR/run.mcap.
  RunFilesWriter(const io::RunConfig& config, const std::string& out_dir, bool with_recording);
  ~RunFilesWriter();
  /// Writes step k (0, 1, …): its CSV row and its recorded topics.
  void write(const StepRecord& rec, std::size_t k);
  /// Completes the files.
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A replay input that is refused (exit 2): the message names the file, the line and the reason.
class ReplayInputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Default bound on a replay's last time (s): 3.6e6 plant steps, about 0.7 GB of CSV at 1 kHz.
constexpr double kReplayDefaultMaxDurationS = 3600.0;
/// The largest bound --max-duration accepts (s): one day.
constexpr double kReplayMaxDurationS = 86400.0;

/// A replay's thrust table: row times (s, non-decreasing, first >= 0) and their thrusts (N).
struct ThrustTable {
  std::vector<double> times;  ///< s
  std::vector<Vec8> thrust;   ///< N, one per time
};

/// Reads a thrust table (the CSV replay_open_loop takes) from `in`; `file` names it in errors.
/// Throws ReplayInputError naming the file, line and reason; never anything else for any bytes.
ThrustTable parse_thrust_table(std::istream& in, const std::string& file,
                               double max_duration_s = kReplayDefaultMaxDurationS);

/// Drives the true plant of `config` open loop from its initial state with the thrust table in
/// thrust_csv (zero-order hold) and writes one state row per plant step to out_csv. thrust_csv is
/// a thrust table (header t,u1,…,u8) or a run folder's timeseries.csv (its t and cmd1..cmd8 are
/// used, found by header name); a row's last time may not exceed max_duration_s. Returns the
/// number of rows written; throws ReplayInputError naming the file, line and reason for refused
/// input, std::runtime_error for I/O failures.
long replay_open_loop(const io::RunConfig& config, const std::string& thrust_csv, const std::string& out_csv,
                      double max_duration_s = kReplayDefaultMaxDurationS);

}  // namespace auv::sim
