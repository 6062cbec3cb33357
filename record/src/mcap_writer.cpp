// The MCAP writer (https://mcap.dev/spec). Layout of a closed file:
//   Magic, Header, [Schema | Channel | Attachment | Metadata | Chunk + its Message Indexes]...,
//   Data End, summary (Schemas, Channels, Statistics, Chunk Indexes, Attachment Indexes,
//   Metadata Indexes: grouped by opcode), one Summary Offset per group, Footer, Magic.
// Messages are buffered in one chunk buffer (reused); a chunk goes out with its message indexes in
// one write(), so a process killed after flush() leaves a file whose data section reads whole. With
// options.background a second buffer takes the closed chunk to the writer's own thread (CRC, zstd, write).
#include <fcntl.h>
#include <unistd.h>
#include <zstd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>

#include "auv/record/mcap.hpp"
#include "mcap_format.hpp"

namespace auv::record {

namespace f = format;

namespace {

/// "Chunk Index": where a chunk and its message indexes are. Encoded at once into the writer's spool file
/// (one per chunk: 50 a second for the monitor, 36 MB an hour held in memory), copied into the summary at close.
struct ChunkIndex {
  std::uint64_t start_time = 0, end_time = 0;
  std::uint64_t offset = 0, length = 0;  ///< the Chunk record, opcode and length prefix included
  std::vector<std::pair<std::uint16_t, std::uint64_t>> message_index_offsets;
  std::uint64_t message_index_length = 0;
  std::uint64_t compressed_size = 0, uncompressed_size = 0;
};

/// "Attachment Index".
struct AttachmentIndex {
  std::uint64_t offset = 0, length = 0, log_time = 0, create_time = 0, data_size = 0;
  std::string name, media_type;
};

/// "Metadata Index".
struct MetadataIndex {
  std::uint64_t offset = 0, length = 0;
  std::string name;
};

void put_string_map(std::string& out, const std::map<std::string, std::string>& m) {
  f::put_sized32(out, [&](std::string& o) {
    for (const auto& [k, v] : m) {
      f::put_string(o, k);
      f::put_string(o, v);
    }
  });
}

void put_schema(std::string& out, const McapSchema& s) {
  f::put_record(out, f::kSchema, [&](std::string& o) {
    f::put_u16(o, s.id);
    f::put_string(o, s.name);
    f::put_string(o, s.encoding);
    f::put_string(o, s.data);  // "uint32 length-prefixed Bytes": the same layout as a String
  });
}

void put_channel(std::string& out, const McapChannel& c) {
  f::put_record(out, f::kChannel, [&](std::string& o) {
    f::put_u16(o, c.id);
    f::put_u16(o, c.schema_id);
    f::put_string(o, c.topic);
    f::put_string(o, c.message_encoding);
    put_string_map(o, c.metadata);
  });
}

}  // namespace

struct McapWriter::Impl {
  std::string path;
  McapWriterOptions options;
  int fd = -1;
  std::atomic<std::uint64_t> offset{0};  ///< bytes written so far (read by bytes_written() on the caller's thread)
  std::uint32_t data_crc = 0;   ///< "Data End": CRC32 of every byte written before the Data End record
  std::vector<McapSchema> schemas;
  std::vector<McapChannel> channels;  ///< channel id = index
  // The Chunk Index records, encoded, in an unlinked file beside the recording (gone with the process).
  int index_fd = -1;
  std::uint64_t index_bytes = 0;   ///< bytes in it
  std::uint32_t chunk_count = 0;   ///< records in it
  std::vector<AttachmentIndex> attachment_indexes;
  std::vector<MetadataIndex> metadata_indexes;
  // Statistics.
  std::uint64_t message_count = 0, start_time = 0, end_time = 0;
  std::vector<std::uint64_t> channel_counts;  ///< by channel id
  // The open chunk: its records uncompressed, and per channel the (log_time, offset) of its messages.
  std::string chunk;
  std::uint64_t chunk_start = 0, chunk_end = 0;
  std::vector<std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index;  ///< by channel id
  std::vector<std::uint16_t> chunk_channels;  ///< channels with messages in the open chunk
  std::string out;         ///< the bytes of one write (a chunk and its indexes, a record, a piece of the summary)
  std::string index_record;  ///< one encoded Chunk Index
  std::string compressed;  ///< zstd output
  ZSTD_CCtx* zstd = nullptr;

  [[noreturn]] void fail(const std::string& what) const { throw std::runtime_error(path + ": " + what); }

  /// Writes all of bytes (looping on partial writes and EINTR), adding them to the data CRC.
  void write_all(std::string_view bytes, bool data_section = true) {
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) fail(std::string("write failed: ") + std::strerror(errno));
      done += static_cast<std::size_t>(n);
    }
    if (data_section) data_crc = crc32(bytes, data_crc);
    offset += bytes.size();
  }

  /// The chunk a background writer compresses and writes while the caller fills the next: the
  /// caller's buffers swap with these, so neither side allocates once both have grown.
  struct PendingChunk {
    std::string records;
    std::uint64_t start = 0, end = 0;
    std::vector<std::vector<std::pair<std::uint64_t, std::uint64_t>>> index;
    std::vector<std::uint16_t> channels;
  };
  // The background writer (options.background): while `pending_full`, `pending`, `out`, `offset`, `data_crc`,
  // the spool and the zstd context are the worker's; the caller waits (`drain`) before it touches them.
  std::thread worker;
  std::mutex mutex;
  std::condition_variable changed;
  PendingChunk pending;
  bool pending_full = false;  ///< a chunk handed to the worker and not yet in the file
  bool stopping = false;
  std::exception_ptr worker_error;  ///< the worker's failure, thrown to the caller from then on

  /// Closes the open chunk and writes it, or hands it to the background writer.
  void write_chunk() {
    if (chunk.empty()) return;
    drain();
    pending.records.swap(chunk);
    pending.start = chunk_start;
    pending.end = chunk_end;
    pending.index.swap(chunk_index);
    pending.channels.swap(chunk_channels);
    chunk_index.resize(channels.size());  // the last chunk's, emptied: room for every channel
    if (!worker.joinable()) {
      write_pending();
      return;
    }
    {
      const std::lock_guard<std::mutex> lock(mutex);
      pending_full = true;
    }
    changed.notify_all();
  }

  /// Waits until the background writer has written every chunk handed to it; throws its failure.
  void drain() {
    if (!worker.joinable()) return;
    std::unique_lock<std::mutex> lock(mutex);
    changed.wait(lock, [&] { return !pending_full; });
    if (worker_error) std::rethrow_exception(worker_error);
  }

  void start_worker() {
    worker = std::thread([this] {
      std::unique_lock<std::mutex> lock(mutex);
      for (;;) {
        changed.wait(lock, [&] { return pending_full || stopping; });
        if (!pending_full) return;
        lock.unlock();
        std::exception_ptr error;
        try {
          if (!worker_error) write_pending();
        } catch (...) {
          error = std::current_exception();
        }
        lock.lock();
        if (error) worker_error = error;
        pending_full = false;
        changed.notify_all();
      }
    });
  }

  /// Stops the background writer once it has written what it holds (no error thrown: drain() throws them).
  void stop_worker() {
    if (!worker.joinable()) return;
    {
      const std::lock_guard<std::mutex> lock(mutex);
      stopping = true;
    }
    changed.notify_all();
    worker.join();
  }

  /// Writes the pending chunk: one write() of the Chunk record and a Message Index per channel in it. Leaves
  /// its buffers empty, their capacity kept.
  void write_pending() {
    PendingChunk& p = pending;
    const std::uint32_t crc = crc32(p.records);
    std::string_view records = p.records;
    if (options.compress) {
      compressed.resize(ZSTD_compressBound(p.records.size()));
      const std::size_t n = ZSTD_compressCCtx(zstd, compressed.data(), compressed.size(), p.records.data(),
                                              p.records.size(), options.zstd_level);
      if (ZSTD_isError(n)) fail(std::string("zstd compression failed: ") + ZSTD_getErrorName(n));
      records = std::string_view(compressed.data(), n);
    }
    ChunkIndex index;
    index.start_time = p.start;
    index.end_time = p.end;
    index.offset = offset;
    index.compressed_size = records.size();
    index.uncompressed_size = p.records.size();
    out.clear();
    f::put_record(out, f::kChunk, [&](std::string& o) {
      f::put_u64(o, p.start);
      f::put_u64(o, p.end);
      f::put_u64(o, p.records.size());
      f::put_u32(o, crc);
      f::put_string(o, options.compress ? "zstd" : "");
      f::put_u64(o, records.size());
      o.append(records);
    });
    index.length = out.size();
    // "Message Index": one per channel of the chunk, right after it; offsets into the uncompressed records.
    std::sort(p.channels.begin(), p.channels.end());
    index.message_index_offsets.reserve(p.channels.size());
    for (const std::uint16_t id : p.channels) {
      index.message_index_offsets.emplace_back(id, offset + out.size());
      f::put_record(out, f::kMessageIndex, [&](std::string& o) {
        f::put_u16(o, id);
        f::put_sized32(o, [&](std::string& a) {
          for (const auto& [time, at] : p.index[id]) {
            f::put_u64(a, time);
            f::put_u64(a, at);
          }
        });
      });
      p.index[id].clear();
    }
    index.message_index_length = out.size() - index.length;
    write_all(out);
    spool_chunk_index(index);
    p.records.clear();
    p.channels.clear();
  }

  /// Creates the spool of Chunk Index records: an unnamed file in the recording's folder (O_TMPFILE), else a
  /// named one unlinked at once.
  void open_index_spool() {
    std::string dir = path.substr(0, path.find_last_of('/') == std::string::npos ? 0 : path.find_last_of('/'));
    if (dir.empty()) dir = path.find('/') == 0 ? "/" : ".";
    index_fd = ::open(dir.c_str(), O_TMPFILE | O_RDWR | O_CLOEXEC, 0600);
    if (index_fd < 0) {
      std::string name = path + ".chunk-index-XXXXXX";
      index_fd = ::mkostemp(name.data(), O_CLOEXEC);
      if (index_fd < 0) fail(std::string("cannot create the chunk index spool: ") + std::strerror(errno));
      ::unlink(name.c_str());
    }
  }

  /// Appends one Chunk Index record to the spool.
  void spool_chunk_index(const ChunkIndex& c) {
    std::string& r = index_record;
    r.clear();
    f::put_record(r, f::kChunkIndex, [&](std::string& o) {
      f::put_u64(o, c.start_time);
      f::put_u64(o, c.end_time);
      f::put_u64(o, c.offset);
      f::put_u64(o, c.length);
      f::put_sized32(o, [&](std::string& m) {
        for (const auto& [id, at] : c.message_index_offsets) {
          f::put_u16(m, id);
          f::put_u64(m, at);
        }
      });
      f::put_u64(o, c.message_index_length);
      f::put_string(o, options.compress ? "zstd" : "");
      f::put_u64(o, c.compressed_size);
      f::put_u64(o, c.uncompressed_size);
    });
    std::size_t done = 0;
    while (done < r.size()) {
      const ssize_t n = ::pwrite(index_fd, r.data() + done, r.size() - done, static_cast<off_t>(index_bytes + done));
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) fail(std::string("chunk index spool write failed: ") + std::strerror(errno));
      done += static_cast<std::size_t>(n);
    }
    index_bytes += r.size();
    ++chunk_count;
  }

  /// One record written at once, outside chunks.
  template <class Fill>
  std::uint64_t write_record(std::uint8_t op, Fill&& fill) {
    out.clear();
    f::put_record(out, op, std::forward<Fill>(fill));
    write_all(out);
    return out.size();
  }

  /// The summary section, its offsets and the footer, written in pieces of at most a spool block (the Chunk
  /// Index records are copied from the spool), so closing needs no memory that grows with the recording.
  void put_summary_and_footer() {
    const std::uint64_t summary_start = offset;
    std::uint64_t summary_length = 0;  // bytes of the summary written so far
    std::uint32_t summary_crc = 0;     // the footer's CRC, over everything from summary_start
    const auto emit = [&] {
      summary_crc = crc32(out, summary_crc);
      write_all(out, false);
      summary_length += out.size();
      out.clear();
    };
    struct Group {
      std::uint8_t op;
      std::uint64_t start, length;
    };
    std::vector<Group> groups;  // "Summary Offset": one per group of records of one opcode
    auto group = [&](std::uint8_t op, auto&& fill) {
      const std::uint64_t before = summary_length;
      fill();
      emit();
      if (summary_length > before) groups.push_back({op, summary_start + before, summary_length - before});
    };
    out.clear();
    group(f::kSchema, [&] {
      for (const McapSchema& s : schemas) put_schema(out, s);
    });
    group(f::kChannel, [&] {
      for (const McapChannel& c : channels) put_channel(out, c);
    });
    group(f::kStatistics, [&] {
      f::put_record(out, f::kStatistics, [&](std::string& o) {
        f::put_u64(o, message_count);
        f::put_u16(o, static_cast<std::uint16_t>(schemas.size()));
        f::put_u32(o, static_cast<std::uint32_t>(channels.size()));
        f::put_u32(o, static_cast<std::uint32_t>(attachment_indexes.size()));
        f::put_u32(o, static_cast<std::uint32_t>(metadata_indexes.size()));
        f::put_u32(o, chunk_count);
        f::put_u64(o, start_time);
        f::put_u64(o, end_time);
        f::put_sized32(o, [&](std::string& m) {
          for (std::size_t id = 0; id < channel_counts.size(); ++id) {
            f::put_u16(m, static_cast<std::uint16_t>(id));
            f::put_u64(m, channel_counts[id]);
          }
        });
      });
    });
    group(f::kChunkIndex, [&] {
      constexpr std::size_t kBlock = 1 << 16;
      for (std::uint64_t at = 0; at < index_bytes;) {
        out.resize(static_cast<std::size_t>(std::min<std::uint64_t>(kBlock, index_bytes - at)));
        const ssize_t n = ::pread(index_fd, out.data(), out.size(), static_cast<off_t>(at));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) fail(std::string("chunk index spool read failed: ") + (n < 0 ? std::strerror(errno) : "short"));
        out.resize(static_cast<std::size_t>(n));
        at += static_cast<std::uint64_t>(n);
        emit();
      }
    });
    group(f::kAttachmentIndex, [&] {
      for (const AttachmentIndex& a : attachment_indexes) {
        f::put_record(out, f::kAttachmentIndex, [&](std::string& o) {
          f::put_u64(o, a.offset);
          f::put_u64(o, a.length);
          f::put_u64(o, a.log_time);
          f::put_u64(o, a.create_time);
          f::put_u64(o, a.data_size);
          f::put_string(o, a.name);
          f::put_string(o, a.media_type);
        });
      }
    });
    group(f::kMetadataIndex, [&] {
      for (const MetadataIndex& m : metadata_indexes) {
        f::put_record(out, f::kMetadataIndex, [&](std::string& o) {
          f::put_u64(o, m.offset);
          f::put_u64(o, m.length);
          f::put_string(o, m.name);
        });
      }
    });
    const std::uint64_t summary_offset_start = summary_start + summary_length;
    for (const Group& g : groups) {
      f::put_record(out, f::kSummaryOffset, [&](std::string& o) {
        f::put_u8(o, g.op);
        f::put_u64(o, g.start);
        f::put_u64(o, g.length);
      });
    }
    // "Footer": summary_crc covers the summary section, the summary offsets and the footer up to
    // and including its summary_offset_start field.
    f::put_u8(out, f::kFooter);
    f::put_u64(out, 8 + 8 + 4);
    f::put_u64(out, summary_start);
    f::put_u64(out, summary_offset_start);
    f::put_u32(out, crc32(out, summary_crc));
    out.append(f::kMagic);
    write_all(out, false);
  }
};

McapWriter::~McapWriter() {
  if (impl_ && impl_->fd >= 0) {
    try {
      close();
    } catch (...) {  // the destructor cannot report: close() does
    }
  }
  if (impl_) {
    impl_->stop_worker();
    if (impl_->fd >= 0) ::close(impl_->fd);
    if (impl_->index_fd >= 0) ::close(impl_->index_fd);
    ZSTD_freeCCtx(impl_->zstd);
  }
  delete impl_;
}

void McapWriter::open(const std::string& path, const McapWriterOptions& options) {
  if (is_open()) throw std::runtime_error(path + ": open() while " + impl_->path + " is open");
  if (options.chunk_size == 0) throw std::runtime_error(path + ": chunk_size must be > 0");
  if (impl_) {
    ZSTD_freeCCtx(impl_->zstd);
    if (impl_->index_fd >= 0) ::close(impl_->index_fd);
  }
  delete impl_;
  impl_ = new Impl;
  impl_->path = path;
  impl_->options = options;
  if (options.compress && !(impl_->zstd = ZSTD_createCCtx())) impl_->fail("cannot create a zstd context");
  impl_->fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (impl_->fd < 0) impl_->fail(std::string("cannot create: ") + std::strerror(errno));
  impl_->chunk.reserve(options.chunk_size + 1024);
  impl_->pending.records.reserve(options.chunk_size + 1024);
  impl_->out.reserve(64 * 1024);
  std::string& out = impl_->out;
  out.assign(f::kMagic);
  f::put_record(out, f::kHeader, [&](std::string& o) {
    f::put_string(o, options.profile);
    f::put_string(o, options.library);
  });
  impl_->write_all(out);
  impl_->open_index_spool();
  if (options.background) impl_->start_worker();
}

std::uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding, const std::string& data) {
  if (!is_open()) throw std::runtime_error("McapWriter::add_schema: no file open");
  impl_->drain();
  if (impl_->schemas.size() >= 0xFFFFu) impl_->fail("too many schemas (65535)");
  McapSchema s{static_cast<std::uint16_t>(impl_->schemas.size() + 1), name, encoding, data};
  impl_->out.clear();
  put_schema(impl_->out, s);
  impl_->write_all(impl_->out);
  impl_->schemas.push_back(std::move(s));
  return impl_->schemas.back().id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, const std::string& topic,
                                      const std::string& message_encoding,
                                      const std::map<std::string, std::string>& metadata) {
  if (!is_open()) throw std::runtime_error("McapWriter::add_channel: no file open");
  impl_->drain();
  if (schema_id > impl_->schemas.size()) impl_->fail("add_channel '" + topic + "': no schema " + std::to_string(schema_id));
  if (impl_->channels.size() > 0xFFFFu) impl_->fail("too many channels (65536)");
  McapChannel c{static_cast<std::uint16_t>(impl_->channels.size()), schema_id, topic, message_encoding, metadata};
  impl_->out.clear();
  put_channel(impl_->out, c);
  impl_->write_all(impl_->out);
  impl_->channels.push_back(std::move(c));
  impl_->channel_counts.push_back(0);
  impl_->chunk_index.emplace_back();
  return impl_->channels.back().id;
}

void McapWriter::write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                       std::uint64_t publish_time, std::string_view data) {
  if (!is_open()) throw std::runtime_error("McapWriter::write: no file open");
  Impl& m = *impl_;
  if (channel_id >= m.channels.size()) m.fail("write: no channel " + std::to_string(channel_id));
  if (m.chunk.empty()) m.chunk_start = m.chunk_end = log_time;
  m.chunk_start = std::min(m.chunk_start, log_time);
  m.chunk_end = std::max(m.chunk_end, log_time);
  if (m.message_count == 0) m.start_time = m.end_time = log_time;
  m.start_time = std::min(m.start_time, log_time);
  m.end_time = std::max(m.end_time, log_time);
  auto& index = m.chunk_index[channel_id];
  if (index.empty()) m.chunk_channels.push_back(channel_id);
  index.emplace_back(log_time, m.chunk.size());
  f::put_record(m.chunk, f::kMessage, [&](std::string& o) {
    f::put_u16(o, channel_id);
    f::put_u32(o, sequence);
    f::put_u64(o, log_time);
    f::put_u64(o, publish_time);
    o.append(data);
  });
  ++m.message_count;
  ++m.channel_counts[channel_id];
  if (m.chunk.size() >= m.options.chunk_size) m.write_chunk();
}

void McapWriter::add_attachment(const McapAttachment& a) {
  if (!is_open()) throw std::runtime_error("McapWriter::add_attachment: no file open");
  impl_->drain();
  AttachmentIndex index{impl_->offset, 0, a.log_time, a.create_time, a.data.size(), a.name, a.media_type};
  index.length = impl_->write_record(f::kAttachment, [&](std::string& o) {
    const std::size_t fields = o.size();
    f::put_u64(o, a.log_time);
    f::put_u64(o, a.create_time);
    f::put_string(o, a.name);
    f::put_string(o, a.media_type);
    f::put_u64(o, a.data.size());
    o.append(a.data);
    f::put_u32(o, crc32(std::string_view(o).substr(fields)));  // "crc": of the preceding fields
  });
  impl_->attachment_indexes.push_back(std::move(index));
}

void McapWriter::add_metadata(const McapMetadata& metadata) {
  if (!is_open()) throw std::runtime_error("McapWriter::add_metadata: no file open");
  impl_->drain();
  MetadataIndex index{impl_->offset, 0, metadata.name};
  index.length = impl_->write_record(f::kMetadata, [&](std::string& o) {
    f::put_string(o, metadata.name);
    put_string_map(o, metadata.values);
  });
  impl_->metadata_indexes.push_back(std::move(index));
}

void McapWriter::flush() {
  if (!is_open()) throw std::runtime_error("McapWriter::flush: no file open");
  impl_->write_chunk();
  impl_->drain();
}

void McapWriter::end_chunk() {
  if (!is_open()) throw std::runtime_error("McapWriter::end_chunk: no file open");
  impl_->write_chunk();
}

void McapWriter::close() {
  if (!is_open()) return;
  Impl& m = *impl_;
  m.write_chunk();
  m.drain();
  m.stop_worker();
  const std::uint32_t data_crc = m.data_crc;
  m.write_record(f::kDataEnd, [&](std::string& o) { f::put_u32(o, data_crc); });
  m.put_summary_and_footer();
  ::close(m.index_fd);
  m.index_fd = -1;
  const int fd = m.fd;
  m.fd = -1;
  if (::close(fd) != 0) m.fail(std::string("close failed: ") + std::strerror(errno));
}

bool McapWriter::is_open() const { return impl_ && impl_->fd >= 0; }
std::uint64_t McapWriter::bytes_written() const { return impl_ ? impl_->offset.load() : 0; }
std::uint64_t McapWriter::message_count() const { return impl_ ? impl_->message_count : 0; }

}  // namespace auv::record
