#pragma once
/// Records every topic of a run and joins the samples into the run folder's timeseries rows.
#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <vector>

#include "auv/dds/conversion.hpp"
#include "auv/io/run_folder.hpp"
#include "auv/record/run_recording.hpp"

namespace auv::monitor {

/// Everything the monitor received (and published), in arrival order per topic, held until a flush()
/// appends it to the run's recording (run.mcap, once record() was called) and to topics/*.csv (once
/// stream_topics() was called), then let go: memory stays bounded whatever the run's length. With
/// neither sink open every sample is held, so a later record() or stream_topics() still gets it.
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
  /// Creates dir, writes each topic's <topic>.csv with its header and every sample held (a file
  /// already there is replaced), and keeps the files open: from then on flush() appends.
  /// Throws std::runtime_error naming the file when one cannot be written.
  void stream_topics(const std::string& dir);
  /// Creates the recording at path (attachments: the run's config files) and writes every sample
  /// held; from then on flush() appends to it and finish() completes it. Throws std::runtime_error.
  void record(const std::string& path, const std::vector<record::RunAttachment>& attachments);
  /// Appends the samples received since the last flush to the recording (one MCAP chunk) and to
  /// the topic files (whole lines, one write() per file), so a SIGKILL of this process leaves
  /// everything up to here readable. A fault event is appended when first received and again when
  /// its content changes. Then every sample each open sink has is let go. Throws std::runtime_error
  /// naming the file on a write error (what did not reach a sink is held for the next flush).
  void flush();
  /// flush(), then completes the recording (its summary and footer). Throws std::runtime_error.
  void finish();
  /// Bytes in the recording so far (0 without one).
  std::uint64_t recording_bytes() const { return mcap_.bytes_written(); }
  /// Wall time spent so far writing the recording (encoding, compressing, writing), ns.
  std::int64_t recording_ns() const { return recording_ns_; }
  /// Wall time spent so far writing topics/*.csv, ns.
  std::int64_t csv_ns() const { return csv_ns_; }
  /// Samples held now (not yet in every open sink), all topics together.
  std::size_t held() const;
  /// Samples received per topic, for the log.
  std::string summary() const;

  /// State seqs whose simulated time is kept for the commands answering them (a command's moment).
  static constexpr std::size_t kStateTimes = 4096;

 private:
  /// Appends the samples since the last flush to the recording.
  void flush_recording();
  /// flush() without letting go.
  void flush_sinks();
  /// Lets go of every sample each open sink has.
  void compact();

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
  // The recording: what it holds so far, and the simulated time of each message's moment.
  record::RunRecording mcap_;
  struct Recorded {
    std::size_t states = 0, commands = 0, thruster = 0, controller = 0, health = 0;
  } recorded_;
  std::map<int, std::string> fault_json_recorded_;  // event_id -> the JSON last recorded for it
  std::map<std::uint64_t, double> state_time_;      // state seq -> its simulated time (a command's moment)
  std::deque<std::uint64_t> state_time_order_;      // those seqs, oldest first (the kStateTimes newest kept)
  struct Received {
    std::uint64_t states = 0, commands = 0, thruster = 0, controller = 0, health = 0;
  } received_;
  std::vector<double> health_time_;                 // the newest simulated time when each health sample came
  double last_sim_time_ = 0.0;                      // newest simulated time received
  std::int64_t recording_ns_ = 0, csv_ns_ = 0;      // the cost of each sink (the log's figures)
};

/// The join key of a simulated time: microseconds, exact for the plant's grid.
std::int64_t time_key(double sim_time_s);

}  // namespace auv::monitor
