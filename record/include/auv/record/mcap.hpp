#pragma once
/// MCAP files (https://mcap.dev/spec, format version 0): a writer and a reader, small and
/// self-contained (libzstd, no DDS, no JSON). The writer produces a chunked, zstd-compressed file
/// with message indexes, a summary section (schemas, channels, statistics, chunk, attachment and
/// metadata indexes), summary offsets and a footer with the summary CRC, so viewers open it fast.
/// The reader checks every length and CRC, recovers what a truncated or damaged file still holds,
/// and says what it recovered and from where: it never silently accepts a damaged file.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace auv::record {

/// A schema record: how the messages of a channel are encoded (here: a JSON Schema).
struct McapSchema {
  std::uint16_t id = 0;   ///< > 0
  std::string name;       ///< e.g. "auv_msgs::VehicleState"
  std::string encoding;   ///< e.g. "jsonschema"
  std::string data;       ///< the schema text
};

/// A channel record: one topic.
struct McapChannel {
  std::uint16_t id = 0;                          ///< channel id
  std::uint16_t schema_id = 0;                   ///< its schema (0: none)
  std::string topic;                             ///< e.g. "auv_VehicleState"
  std::string message_encoding;                  ///< e.g. "json"
  std::map<std::string, std::string> metadata;   ///< free key/values
};

/// A message as read back (owns its bytes).
struct McapMessage {
  std::uint16_t channel_id = 0;     ///< its channel
  std::uint32_t sequence = 0;       ///< per-channel counter given by the writer
  std::uint64_t log_time = 0;       ///< ns (this project: simulated time)
  std::uint64_t publish_time = 0;   ///< ns (this project: wall clock, CLOCK_REALTIME)
  std::string data;                 ///< the encoded message
};

/// An attachment (e.g. the run's config.yaml).
struct McapAttachment {
  std::uint64_t log_time = 0;      ///< ns
  std::uint64_t create_time = 0;   ///< ns
  std::string name;                ///< file name
  std::string media_type;          ///< e.g. "application/yaml"
  std::string data;                ///< the bytes
};

/// A metadata record: named key/values.
struct McapMetadata {
  std::string name;                              ///< e.g. "run"
  std::map<std::string, std::string> values;     ///< key → value
};

/// How a writer lays out its file.
struct McapWriterOptions {
  std::string profile;                      ///< header profile ("" for none)
  std::string library = "auv-record";       ///< header library string
  std::size_t chunk_size = 1u << 20;        ///< uncompressed bytes after which a chunk is closed
  bool compress = true;                     ///< zstd chunks (false: "" compression, for tests)
  int zstd_level = 3;                       ///< zstd compression level
  /// Compress and write each closed chunk on a thread of the writer's own while the caller fills the next
  /// (one chunk in flight). The file's bytes are the same; flush() and close() still return only once
  /// every chunk is in the file.
  bool background = false;
};

/// Writes one MCAP file. Not thread-safe (with options.background it runs one thread of its own). Every
/// error throws std::runtime_error naming the file. Schema and channel records go into the data section
/// (outside chunks) when added, so a file cut anywhere after them still declares every channel its chunks use.
class McapWriter {
 public:
  McapWriter() = default;
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;
  /// Closes the file if still open (errors are swallowed here: call close() to see them).
  ~McapWriter();

  /// Creates (truncates) path and writes the magic and the header.
  void open(const std::string& path, const McapWriterOptions& options = {});
  /// Adds a schema; returns its id (1, 2, …).
  std::uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  /// Adds a channel on schema_id; returns its id (0, 1, …).
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                            const std::map<std::string, std::string>& metadata = {});
  /// Appends a message to the open chunk; closes and writes the chunk when it reaches chunk_size.
  void write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time, std::uint64_t publish_time,
             std::string_view data);
  /// Writes an attachment record (in the data section, between chunks).
  void add_attachment(const McapAttachment& attachment);
  /// Writes a metadata record (in the data section, between chunks).
  void add_metadata(const McapMetadata& metadata);
  /// Closes the current chunk (if it holds anything) and writes it, with its message indexes, in
  /// one write(): once flush() returns, a SIGKILL of this process leaves every message so far readable.
  void flush();
  /// Closes the current chunk (if it holds anything) and writes it, or with options.background hands it to
  /// the writer's thread without waiting: the chunks fall where flush() would put them.
  void end_chunk();
  /// flush(), then the data end, the summary section, the summary offsets, the footer and the
  /// closing magic. The file is complete once this returns.
  void close();
  /// Whether open() was called and close() not yet.
  bool is_open() const;
  /// Bytes written to the file so far (with options.background, not the chunk its thread is writing).
  std::uint64_t bytes_written() const;
  /// Messages written so far.
  std::uint64_t message_count() const;

 private:
  struct Impl;
  Impl* impl_ = nullptr;  // owned; a pointer so this header needs no zstd
};

/// What reading a file found.
struct McapReadReport {
  bool complete = false;            ///< magic, header, data end, summary and footer all present and valid
  std::uint64_t file_size = 0;      ///< bytes in the file
  std::uint64_t valid_bytes = 0;    ///< bytes from the start that parsed cleanly (recovered up to here)
  std::uint64_t chunks = 0;         ///< chunks read whole
  std::uint64_t bad_chunks = 0;     ///< chunks skipped: bad CRC, bad compression or bad content
  std::uint64_t channels = 0;       ///< channels declared (data section, chunks or summary)
  std::vector<std::string> problems;  ///< each defect, human-readable, with its byte offset
  /// One line: "complete: N messages on K channels" or "damaged: recovered N messages from K chunks
  /// (bytes 0..V of S); <first problem>".
  std::string describe(std::uint64_t messages) const;
};

/// Everything a file holds, read in one pass.
struct McapFile {
  std::string profile;                              ///< header profile
  std::string library;                              ///< header library
  std::map<std::uint16_t, McapSchema> schemas;      ///< by id
  std::map<std::uint16_t, McapChannel> channels;    ///< by id
  std::vector<McapMessage> messages;                ///< in file order
  std::vector<McapAttachment> attachments;          ///< in file order
  std::vector<McapMetadata> metadata;               ///< in file order
  /// Summary statistics when the summary section has them (message_count, channel counts, …).
  std::optional<std::uint64_t> summary_message_count;
  std::map<std::uint16_t, std::uint64_t> summary_channel_counts;  ///< from the statistics record
  McapReadReport report;                            ///< what was found
};

/// Reads path whole. Never throws on bad content: a truncated or damaged file gives what could be
/// recovered and report.problems says what and where. Throws std::runtime_error only when the file
/// cannot be opened or read, or does not start with the MCAP magic.
McapFile read_mcap(const std::string& path);
/// The same from bytes in memory (the fuzzer's entry); name is used in messages.
McapFile read_mcap_bytes(std::string_view bytes, const std::string& name = "<memory>");

/// CRC-32 (IEEE 802.3, reflected, init and xorout 0xFFFFFFFF), as MCAP uses; crc continues a running value.
std::uint32_t crc32(std::string_view bytes, std::uint32_t crc = 0);

}  // namespace auv::record
