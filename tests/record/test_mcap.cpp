// The MCAP writer and reader (record/): round trips, the byte layout of the spec, damaged files.
#include <algorithm>
#include <catch2/catch.hpp>
#include <csignal>
#include <sstream>
#include <sys/resource.h>
#include <stdexcept>

#include "auv/record/mcap.hpp"
#include "mcap_test_support.hpp"

namespace rec = auv::record;
using rec::test::le;
using rec::test::read_bytes;
using rec::test::records_of;
using rec::test::tmp_path;
using rec::test::write_bytes;

namespace {

/// What a test wrote, to compare with what is read back.
struct Written {
  std::vector<rec::McapMessage> messages;
  std::vector<rec::McapAttachment> attachments;
  std::vector<rec::McapMetadata> metadata;
};

std::string payload(std::size_t i) {
  std::string s = "{\"i\":" + std::to_string(i) + ",\"pad\":\"";
  s.append(i % 97, static_cast<char>('a' + i % 26));
  return s + "\"}";
}

/// Two schemas, three channels (one without schema), n messages, an attachment, metadata.
Written write_sample(const std::string& path, std::size_t n, const rec::McapWriterOptions& options) {
  Written w;
  rec::McapWriter writer;
  writer.open(path, options);
  const std::uint16_t s1 = writer.add_schema("auv_msgs::A", "jsonschema", "{\"type\":\"object\"}");
  const std::uint16_t s2 = writer.add_schema("auv_msgs::B", "jsonschema", "{}");
  writer.add_channel(s1, "a", "json", {{"k", "v"}, {"qos", "reliable"}});
  writer.add_channel(s2, "b", "json");
  writer.add_channel(0, "raw", "");
  w.metadata.push_back({"run", {{"scenario", "healthy"}, {"seed", "7"}}});
  writer.add_metadata(w.metadata.back());
  for (std::size_t i = 0; i < n; ++i) {
    const auto ch = static_cast<std::uint16_t>(i % 3);
    rec::McapMessage m{ch, static_cast<std::uint32_t>(i / 3), 1000 * i, 5000 + 1000 * i, payload(i)};
    writer.write(m.channel_id, m.sequence, m.log_time, m.publish_time, m.data);
    w.messages.push_back(m);
    if (i == n / 2) {
      w.attachments.push_back({1000 * i, 42, "config.yaml", "application/yaml", std::string("a: 1\n\0b", 7)});
      writer.add_attachment(w.attachments.back());
    }
  }
  writer.close();
  CHECK(writer.message_count() == n);
  CHECK(writer.bytes_written() == read_bytes(path).size());
  return w;
}

bool same(const rec::McapMessage& a, const rec::McapMessage& b) {
  return a.channel_id == b.channel_id && a.sequence == b.sequence && a.log_time == b.log_time &&
         a.publish_time == b.publish_time && a.data == b.data;
}

/// Whether read is a prefix of written.
bool is_prefix(const std::vector<rec::McapMessage>& read, const std::vector<rec::McapMessage>& written) {
  return read.size() <= written.size() && std::equal(read.begin(), read.end(), written.begin(), same);
}

bool any_problem_contains(const rec::McapFile& f, const std::string& what) {
  return std::any_of(f.report.problems.begin(), f.report.problems.end(),
                     [&](const std::string& p) { return p.find(what) != std::string::npos; });
}

}  // namespace

TEST_CASE("crc32 gives the standard check value", "[record]") {
  CHECK(rec::crc32("123456789") == 0xCBF43926u);
  CHECK(rec::crc32("") == 0u);
  CHECK(rec::crc32("56789", rec::crc32("1234")) == 0xCBF43926u);  // a running value continues
}

TEST_CASE("mcap round trip: schemas, channels, metadata, attachments and messages read back equal", "[record]") {
  const bool compress = GENERATE(true, false);
  const std::size_t n = GENERATE(0u, 1u, 2000u);
  rec::McapWriterOptions options;
  options.profile = "auv";
  options.compress = compress;
  options.chunk_size = 8 * 1024;  // 2000 messages: many chunks
  const std::string path = tmp_path("round_trip.mcap");
  const Written w = write_sample(path, n, options);
  const rec::McapFile f = rec::read_mcap(path);
  INFO(f.report.describe(f.messages.size()));
  CHECK(f.report.complete);
  CHECK(f.report.problems.empty());
  CHECK(f.profile == "auv");
  CHECK(f.library == "auv-record");
  REQUIRE(f.schemas.size() == 2);
  CHECK(f.schemas.at(1).name == "auv_msgs::A");
  CHECK(f.schemas.at(1).encoding == "jsonschema");
  CHECK(f.schemas.at(1).data == "{\"type\":\"object\"}");
  CHECK(f.schemas.at(2).name == "auv_msgs::B");
  REQUIRE(f.channels.size() == 3);
  CHECK(f.channels.at(0).topic == "a");
  CHECK(f.channels.at(0).schema_id == 1);
  CHECK(f.channels.at(0).message_encoding == "json");
  CHECK(f.channels.at(0).metadata == std::map<std::string, std::string>{{"k", "v"}, {"qos", "reliable"}});
  CHECK(f.channels.at(1).schema_id == 2);
  CHECK(f.channels.at(2).schema_id == 0);
  REQUIRE(f.messages.size() == w.messages.size());
  CHECK(std::equal(f.messages.begin(), f.messages.end(), w.messages.begin(), same));
  REQUIRE(f.attachments.size() == w.attachments.size());
  for (std::size_t i = 0; i < w.attachments.size(); ++i) {
    CHECK(f.attachments[i].name == w.attachments[i].name);
    CHECK(f.attachments[i].media_type == w.attachments[i].media_type);
    CHECK(f.attachments[i].data == w.attachments[i].data);
    CHECK(f.attachments[i].log_time == w.attachments[i].log_time);
    CHECK(f.attachments[i].create_time == w.attachments[i].create_time);
  }
  REQUIRE(f.metadata.size() == 1);
  CHECK(f.metadata[0].name == "run");
  CHECK(f.metadata[0].values == w.metadata[0].values);
  REQUIRE(f.summary_message_count);
  CHECK(*f.summary_message_count == n);
  std::map<std::uint16_t, std::uint64_t> counts{{0, 0}, {1, 0}, {2, 0}};
  for (const auto& m : w.messages) ++counts[m.channel_id];
  CHECK(f.summary_channel_counts == counts);
  CHECK(f.report.bad_chunks == 0);
  CHECK(f.report.chunks == (n == 2000 ? f.report.chunks : n));  // n = 0: no chunk; 1: one
  if (n == 2000) CHECK(f.report.chunks > 1);
  CHECK(f.report.valid_bytes == f.report.file_size);
  CHECK(f.report.describe(f.messages.size()) == "complete: " + std::to_string(n) + " messages on 3 channels");
  if (n == 2000 && compress) CHECK(f.report.file_size < 2000 * 60);  // zstd did compress
}

TEST_CASE("mcap golden layout: a tiny uncompressed file has the spec's records at the right offsets", "[record]") {
  const std::string path = tmp_path("golden.mcap");
  rec::McapWriterOptions options;
  options.library = "t";
  options.compress = false;
  rec::McapWriter w;
  w.open(path, options);
  REQUIRE(w.add_schema("S", "jsonschema", "{}") == 1);
  REQUIRE(w.add_channel(1, "t", "json") == 0);
  w.write(0, 9, 100, 200, "{}");
  w.close();
  const std::string b = read_bytes(path);
  // Hand-computed (spec "Records", each: opcode 1 + length 8 + content):
  //   Header  profile "" (4) + library "t" (5)                         = 9  → 18 bytes at 8
  //   Schema  id 2 + "S" 5 + "jsonschema" 14 + data "{}" 6             = 27 → 36 at 26
  //   Channel id 2 + schema 2 + "t" 5 + "json" 8 + empty map 4         = 21 → 30 at 62
  //   Chunk   times 16 + size 8 + crc 4 + "" 4 + records 8+33          = 73 → 82 at 92
  //           (its Message: channel 2 + seq 4 + times 16 + "{}" 2 = 24 → 33)
  //   MessageIndex channel 2 + array 4 + one (time, offset) 16         = 22 → 31 at 174
  //   DataEnd crc 4                                                    → 13 at 205
  //   summary at 218: Schema 36, Channel 30 at 254, Statistics 56 → 65 at 284,
  //   ChunkIndex 32 + map 4+10 + 8 + "" 4 + 16 = 74 → 83 at 349
  //   SummaryOffsets at 432: 4 × (1 + 8 + 8 = 17 → 26), Footer 20 → 29 at 536, magic at 565
  const std::vector<rec::test::RecordAt> expected{
      {0x01, 8, 9},    {0x03, 26, 27},  {0x04, 62, 21},  {0x06, 92, 73},  {0x07, 174, 22},
      {0x0F, 205, 4},  {0x03, 218, 27}, {0x04, 254, 21}, {0x0B, 284, 56}, {0x08, 349, 74},
      {0x0E, 432, 17}, {0x0E, 458, 17}, {0x0E, 484, 17}, {0x0E, 510, 17}, {0x02, 536, 20}};
  REQUIRE(b.size() == 573);
  CHECK(b.substr(0, 8) == std::string("\x89MCAP0\r\n", 8));
  CHECK(b.substr(565) == std::string("\x89MCAP0\r\n", 8));
  const auto records = records_of(b);
  REQUIRE(records.size() == expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    INFO("record " << i);
    CHECK(records[i].op == expected[i].op);
    CHECK(records[i].at == expected[i].at);
    CHECK(records[i].length == expected[i].length);
  }
  // Chunk: start/end time, uncompressed size, CRC of its records, compression "", records.
  CHECK(le(b, 101, 8) == 100);
  CHECK(le(b, 109, 8) == 100);
  CHECK(le(b, 117, 8) == 33);
  CHECK(le(b, 125, 4) == rec::crc32(b.substr(141, 33)));
  CHECK(le(b, 129, 4) == 0);   // compression ""
  CHECK(le(b, 133, 8) == 33);  // records length
  CHECK(b[141] == 0x05);       // the Message inside
  CHECK(le(b, 150, 2) == 0);
  CHECK(le(b, 152, 4) == 9);
  CHECK(le(b, 156, 8) == 100);
  CHECK(le(b, 164, 8) == 200);
  CHECK(b.substr(172, 2) == "{}");
  // MessageIndex: channel 0, one entry (log_time 100, offset 0 in the chunk's records).
  CHECK(le(b, 183, 2) == 0);
  CHECK(le(b, 185, 4) == 16);
  CHECK(le(b, 189, 8) == 100);
  CHECK(le(b, 197, 8) == 0);
  // DataEnd: CRC of bytes 0..205.
  CHECK(le(b, 214, 4) == rec::crc32(b.substr(0, 205)));
  // Statistics: 1 message, 1 schema, 1 channel, 0 attachments, 0 metadata, 1 chunk, times, {0: 1}.
  CHECK(le(b, 293, 8) == 1);
  CHECK(le(b, 301, 2) == 1);
  CHECK(le(b, 303, 4) == 1);
  CHECK(le(b, 307, 4) == 0);
  CHECK(le(b, 311, 4) == 0);
  CHECK(le(b, 315, 4) == 1);
  CHECK(le(b, 319, 8) == 100);
  CHECK(le(b, 327, 8) == 100);
  CHECK(le(b, 335, 4) == 10);
  CHECK(le(b, 339, 2) == 0);
  CHECK(le(b, 341, 8) == 1);
  // ChunkIndex: times, chunk offset 92 and length 82, {0: 174}, index length 31, "", sizes 33, 33.
  CHECK(le(b, 358, 8) == 100);
  CHECK(le(b, 374, 8) == 92);
  CHECK(le(b, 382, 8) == 82);
  CHECK(le(b, 390, 4) == 10);
  CHECK(le(b, 394, 2) == 0);
  CHECK(le(b, 396, 8) == 174);
  CHECK(le(b, 404, 8) == 31);
  CHECK(le(b, 412, 4) == 0);
  CHECK(le(b, 416, 8) == 33);
  CHECK(le(b, 424, 8) == 33);
  // SummaryOffsets: one per group (Schema, Channel, Statistics, ChunkIndex) with start and length.
  const std::vector<std::array<std::uint64_t, 3>> groups{{0x03, 218, 36}, {0x04, 254, 30}, {0x0B, 284, 65}, {0x08, 349, 83}};
  for (std::size_t i = 0; i < groups.size(); ++i) {
    const std::size_t at = 432 + 26 * i + 9;
    CHECK(le(b, at, 1) == groups[i][0]);
    CHECK(le(b, at + 1, 8) == groups[i][1]);
    CHECK(le(b, at + 9, 8) == groups[i][2]);
  }
  // Footer: summary_start, summary_offset_start, CRC from the summary through summary_offset_start.
  CHECK(le(b, 545, 8) == 218);
  CHECK(le(b, 553, 8) == 432);
  CHECK(le(b, 561, 4) == rec::crc32(b.substr(218, 561 - 218)));
  const rec::McapFile f = rec::read_mcap_bytes(b);
  CHECK(f.report.complete);
}

TEST_CASE("mcap truncated at every byte: no crash, not complete, a prefix recovered, the offset named", "[record]") {
  const bool compress = GENERATE(false, true);
  rec::McapWriterOptions options;
  options.compress = compress;
  options.chunk_size = 300;  // a few chunks in a small file
  const std::string path = tmp_path("truncate.mcap");
  const Written w = write_sample(path, 24, options);
  const std::string b = read_bytes(path);
  REQUIRE(rec::read_mcap_bytes(b).report.complete);
  std::size_t recovered_somewhere = 0;
  for (std::size_t cut = 0; cut < b.size(); ++cut) {
    INFO("cut at " << cut << " of " << b.size());
    const std::string_view part(b.data(), cut);
    if (cut < 8) {
      CHECK_THROWS_AS(rec::read_mcap_bytes(part), std::runtime_error);
      continue;
    }
    const rec::McapFile f = rec::read_mcap_bytes(part);
    CHECK_FALSE(f.report.complete);
    REQUIRE_FALSE(f.report.problems.empty());
    CHECK(f.report.describe(f.messages.size()).rfind("damaged: recovered ", 0) == 0);
    CHECK(is_prefix(f.messages, w.messages));
    CHECK(f.report.valid_bytes <= cut);
    if (cut < b.size() - 8) CHECK(any_problem_contains(f, "byte " + std::to_string(cut) + ": no footer"));
    else CHECK(any_problem_contains(f, "magic"));  // cut inside the footer or the closing magic
    if (f.messages.size() == w.messages.size()) ++recovered_somewhere;
  }
  CHECK(recovered_somewhere > 0);  // a file cut in its summary still gives every message
}

TEST_CASE("mcap with a byte flipped inside a compressed chunk: that chunk is reported, the others recovered", "[record]") {
  rec::McapWriterOptions options;
  options.chunk_size = 2048;
  const std::string path = tmp_path("flip.mcap");
  const Written w = write_sample(path, 300, options);
  std::string b = read_bytes(path);
  std::vector<rec::test::RecordAt> chunks;
  for (const auto& r : records_of(b))
    if (r.op == 0x06) chunks.push_back(r);
  REQUIRE(chunks.size() >= 3);
  const rec::test::RecordAt bad = chunks[1];
  const std::size_t records_at = bad.at + 9 + 8 + 8 + 8 + 4 + 4 + 4 + 8;  // after compression "zstd"
  b[records_at + (bad.at + 9 + bad.length - records_at) / 2] ^= 0x20;
  const rec::McapFile f = rec::read_mcap_bytes(b, "flip.mcap");
  INFO(f.report.describe(f.messages.size()));
  CHECK_FALSE(f.report.complete);
  CHECK(f.report.bad_chunks == 1);
  CHECK(f.report.chunks == chunks.size() - 1);
  CHECK(any_problem_contains(f, "byte " + std::to_string(bad.at) + ": "));
  CHECK(any_problem_contains(f, "data section CRC mismatch"));  // the file's own CRC sees it too
  // What is missing is exactly one run of consecutive messages (the bad chunk's); the rest is equal.
  REQUIRE(f.messages.size() < w.messages.size());
  REQUIRE_FALSE(f.messages.empty());
  std::size_t first_missing = 0;
  while (first_missing < f.messages.size() && same(f.messages[first_missing], w.messages[first_missing])) ++first_missing;
  const std::size_t missing = w.messages.size() - f.messages.size();
  CHECK(first_missing > 0);
  CHECK(any_problem_contains(f, ": " + std::to_string(missing) + " messages skipped"));  // counted, however it failed
  CHECK(std::equal(f.messages.begin() + first_missing, f.messages.end(), w.messages.begin() + first_missing + missing,
                   same));
  CHECK(any_problem_contains(f, "summary statistics say 300 messages, " + std::to_string(f.messages.size())));
}

TEST_CASE("mcap flushed but not closed (a killed writer): every flushed message recovered, footer missing", "[record]") {
  const bool compress = GENERATE(true, false);
  const bool background = GENERATE(false, true);  // flush() waits for the writer's thread too
  rec::McapWriterOptions options;
  options.compress = compress;
  options.background = background;
  const std::string path = tmp_path("killed.mcap");
  rec::McapWriter writer;
  writer.open(path, options);
  const std::uint16_t s = writer.add_schema("S", "jsonschema", "{}");
  const std::uint16_t ch = writer.add_channel(s, "t", "json");
  for (std::uint32_t i = 0; i < 500; ++i) writer.write(ch, i, i, i, payload(i));
  writer.flush();
  const std::string at_kill = read_bytes(path);  // what a SIGKILL here would leave on disk
  CHECK(at_kill.size() == writer.bytes_written());
  for (std::uint32_t i = 500; i < 600; ++i) writer.write(ch, i, i, i, payload(i));  // buffered, never flushed
  const std::string copy = tmp_path("killed_copy.mcap");
  write_bytes(copy, at_kill);
  const rec::McapFile f = rec::read_mcap(copy);
  INFO(f.report.describe(f.messages.size()));
  CHECK_FALSE(f.report.complete);
  REQUIRE(f.messages.size() == 500);
  for (std::uint32_t i = 0; i < 500; ++i) CHECK(f.messages[i].data == payload(i));
  CHECK(f.report.chunks == 1);
  CHECK(f.report.problems == std::vector<std::string>{"byte " + std::to_string(at_kill.size()) +
                                                       ": no footer: the file was not closed (writer killed?)"});
  CHECK(f.report.valid_bytes == at_kill.size());
  CHECK(f.channels.at(0).topic == "t");
  writer.close();
  CHECK(rec::read_mcap(path).messages.size() == 600);
}

namespace {

/// Messages on two channels with every kind of chunk boundary: full chunks, end_chunk(), flush(), an attachment,
/// metadata and a channel added between chunks.
void write_every_boundary(const std::string& path, const rec::McapWriterOptions& options) {
  rec::McapWriter w;
  w.open(path, options);
  const std::uint16_t s = w.add_schema("S", "jsonschema", "{}");
  w.add_channel(s, "a", "json");
  for (std::uint32_t i = 0; i < 3000; ++i) {
    if (i == 1000) w.add_channel(s, "b", "json");
    const auto ch = static_cast<std::uint16_t>(i < 1000 ? 0 : i % 2);
    w.write(ch, i, 10 * i, 10 * i + 1, payload(i));
    if (i % 250 == 249) w.end_chunk();
    if (i == 1500) w.flush();
    if (i == 2000) w.add_attachment({1, 2, "config.yaml", "application/yaml", "a: 1\n"});
    if (i == 2500) w.add_metadata({"run", {{"k", "v"}}});
  }
  w.close();
  CHECK(w.bytes_written() == read_bytes(path).size());
}

/// Lowers the file size limit (and ignores SIGXFSZ, so a write past it fails with EFBIG) while in scope.
struct FileSizeLimit {
  explicit FileSizeLimit(rlim_t bytes) : old_handler(std::signal(SIGXFSZ, SIG_IGN)) {
    getrlimit(RLIMIT_FSIZE, &old);
    rlimit lowered = old;
    lowered.rlim_cur = bytes;
    setrlimit(RLIMIT_FSIZE, &lowered);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &old);
    std::signal(SIGXFSZ, old_handler);
  }
  FileSizeLimit(const FileSizeLimit&) = delete;
  FileSizeLimit& operator=(const FileSizeLimit&) = delete;
  rlimit old{};
  void (*old_handler)(int);
};

}  // namespace

TEST_CASE("mcap background writer: the same bytes as writing each chunk in line", "[record]") {
  rec::McapWriterOptions options;
  options.compress = GENERATE(true, false);
  options.chunk_size = 8192;  // dozens of full chunks between the explicit boundaries
  const std::string in_line = tmp_path("in_line.mcap"), background = tmp_path("background.mcap");
  write_every_boundary(in_line, options);
  options.background = true;
  write_every_boundary(background, options);
  const std::string expected = read_bytes(in_line);
  CHECK(read_bytes(background) == expected);
  const rec::McapFile f = rec::read_mcap(background);
  CHECK(f.report.complete);
  CHECK(f.report.chunks > 30);
  CHECK(f.messages.size() == 3000);
}

TEST_CASE("mcap background writer: a write that fails on its thread throws to the caller, naming the file",
          "[record]") {
  const std::string path = tmp_path("too_large.mcap");
  rec::McapWriterOptions options;
  options.compress = false;
  options.background = true;
  options.chunk_size = 4096;
  rec::McapWriter w;
  {
    const FileSizeLimit limit(64 * 1024);
    w.open(path, options);
    const std::uint16_t ch = w.add_channel(0, "t", "json");
    auto write_past_the_limit = [&] {
      for (std::uint32_t i = 0; i < 2000; ++i) w.write(ch, i, i, i, payload(i));  // about 120 KB
      w.flush();
    };
    CHECK_THROWS_WITH(write_past_the_limit(), Catch::Contains(path) && Catch::Contains("write failed"));
    CHECK_THROWS_WITH(w.close(), Catch::Contains(path) && Catch::Contains("write failed"));  // and from then on
  }
  const rec::McapFile f = rec::read_mcap(path);  // what reached the file before the limit reads back
  CHECK_FALSE(f.report.complete);
  CHECK(f.messages.size() > 100);
  for (std::size_t i = 0; i < f.messages.size(); ++i) CHECK(f.messages[i].data == payload(i));
}

TEST_CASE("mcap reader skips records of unknown opcodes", "[record]") {
  const std::string path = tmp_path("unknown.mcap");
  rec::McapWriterOptions options;
  options.compress = false;
  rec::McapWriter w;
  w.open(path, options);
  w.add_channel(0, "t", "json");
  w.write(0, 1, 1, 1, "{}");
  w.flush();
  const std::string b = read_bytes(path);
  // Magic + Header, an extension record (opcode 0x80), the channel and the chunk, a Data End and a
  // Footer without CRCs or summary, closing magic.
  const std::size_t header_end = 8 + 9 + le(b, 9, 8);
  std::string file = b.substr(0, header_end) + std::string("\x80\x03\0\0\0\0\0\0\0xyz", 12) + b.substr(header_end);
  file += std::string("\x0F\x04\0\0\0\0\0\0\0\0\0\0\0", 13);
  file += std::string("\x02\x14\0\0\0\0\0\0\0", 9) + std::string(20, '\0') + std::string("\x89MCAP0\r\n", 8);
  const rec::McapFile f = rec::read_mcap_bytes(file);
  REQUIRE(f.messages.size() == 1);
  CHECK(f.messages[0].data == "{}");
  // The one problem: no summary statistics to check against (our writer always writes them).
  CHECK(f.report.problems.size() == 1);
  CHECK(any_problem_contains(f, "no Statistics record"));
}

TEST_CASE("mcap reader refuses what is not MCAP and reports an unreadable file by name", "[record]") {
  CHECK_THROWS_WITH(rec::read_mcap_bytes("hello world", "x.mcap"), Catch::Contains("x.mcap") && Catch::Contains("magic"));
  CHECK_THROWS_WITH(rec::read_mcap(tmp_path("does_not_exist.mcap")), Catch::Contains("does_not_exist.mcap"));
  // A chunk that declares more than the 1 GiB limit is refused before any allocation.
  std::string b = std::string("\x89MCAP0\r\n", 8) + std::string("\x01\x08\0\0\0\0\0\0\0", 9) + std::string(8, '\0');
  std::string chunk(8 + 8, '\0');
  chunk += std::string("\0\0\0\0\x10\0\0\0", 8);  // uncompressed_size 2^36
  chunk += std::string(4, '\0') + std::string("\x04\0\0\0zstd", 8) + std::string(8, '\0');
  b += '\x06' + std::string(1, static_cast<char>(chunk.size())) + std::string(7, '\0') + chunk;
  const rec::McapFile f = rec::read_mcap_bytes(b);
  CHECK(f.report.bad_chunks == 1);
  CHECK(any_problem_contains(f, "byte 25: declares 68719476736 uncompressed bytes"));
}

TEST_CASE("mcap writer errors name the file", "[record]") {
  rec::McapWriter w;
  CHECK_THROWS_WITH(w.open("/nonexistent_dir/x.mcap"), Catch::Contains("/nonexistent_dir/x.mcap"));
  const std::string path = tmp_path("errors.mcap");
  w.open(path);
  CHECK_THROWS_WITH(w.write(3, 0, 0, 0, "x"), Catch::Contains(path) && Catch::Contains("no channel 3"));
  CHECK_THROWS_WITH(w.add_channel(5, "t", "json"), Catch::Contains("no schema 5"));
  w.close();
  CHECK_FALSE(w.is_open());
  CHECK(rec::read_mcap(path).report.complete);
}

TEST_CASE("mcap uncompressed chunk with a flipped payload byte: CRC mismatch, its messages counted and skipped", "[record]") {
  rec::McapWriterOptions options;
  options.compress = false;
  options.chunk_size = 1024;
  const std::string path = tmp_path("crc.mcap");
  const Written w = write_sample(path, 90, options);
  std::string b = read_bytes(path);
  std::vector<rec::test::RecordAt> chunks, indexes;
  const auto all = records_of(b);
  for (std::size_t i = 0; i < all.size(); ++i)
    if (all[i].op == 0x06) chunks.push_back(all[i]);
  REQUIRE(chunks.size() >= 3);
  const rec::test::RecordAt bad = chunks[1];
  // Its messages: what its message indexes (the records after it) list, 16 bytes an entry.
  std::uint64_t in_chunk = 0;
  for (std::size_t at = bad.at + 9 + bad.length; static_cast<unsigned char>(b[at]) == 0x07; at += 9 + le(b, at + 1, 8))
    in_chunk += le(b, at + 11, 4) / 16;
  REQUIRE(in_chunk > 0);
  const std::size_t records_at = bad.at + 9 + 8 + 8 + 8 + 4 + 4 + 8;
  b[records_at + 9 + 2 + 4 + 16] ^= 0x01;  // the first message's first data byte
  const std::uint32_t stored = static_cast<std::uint32_t>(le(b, bad.at + 9 + 24, 4));
  const std::uint32_t computed = rec::crc32(std::string_view(b).substr(records_at, le(b, bad.at + 9 + 16, 8)));
  const rec::McapFile f = rec::read_mcap_bytes(b);
  std::ostringstream expected;
  expected << "byte " << bad.at << ": chunk CRC mismatch (stored 0x" << std::hex << stored << ", computed 0x" << computed
           << "): " << std::dec << in_chunk << " messages skipped";
  CHECK(any_problem_contains(f, expected.str()));
  CHECK(f.messages.size() == w.messages.size() - in_chunk);
  CHECK(f.report.bad_chunks == 1);
  CHECK(f.report.describe(f.messages.size()).rfind("damaged: recovered " + std::to_string(f.messages.size()) + " messages from " +
                                                       std::to_string(chunks.size() - 1) + " chunks",
                                                   0) == 0);
}

TEST_CASE("mcap summary damaged: the footer's summary CRC catches it, the data is all read", "[record]") {
  const std::string path = tmp_path("summary.mcap");
  const Written w = write_sample(path, 50, {});
  std::string b = read_bytes(path);
  const std::size_t footer = b.size() - 8 - 29;
  const std::uint64_t summary_start = le(b, footer + 9, 8);
  b[summary_start + 9 + 2 + 4] ^= 0x01;  // the first summary Schema's name
  const rec::McapFile f = rec::read_mcap_bytes(b);
  CHECK(f.messages.size() == 50);
  CHECK_FALSE(f.report.complete);
  CHECK(any_problem_contains(f, "byte " + std::to_string(footer) + ": summary CRC mismatch"));
  CHECK(any_problem_contains(f, "schema 1 redefined differently"));
  // A damaged data section is caught by the Data End CRC even when every record still parses.
  std::string d = read_bytes(path);
  const std::size_t data_end = summary_start - 13;
  REQUIRE(d[data_end] == 0x0F);
  d[30] ^= 0x01;  // inside the header's library string
  const rec::McapFile g = rec::read_mcap_bytes(d);
  CHECK(g.report.problems.size() == 1);
  CHECK(any_problem_contains(g, "byte " + std::to_string(data_end) + ": data section CRC mismatch"));
}

TEST_CASE("mcap zstd chunk declaring a huge size: memory follows the data, not the length field", "[record]") {
  // A zstd frame of unknown content size (descriptor 0, window 1 KiB) holding one RLE block: 1000 × 'x'.
  const std::string frame("\x28\xB5\x2F\xFD\x00\x00\x43\x1F\x00x", 10);
  const std::uint64_t declared = 900ull << 20;  // under the 1 GiB limit
  std::string chunk(16, '\0');
  for (int i = 0; i < 8; ++i) chunk += static_cast<char>((declared >> (8 * i)) & 0xFF);
  chunk += std::string(4, '\0') + std::string("\x04\0\0\0zstd", 8);
  chunk += static_cast<char>(frame.size()) + std::string(7, '\0') + frame;
  std::string b = std::string("\x89MCAP0\r\n", 8) + std::string("\x01\x08\0\0\0\0\0\0\0", 9) + std::string(8, '\0');
  b += '\x06' + std::string(1, static_cast<char>(chunk.size())) + std::string(7, '\0') + chunk;
  rusage before{};
  getrusage(RUSAGE_SELF, &before);
  const rec::McapFile f = rec::read_mcap_bytes(b);
  rusage after{};
  getrusage(RUSAGE_SELF, &after);
  CHECK(any_problem_contains(f, "byte 25: decompressed to 1000 bytes, the chunk declares 943718400: 0 messages skipped"));
  CHECK(after.ru_maxrss - before.ru_maxrss < 64 * 1024);  // KiB: far from the 900 MiB declared
}

TEST_CASE("mcap message on a channel no Channel record declared: reported once, the messages kept", "[record]") {
  const std::string path = tmp_path("undeclared.mcap");
  rec::McapWriterOptions options;
  options.compress = false;
  {
    rec::McapWriter w;
    w.open(path, options);
    w.add_channel(0, "t", "json");
    for (std::uint32_t i = 0; i < 3; ++i) w.write(0, i, i, i, "{}");
    w.close();
  }
  std::string b = read_bytes(path);
  const auto all = records_of(b);
  REQUIRE(all[1].op == 0x04);
  const std::size_t chunk_at = all[2].at - (9 + all[1].length);
  b.erase(all[1].at, 9 + all[1].length);  // the data section's Channel record: gone
  const rec::McapFile f = rec::read_mcap_bytes(b);
  CHECK(f.messages.size() == 3);
  CHECK(std::count_if(f.report.problems.begin(), f.report.problems.end(), [](const std::string& p) {
          return p.find("channel 0, which no Channel record declared") != std::string::npos;
        }) == 1);
  CHECK(any_problem_contains(f, "byte " + std::to_string(chunk_at) + ": a message on channel 0"));
  CHECK_FALSE(f.report.complete);
}
