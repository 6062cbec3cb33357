#pragma once
/// The offline run and the open-loop replay behind `auv-sim` (files in, files out).
#include <string>

#include "auv/io/config.hpp"
#include "auv/io/run_folder.hpp"

namespace auv::sim {

/// Runs a scenario closed loop and writes the run folder (config.yaml, timeseries.csv, metrics.json).
io::RunSummary run_offline(const io::RunConfig& config, const std::string& out_dir, bool progress);

/// Drives the true plant of `config` open loop from its initial state with the thrust table in
/// thrust_csv (t,u1..u8; zero-order hold) and writes one state row per plant step to out_csv.
/// Returns the number of rows written; throws std::runtime_error naming the file and line.
long replay_open_loop(const io::RunConfig& config, const std::string& thrust_csv, const std::string& out_csv);

}  // namespace auv::sim
