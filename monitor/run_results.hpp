#pragma once
/// The results of a recording: what the monitor writes at the stop, and what `auv-tap export`
/// writes from a run.mcap alone, by the same code.
#include <string>

#include "auv/io/config.hpp"
#include "recorder.hpp"

namespace auv::monitor {

/// Writes into dir, from what recorder holds: config.yaml (config with the faults as recorded and
/// the duration as run) and its calibration, timeseries.csv (the control steps joined by simulated
/// time) and metrics.json. Returns 0, or 1 after logging why (nothing complete, a write failed).
int write_run_results(const Recorder& recorder, const io::RunConfig& config, const std::string& dir);

}  // namespace auv::monitor
