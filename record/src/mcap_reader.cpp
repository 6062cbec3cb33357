// The MCAP reader: one linear pass over the file (https://mcap.dev/spec), so a file without a
// summary (a writer killed before close()) reads as well as a closed one. Every length is checked
// against the bytes left before anything is taken or allocated; a bad chunk is skipped and the pass
// goes on after it; a record cut short ends the pass. Each defect is reported with its byte offset.
#include <zstd.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>

#include "auv/record/mcap.hpp"
#include "mcap_format.hpp"

namespace auv::record {

namespace f = format;

namespace {

/// Decompressed chunks larger than this are refused, whatever they declare.
constexpr std::uint64_t kMaxChunkBytes = 1ull << 30;

std::string hex32(std::uint32_t v) {
  std::ostringstream s;
  s << "0x" << std::hex << v;
  return s.str();
}

bool parse_string_map(f::Cursor& c, std::map<std::string, std::string>& out) {
  f::Cursor m{c.take(c.u32())};
  while (c.ok && m.ok && m.left() > 0) {
    const std::string_view k = m.string32();
    const std::string_view v = m.string32();
    if (m.ok) out[std::string(k)] = std::string(v);
  }
  return c.ok && m.ok;
}

bool parse_schema(std::string_view content, McapSchema& s) {
  f::Cursor c{content};
  s.id = c.u16();
  s.name = c.string32();
  s.encoding = c.string32();
  s.data = c.string32();
  return c.ok && s.id != 0;  // "A Schema record with an id of zero is invalid"
}

bool parse_channel(std::string_view content, McapChannel& ch) {
  f::Cursor c{content};
  ch.id = c.u16();
  ch.schema_id = c.u16();
  ch.topic = c.string32();
  ch.message_encoding = c.string32();
  return parse_string_map(c, ch.metadata);
}

bool parse_message(std::string_view content, McapMessage& m) {
  f::Cursor c{content};
  m.channel_id = c.u16();
  m.sequence = c.u32();
  m.log_time = c.u64();
  m.publish_time = c.u64();
  m.data = c.rest();
  return c.ok;
}

/// The pass over one file.
class Reader {
 public:
  Reader(std::string_view bytes, const std::string& name) : bytes_(bytes), name_(name) {}

  McapFile run() {
    McapReadReport& r = file_.report;
    r.file_size = bytes_.size();
    if (bytes_.substr(0, f::kMagic.size()) != f::kMagic)
      throw std::runtime_error(name_ + ": not an MCAP file (no magic at byte 0)");
    std::uint64_t pos = f::kMagic.size();
    bool first = true;
    while (!footer_ && pos < bytes_.size()) {
      const std::uint64_t left = bytes_.size() - pos;
      if (left < f::kRecordPrefix) {
        problem(pos, "truncated inside a record's opcode and length (needs 9 bytes, " + std::to_string(left) + " left)");
        break;
      }
      f::Cursor prefix{bytes_.substr(pos, f::kRecordPrefix)};
      const std::uint8_t op = prefix.u8();
      const std::uint64_t length = prefix.u64();
      if (op == 0) {  // "0x00 is not a valid opcode": zeroes, not records (e.g. a preallocated tail)
        problem(pos, "invalid opcode 0x00: not a record, reading stops here");
        break;
      }
      if (length > left - f::kRecordPrefix) {
        problem(pos, "truncated inside a " + f::op_name(op) + " record (needs " +
                         std::to_string(length + f::kRecordPrefix) + " bytes, " + std::to_string(left) + " left)");
        break;
      }
      if (first && op != f::kHeader) problem(pos, "the first record is a " + f::op_name(op) + ", not the Header");
      first = false;
      record(pos, op, bytes_.substr(pos + f::kRecordPrefix, length));
      pos += f::kRecordPrefix + length;
      r.valid_bytes = pos;
    }
    if (!footer_) problem(bytes_.size(), "no footer: the file was not closed (writer killed?)");
    else if (!data_end_) problem(footer_at_, "no Data End record before the footer");
    check_statistics();
    if (footer_) r.valid_bytes = bytes_.size();
    r.channels = file_.channels.size();
    r.complete = r.problems.empty();
    return std::move(file_);
  }

 private:
  void problem(std::uint64_t at, const std::string& what) {
    file_.report.problems.push_back("byte " + std::to_string(at) + ": " + what);
  }

  void add_schema(std::uint64_t at, const McapSchema& s) {
    const auto [it, added] = file_.schemas.emplace(s.id, s);
    if (!added && (it->second.name != s.name || it->second.encoding != s.encoding || it->second.data != s.data))
      problem(at, "schema " + std::to_string(s.id) + " redefined differently");
  }
  void add_channel(std::uint64_t at, const McapChannel& c) {
    const auto [it, added] = file_.channels.emplace(c.id, c);
    if (!added && (it->second.topic != c.topic || it->second.schema_id != c.schema_id ||
                   it->second.message_encoding != c.message_encoding || it->second.metadata != c.metadata))
      problem(at, "channel " + std::to_string(c.id) + " redefined differently");
  }

  void malformed(std::uint64_t at, std::uint8_t op) {
    problem(at, "malformed " + f::op_name(op) + " record (a field runs past its end): skipped");
  }

  /// One record of the data or the summary section at byte at.
  void record(std::uint64_t at, std::uint8_t op, std::string_view content) {
    f::Cursor c{content};
    switch (op) {
      case f::kHeader:
        file_.profile = c.string32();
        file_.library = c.string32();
        if (!c.ok) malformed(at, op);
        break;
      case f::kSchema: {
        McapSchema s;
        if (parse_schema(content, s)) add_schema(at, s);
        else malformed(at, op);
        break;
      }
      case f::kChannel: {
        McapChannel ch;
        if (parse_channel(content, ch)) add_channel(at, ch);
        else malformed(at, op);
        break;
      }
      case f::kMessage: {
        McapMessage m;
        if (parse_message(content, m)) {
          file_.messages.push_back(std::move(m));
          check_channels(at, file_.messages.size() - 1);
        } else {
          malformed(at, op);
        }
        break;
      }
      case f::kChunk: chunk(at, content); break;
      case f::kAttachment: attachment(at, content); break;
      case f::kMetadata: {
        McapMetadata m;
        m.name = c.string32();
        if (parse_string_map(c, m.values)) file_.metadata.push_back(std::move(m));
        else malformed(at, op);
        break;
      }
      case f::kDataEnd: {
        // "Data End": data_section_crc covers every byte from the start of the file up to this record.
        const std::uint32_t stored = c.u32();
        if (!c.ok) malformed(at, op);
        else if (stored != 0) {
          const std::uint32_t computed = crc32(bytes_.substr(0, at));
          if (stored != computed)
            problem(at, "data section CRC mismatch (stored " + hex32(stored) + ", computed " + hex32(computed) + ")");
        }
        data_end_ = true;
        break;
      }
      case f::kStatistics: statistics(at, content); break;
      case f::kFooter: footer(at, content); break;
      default: break;  // index records (checked by the peer's indexed reader) and unknown opcodes: skipped
    }
  }

  void chunk(std::uint64_t at, std::string_view content) {
    McapReadReport& r = file_.report;
    f::Cursor c{content};
    c.u64();  // message_start_time
    c.u64();  // message_end_time
    const std::uint64_t uncompressed_size = c.u64();
    const std::uint32_t stored_crc = c.u32();
    const std::string_view compression = c.string32();
    const std::string_view records = c.bytes64();
    if (!c.ok) {
      malformed(at, f::kChunk);
      ++r.bad_chunks;
      return;
    }
    std::string_view plain;
    std::string why;
    if (uncompressed_size > kMaxChunkBytes) {
      why = "declares " + std::to_string(uncompressed_size) + " uncompressed bytes (more than the 1 GiB limit)";
    } else if (compression.empty()) {
      if (records.size() == uncompressed_size) plain = records;
      else why = "uncompressed size " + std::to_string(uncompressed_size) + " but " + std::to_string(records.size()) + " bytes";
    } else if (compression == "zstd") {
      why = decompress(records, uncompressed_size);
      plain = buffer_;
    } else {
      why = "unsupported compression '" + std::string(compression) + "'";
    }
    if (why.empty() && stored_crc != 0) {
      const std::uint32_t computed = crc32(plain);
      if (computed != stored_crc) why = "chunk CRC mismatch (stored " + hex32(stored_crc) + ", computed " + hex32(computed) + ")";
    }
    if (why.empty()) why = chunk_records(at, plain);
    if (!why.empty()) {
      ++r.bad_chunks;
      // How many were lost: the chunk's message indexes say; without them, its records as far as they walk.
      std::uint64_t lost = indexed_messages(at + f::kRecordPrefix + content.size());
      if (lost == 0) lost = count_messages(plain);
      problem(at, why + ": " + std::to_string(lost) + " messages skipped");
      return;
    }
    ++r.chunks;
  }

  /// zstd → buffer_ (exactly size bytes); "" on success, else why not. The buffer grows with what
  /// actually comes out (doubling, never past size), so a small chunk declaring a huge size costs
  /// nothing: memory follows the data, not a length field.
  std::string decompress(std::string_view in, std::uint64_t size) {
    buffer_.clear();
    const unsigned long long declared = ZSTD_getFrameContentSize(in.data(), in.size());
    if (declared == ZSTD_CONTENTSIZE_ERROR) return "not a zstd frame";
    if (declared != ZSTD_CONTENTSIZE_UNKNOWN && declared != size)
      return "zstd frame holds " + std::to_string(declared) + " bytes, the chunk declares " + std::to_string(size);
    if (!dctx_) dctx_.reset(ZSTD_createDCtx());
    if (!dctx_) return "cannot create a zstd context";
    ZSTD_DCtx_reset(dctx_.get(), ZSTD_reset_session_only);
    ZSTD_inBuffer input{in.data(), in.size(), 0};
    std::size_t produced = 0;
    buffer_.resize(static_cast<std::size_t>(std::min<std::uint64_t>(size, std::max<std::uint64_t>(1u << 20, 16 * in.size()))));
    for (;;) {
      ZSTD_outBuffer output{buffer_.data(), buffer_.size(), produced};
      const std::size_t r = ZSTD_decompressStream(dctx_.get(), &output, &input);
      produced = output.pos;
      if (ZSTD_isError(r)) return std::string("zstd decompression failed (") + ZSTD_getErrorName(r) + ")";
      if (r == 0 && input.pos == input.size) break;  // every frame whole
      if (output.pos < output.size) {
        if (input.pos == input.size) return "zstd data cut short";
        continue;
      }
      if (buffer_.size() == size) return "decompresses to more than the " + std::to_string(size) + " bytes the chunk declares";
      buffer_.resize(static_cast<std::size_t>(std::min<std::uint64_t>(size, 2 * buffer_.size())));
    }
    buffer_.resize(produced);
    if (produced != size)
      return "decompressed to " + std::to_string(produced) + " bytes, the chunk declares " + std::to_string(size);
    return {};
  }

  /// The records of a chunk ("Chunk": Schema, Channel and Message records). All or nothing: they are
  /// committed only when every record is whole. "" on success, else why not.
  std::string chunk_records(std::uint64_t chunk_at, std::string_view plain) {
    std::vector<McapSchema> schemas;
    std::vector<McapChannel> channels;
    const std::size_t first_message = file_.messages.size();
    std::string why;
    f::Cursor c{plain};
    while (why.empty() && c.left() > 0) {
      const std::size_t at = c.pos;
      const std::uint8_t op = c.u8();
      const std::string_view content = c.bytes64();
      if (!c.ok) {
        why = "a record at chunk byte " + std::to_string(at) + " runs past the chunk's end";
        break;
      }
      if (op == f::kSchema) {
        McapSchema s;
        if (parse_schema(content, s)) schemas.push_back(std::move(s));
        else why = "malformed Schema record at chunk byte " + std::to_string(at);
      } else if (op == f::kChannel) {
        McapChannel ch;
        if (parse_channel(content, ch)) channels.push_back(std::move(ch));
        else why = "malformed Channel record at chunk byte " + std::to_string(at);
      } else if (op == f::kMessage) {
        McapMessage m;
        if (parse_message(content, m)) file_.messages.push_back(std::move(m));
        else why = "malformed Message record at chunk byte " + std::to_string(at);
      } else if (op == 0 || op <= f::kDataEnd) {
        why = "a " + f::op_name(op) + " record inside a chunk (chunk byte " + std::to_string(at) + ")";
      }  // unknown (extension) opcodes are skipped
    }
    if (!why.empty()) {
      file_.messages.resize(first_message);
      return why;
    }
    for (const McapSchema& s : schemas) add_schema(chunk_at, s);
    for (const McapChannel& ch : channels) add_channel(chunk_at, ch);
    check_channels(chunk_at, first_message);
    return {};
  }

  /// "Channel": a record of it must come before any message on it. Reported once per channel.
  void check_channels(std::uint64_t at, std::size_t first_message) {
    for (std::size_t i = first_message; i < file_.messages.size(); ++i) {
      const std::uint16_t id = file_.messages[i].channel_id;
      if (file_.channels.count(id) == 0 && undeclared_.insert(id).second)
        problem(at, "a message on channel " + std::to_string(id) + ", which no Channel record declared before it");
    }
  }

  /// How many Message records a (possibly damaged) chunk holds, walking lengths while they fit.
  static std::uint64_t count_messages(std::string_view plain) {
    std::uint64_t n = 0;
    f::Cursor c{plain};
    while (c.left() > 0) {
      const std::uint8_t op = c.u8();
      c.bytes64();
      if (!c.ok) break;
      if (op == f::kMessage) ++n;
    }
    return n;
  }

  /// The messages the Message Index records from byte at on list ("Message Index": 16 bytes an entry).
  std::uint64_t indexed_messages(std::uint64_t at) const {
    std::uint64_t n = 0;
    while (at + f::kRecordPrefix <= bytes_.size() && static_cast<std::uint8_t>(bytes_[at]) == f::kMessageIndex) {
      f::Cursor c{bytes_.substr(at + 1)};
      const std::uint64_t length = c.u64();
      if (length > c.left()) break;
      f::Cursor index{c.take(length)};
      index.u16();  // channel_id
      n += index.u32() / 16;
      at += f::kRecordPrefix + length;
    }
    return n;
  }

  void attachment(std::uint64_t at, std::string_view content) {
    f::Cursor c{content};
    McapAttachment a;
    a.log_time = c.u64();
    a.create_time = c.u64();
    a.name = c.string32();
    a.media_type = c.string32();
    a.data = c.bytes64();
    const std::size_t fields = c.pos;
    const std::uint32_t stored = c.u32();
    if (!c.ok) return malformed(at, f::kAttachment);
    // "Attachment": crc covers the preceding fields of the record.
    const std::uint32_t computed = crc32(content.substr(0, fields));
    if (stored != 0 && stored != computed)
      return problem(at, "attachment '" + a.name + "' CRC mismatch (stored " + hex32(stored) + ", computed " +
                             hex32(computed) + "): skipped");
    file_.attachments.push_back(std::move(a));
  }

  void statistics(std::uint64_t at, std::string_view content) {
    f::Cursor c{content};
    const std::uint64_t messages = c.u64();
    c.u16();  // schema_count
    c.u32();  // channel_count
    c.u32();  // attachment_count
    c.u32();  // metadata_count
    chunk_count_ = c.u32();
    c.u64();  // message_start_time
    c.u64();  // message_end_time
    f::Cursor m{c.take(c.u32())};
    std::map<std::uint16_t, std::uint64_t> counts;
    while (c.ok && m.ok && m.left() > 0) {
      const std::uint16_t id = m.u16();
      const std::uint64_t n = m.u64();
      if (m.ok) counts[id] = n;
    }
    if (!c.ok || !m.ok) return malformed(at, f::kStatistics);
    file_.summary_message_count = messages;
    file_.summary_channel_counts = std::move(counts);
    statistics_at_ = at;
  }

  void footer(std::uint64_t at, std::string_view content) {
    footer_ = true;
    footer_at_ = at;
    f::Cursor c{content};
    const std::uint64_t summary_start = c.u64();
    const std::uint64_t summary_offset_start = c.u64();
    const std::uint32_t stored = c.u32();
    if (!c.ok) return malformed(at, f::kFooter);
    const std::uint64_t end = at + f::kRecordPrefix + content.size();
    if (bytes_.substr(end) != f::kMagic) {
      problem(end, bytes_.size() - end < f::kMagic.size() ? "truncated: no closing magic after the footer"
                                                          : "the footer is not followed by the closing magic and the end of the file");
    }
    if (summary_start > at || summary_offset_start > at) {
      problem(at, "footer offsets point past the footer (summary_start " + std::to_string(summary_start) +
                      ", summary_offset_start " + std::to_string(summary_offset_start) + ")");
      return;
    }
    if (stored != 0) {
      // "Footer": summary_crc covers the summary section up to and including summary_offset_start.
      const std::uint64_t from = summary_start != 0 ? summary_start : at;
      const std::uint32_t computed = crc32(bytes_.substr(from, at + f::kRecordPrefix + 16 - from));
      if (stored != computed)
        problem(at, "summary CRC mismatch (stored " + hex32(stored) + ", computed " + hex32(computed) + ")");
    }
  }

  /// The summary's statistics against what the pass read.
  void check_statistics() {
    if (!file_.summary_message_count) {
      if (footer_) problem(footer_at_, "the summary has no Statistics record");
      return;
    }
    if (*file_.summary_message_count != file_.messages.size())
      problem(statistics_at_, "summary statistics say " + std::to_string(*file_.summary_message_count) +
                                  " messages, " + std::to_string(file_.messages.size()) + " were read");
    std::map<std::uint16_t, std::uint64_t> counts;
    for (const McapMessage& m : file_.messages) ++counts[m.channel_id];
    for (const auto& [id, n] : file_.summary_channel_counts) {
      const auto it = counts.find(id);
      const std::uint64_t read = it == counts.end() ? 0 : it->second;
      if (read != n)
        problem(statistics_at_, "summary statistics say " + std::to_string(n) + " messages on channel " +
                                    std::to_string(id) + ", " + std::to_string(read) + " were read");
    }
    const std::uint64_t chunks = file_.report.chunks + file_.report.bad_chunks;
    if (chunk_count_ != chunks)
      problem(statistics_at_, "summary statistics say " + std::to_string(chunk_count_) + " chunks, the file has " +
                                  std::to_string(chunks));
  }

  struct FreeDctx {
    void operator()(ZSTD_DCtx* d) const { ZSTD_freeDCtx(d); }
  };

  std::string_view bytes_;
  const std::string& name_;
  McapFile file_;
  std::string buffer_;  ///< the decompressed chunk
  std::unique_ptr<ZSTD_DCtx, FreeDctx> dctx_;
  std::set<std::uint16_t> undeclared_;  ///< channels of messages without a Channel record, reported
  bool data_end_ = false, footer_ = false;
  std::uint64_t footer_at_ = 0, statistics_at_ = 0, chunk_count_ = 0;
};

}  // namespace

std::string McapReadReport::describe(std::uint64_t messages) const {
  if (complete) return "complete: " + std::to_string(messages) + " messages on " + std::to_string(channels) + " channels";
  return "damaged: recovered " + std::to_string(messages) + " messages from " + std::to_string(chunks) +
         " chunks (bytes 0.." + std::to_string(valid_bytes) + " of " + std::to_string(file_size) + "); " +
         (problems.empty() ? std::string("no problem recorded") : problems.front());
}

McapFile read_mcap_bytes(std::string_view bytes, const std::string& name) { return Reader(bytes, name).run(); }

McapFile read_mcap(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw std::runtime_error(path + ": read failed");
  return read_mcap_bytes(bytes, path);
}

}  // namespace auv::record
