#pragma once
/// A run's topics in one MCAP file (DIR/run.mcap): one channel per topic, JSON messages with a JSON
/// Schema per channel (both from the one description of each IDL type), each message stamped with
/// simulated time (log_time) and wall time (publish_time), the run's config.yaml (and calibration)
/// attached, so the file alone gives back the topics, the timeseries and the metrics. The monitor
/// (stack runs) and auv-sim run (offline) write it alike; auv-live advertises the same channels.
#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "auv/dds/msg_json.hpp"
#include "auv/record/mcap.hpp"

namespace auv::record {

/// The recorded topics, in channel order (channel id = index).
using RunTopics = std::tuple<auv_msgs_VehicleState, auv_msgs_ThrusterCommand, auv_msgs_ThrusterStatus,
                             auv_msgs_ControllerStatus, auv_msgs_FaultCommand, auv_msgs_HealthStatus>;
/// How many topics a run records.
inline constexpr std::size_t kRunTopicCount = std::tuple_size_v<RunTopics>;
/// The file name of a run's recording inside its folder.
inline constexpr const char* kRunMcapFile = "run.mcap";
/// The MCAP header profile of a run's recording.
inline constexpr const char* kRunProfile = "auv-ftc";
/// zstd level of a run's chunks: level 1 compresses a run's JSON to about the same size as level 3
/// at twice the speed, and the offline run waits on its writer thread.
inline constexpr int kRunZstdLevel = 1;
/// Message and schema encodings of every channel.
inline constexpr const char* kMessageEncoding = "json";
inline constexpr const char* kSchemaEncoding = "jsonschema";  ///< see kMessageEncoding

/// The channel index of Msg within RunTopics.
template <class Msg, std::size_t I = 0>
constexpr std::size_t topic_index() {
  static_assert(I < kRunTopicCount, "not a recorded topic");
  if constexpr (std::is_same_v<std::tuple_element_t<I, RunTopics>, Msg>) return I;
  else return topic_index<Msg, I + 1>();
}

/// Calls fn(Msg{}, index) for every recorded topic, in channel order.
template <class F>
void for_each_run_topic(F&& fn) {
  std::apply([&](auto... m) {
    std::size_t i = 0;
    (fn(m, i++), ...);
  }, RunTopics{});
}

/// One channel of a run: topic, schema name and JSON Schema text (from the description).
struct RunChannel {
  std::uint16_t id = 0;      ///< channel id (its RunTopics index)
  std::string topic;         ///< DDS topic name, e.g. "auv_VehicleState"
  std::string schema_name;   ///< e.g. "auv_msgs::VehicleState"
  std::string schema;        ///< JSON Schema text
};
/// Every channel of a run, in channel order.
std::vector<RunChannel> run_channels();

/// A file attached to a recording (config.yaml, calibration.yaml).
struct RunAttachment {
  std::string name;        ///< file name in the run folder
  std::string media_type;  ///< e.g. "application/yaml"
  std::string data;        ///< its text
};

/// Writes DIR/run.mcap as the run goes. Not thread-safe. Errors throw std::runtime_error naming the file.
class RunRecording {
 public:
  /// Creates path, writes the channels, the attachments and metadata {"source": source}.
  void open(const std::string& path, const std::string& source, const std::vector<RunAttachment>& attachments,
            const McapWriterOptions& options = run_writer_options());
  /// The writer options of a run's recording (kRunZstdLevel).
  static McapWriterOptions run_writer_options() {
    McapWriterOptions o;
    o.zstd_level = kRunZstdLevel;
    return o;
  }
  /// Appends sample s of topic Msg, at simulated time sim_time_s (s) and wall time wall_ns (ns).
  template <class Msg>
  void write(const typename dds::MsgDesc<Msg>::Sample& s, double sim_time_s, std::int64_t wall_ns) {
    buffer_.clear();
    dds::append_json<Msg>(buffer_, s);
    write_encoded(topic_index<Msg>(), sim_time_s, wall_ns);
  }
  /// Writes everything so far (a whole chunk): a SIGKILL after this loses nothing written before it.
  void flush();
  /// Ends the chunk here; with options.background its thread writes it while the run goes on.
  void end_chunk();
  /// Completes the file (summary, footer).
  void close();
  /// Whether open() was called and close() not yet.
  bool is_open() const { return writer_.is_open(); }
  /// Bytes in the file so far.
  std::uint64_t bytes_written() const { return writer_.bytes_written(); }
  /// Messages so far.
  std::uint64_t message_count() const { return writer_.message_count(); }

 private:
  void write_encoded(std::size_t topic, double sim_time_s, std::int64_t wall_ns);
  McapWriter writer_;
  std::array<std::uint16_t, kRunTopicCount> channel_{};
  std::array<std::uint32_t, kRunTopicCount> sequence_{};
  std::string buffer_;  // reused: no allocation per message once grown
};

/// A run's recording read back: every message decoded through its type's description.
struct RunContents {
  std::vector<dds::StateSample> states;                      ///< VehicleState, in file order
  std::vector<dds::CommandSample> commands;                  ///< ThrusterCommand
  std::vector<dds::ThrusterStatusSample> thruster;           ///< ThrusterStatus
  std::vector<dds::ControllerStatusSample> controller;       ///< ControllerStatus
  std::vector<dds::FaultSample> faults;                      ///< FaultCommand (each new or changed event)
  std::vector<dds::HealthSample> health;                     ///< HealthStatus
  /// The file order: (topic index, index in that topic's vector), one per decoded message.
  std::vector<std::pair<std::uint8_t, std::uint32_t>> order;
  std::vector<RunAttachment> attachments;                    ///< config.yaml, calibration.yaml
  std::string source;                                        ///< who wrote it (metadata "run")
  McapReadReport report;                                     ///< what the MCAP reader found
  std::uint64_t messages = 0;                                ///< messages in the file
  std::uint64_t refused = 0;                                 ///< messages that did not decode
  std::vector<std::string> refusals;                         ///< why (the first few), with their topic and sequence
  /// The attachment named name, or nullptr.
  const RunAttachment* attachment(const std::string& name) const;
};
/// Reads a run's recording. Throws std::runtime_error when the file cannot be read, is not MCAP, or
/// is not a run's recording (a channel of another topic or encoding); a damaged file gives what was
/// recovered, with contents.report saying what and where.
RunContents read_run_recording(const std::string& path);

/// log_time of a simulated time: ns, clamped at 0 (MCAP times are unsigned).
std::uint64_t sim_time_ns(double sim_time_s);

}  // namespace auv::record
