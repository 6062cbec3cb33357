#pragma once
/// Records every topic of a run and joins the samples into the run folder's timeseries rows.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "auv/dds/conversion.hpp"
#include "auv/io/run_folder.hpp"

namespace auv::monitor {

/// Everything the monitor received (and published), in arrival order per topic, kept in memory for
/// the join at the end and, once stream_topics() was called, appended to topics/*.csv at each flush().
class Recorder {
 public:
  Recorder() = default;
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;
  ~Recorder();

  /// Keeps one sample of each topic.
  void add(const dds::StateSample& s);
  void add(const dds::CommandSample& s);            ///< see add(StateSample)
  void add(const dds::ThrusterStatusSample& s);     ///< see add(StateSample)
  void add(const dds::ControllerStatusSample& s);   ///< see add(StateSample)
  void add(const dds::FaultSample& s);              ///< see add(StateSample)
  void add(const dds::HealthSample& s);             ///< the monitor's own verdicts

  /// The fault events received, by event_id (the timeline the plant was given).
  FaultSchedule fault_schedule() const;
  /// Joins controller status, state and thruster status by simulated time (one row per control
  /// step). Rows lacking a part are skipped and counted in *incomplete.
  std::vector<io::TimeseriesRow> rows(const ReferenceParams& reference, std::size_t* incomplete = nullptr) const;
  /// Creates dir, writes each topic's <topic>.csv with its header and every sample so far (a file
  /// already there is replaced), and keeps the files open: from then on flush() appends.
  /// Throws std::runtime_error naming the file when one cannot be written.
  void stream_topics(const std::string& dir);
  /// Appends the samples received since the last flush to their files in whole lines, one write()
  /// per file, so a SIGKILL of this process leaves every file complete up to here. A fault event is
  /// appended when first received and again when its content changes. Nothing before stream_topics().
  /// Throws std::runtime_error naming the file on a write error.
  void flush();
  /// Samples received per topic, for the log.
  std::string summary() const;

 private:
  std::vector<dds::StateSample> states_;
  std::vector<dds::CommandSample> commands_;
  std::vector<dds::ThrusterStatusSample> thruster_;
  std::vector<dds::ControllerStatusSample> controller_;
  std::map<int, dds::FaultSample> faults_;
  std::vector<dds::HealthSample> health_;

  /// One topic file open for appending: its descriptor and how many samples it already holds.
  struct Stream {
    std::string path;
    int fd = -1;
    std::size_t written = 0;
  };
  /// Appends text to s (all of it, or throws).
  static void append(Stream& s, const std::string& text);
  template <class Msg, class Samples>
  void flush_topic(Stream& s, const Samples& samples);
  template <class Msg, class Samples>
  void open_topic(Stream& s, const std::string& dir, const Samples& samples);
  Stream state_file_, command_file_, thruster_file_, controller_file_, fault_file_, health_file_;
  std::map<int, std::string> fault_rows_written_;  // event_id -> the row last appended for it
  bool streaming_ = false;
};

/// The join key of a simulated time: microseconds, exact for the plant's grid.
std::int64_t time_key(double sim_time_s);

}  // namespace auv::monitor
