#pragma once
/// auv-tap's file commands: what a run's recording (run.mcap) holds, and its exports (the topics'
/// CSV files, a whole run folder with timeseries.csv and metrics.json), from the file alone.
#include <cstdio>
#include <string>

namespace auv::tap {

/// Exit status of a recording that was damaged: what could be recovered was used, and said so.
inline constexpr int kExitDamaged = 4;

/// What to export from a recording.
struct ExportOptions {
  std::string csv_dir;     ///< topics/*.csv into this folder ("" : none)
  std::string run_folder;  ///< config.yaml, timeseries.csv, metrics.json into this folder ("" : none)
};

/// Prints what path holds (channels, messages, time span, attachments, damage) to out. Returns 0 for
/// a complete file, kExitDamaged for a damaged one, 2 when it is not a run's recording.
int info(const std::string& path, std::FILE* out);
/// Exports path as options say. Returns 0, kExitDamaged when the file was damaged (the exports hold
/// what was recovered), 1 when writing failed, 2 when it is not a run's recording.
int export_recording(const std::string& path, const ExportOptions& options);

}  // namespace auv::tap
