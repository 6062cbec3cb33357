#pragma once
/// Where a monitor records within a run folder: a monitor that starts where an earlier one already
/// recorded (it was killed, or restarted) records a second segment beside it, never over it.
#include <string>

namespace auv::monitor {

/// The folder one monitor records into, and its place in the run.
struct RunSegment {
  std::string dir;  ///< out_dir itself for the first segment, else out_dir/segment-N
  int number = 1;   ///< 1, 2, 3, …
};

/// The folder of the topics' CSV files (auv-monitor --csv-topics, auv-tap export --csv).
inline constexpr const char* kTopicsDir = "topics";

/// Picks and claims the first segment of out_dir without a recording: out_dir when out_dir/run.mcap
/// does not exist, else the first out_dir/segment-N (N = 2, 3, …) without one. Claiming is creating
/// that run.mcap exclusively (atomic), so two monitors started together never share a segment.
/// Throws std::filesystem::filesystem_error when a folder cannot be created, std::runtime_error for the file.
RunSegment choose_segment_dir(const std::string& out_dir);

}  // namespace auv::monitor
