// Writes the sample MCAP file of record_mcap_peer and, as JSON, what it wrote (the peer's
// expectations): four channels (one without a schema) on three JSON schemas, JSON payloads,
// several chunks (the second half a chunk per message), an attachment and a metadata record.
//   write_sample_mcap OUT.mcap EXPECTED.json
//   write_sample_mcap --bench N OUT.mcap    write N ~600-byte JSON messages, print size and speed
//   write_sample_mcap --seeds DIR           write the fuzz seeds (fuzz/corpus/fuzz_mcap: a control
//                                           byte, 0x80 = repair checksums, then a small file)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "auv/io/cli.hpp"
#include "auv/record/mcap.hpp"

namespace rec = auv::record;

namespace {

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

struct Topic {
  const char* name;
  int schema;  ///< index into kSchemas + 1, 0: none
};
constexpr const char* kSchemas[] = {"auv_msgs::VehicleState", "auv_msgs::ThrusterCommand", "auv_msgs::HealthStatus"};
constexpr Topic kTopics[] = {{"auv_VehicleState", 1}, {"auv_ThrusterCommand", 2}, {"auv_HealthStatus", 3}, {"auv_log", 0}};

std::string payload(std::size_t channel, std::size_t i, std::size_t pad) {
  std::string s = "{\"topic\":\"" + std::string(kTopics[channel].name) + "\",\"i\":" + std::to_string(i) +
                  ",\"x\":" + std::to_string(0.001 * static_cast<double>(i)) + ",\"note\":\"";
  for (std::size_t k = 0; k < pad; ++k) s += static_cast<char>('a' + (i * 7 + k * 13) % 26);
  return s + "\"}";
}

int bench(std::size_t n, const std::string& path) {
  rec::McapWriter w;
  w.open(path, {});
  const std::uint16_t s = w.add_schema("auv_msgs::VehicleState", "jsonschema", "{\"type\":\"object\"}");
  const std::uint16_t ch = w.add_channel(s, "auv_VehicleState", "json");
  // Every payload different (a state vector of a moving vehicle), made before the clock starts.
  std::vector<std::string> payloads;
  payloads.reserve(n);
  char buf[64];
  for (std::size_t i = 0; i < n; ++i) {
    std::string p = "{\"t\":" + std::to_string(i) + ",\"state\":[";
    for (int k = 0; k < 54; ++k) {
      std::snprintf(buf, sizeof buf, "%s%.6f", k ? "," : "", std::sin(0.001 * static_cast<double>(i) * (k + 1)) * (k + 1));
      p += buf;
    }
    payloads.push_back(p + "],\"mode\":\"auto\",\"health\":\"ok\"}");
  }
  const auto start = std::chrono::steady_clock::now();
  std::uint64_t raw = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::string& p = payloads[i % payloads.size()];
    raw += p.size();
    w.write(ch, static_cast<std::uint32_t>(i), 10'000'000ull * i, 10'000'000ull * i, p);
  }
  w.close();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("%zu messages, %.0f payload bytes each, %llu payload bytes, file %llu bytes (%.1f%%), %.3f s: "
              "%.1f MB/s of payload, %.0f messages/s\n",
              n, static_cast<double>(raw) / static_cast<double>(n), static_cast<unsigned long long>(raw),
              static_cast<unsigned long long>(w.bytes_written()), 100.0 * static_cast<double>(w.bytes_written()) / static_cast<double>(raw),
              seconds, static_cast<double>(raw) / seconds / 1e6, static_cast<double>(n) / seconds);
  return 0;
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/// A small file: two channels, six messages in chunks of about two, metadata and an attachment;
/// flushed but left open when closed is false (what a killed writer leaves).
std::string small_file(const std::string& path, bool compress, bool closed) {
  rec::McapWriterOptions options;
  options.compress = compress;
  options.chunk_size = 150;
  rec::McapWriter w;
  w.open(path, options);
  const std::uint16_t s = w.add_schema("S", "jsonschema", "{}");
  w.add_channel(s, "a", "json", {{"k", "v"}});
  w.add_channel(0, "b", "json");
  w.add_metadata({"run", {{"seed", "7"}}});
  for (std::uint16_t i = 0; i < 6; ++i) {
    w.write(static_cast<std::uint16_t>(i % 2), i, 10u * i, 10u * i, "{\"i\":" + std::to_string(i) + ",\"pad\":\"xxxxxxxxxxxxxxxxxxxxxxxxxxxxxx\"}");
    if (i == 3) w.add_attachment({30, 0, "c.yaml", "application/yaml", "a: 1\n"});
  }
  w.flush();
  std::string bytes = file_bytes(path);
  if (closed) {
    w.close();
    bytes = file_bytes(path);
  }
  return bytes;
}

int seeds(const std::string& dir) {
  const std::string tmp = dir + "/.tmp.mcap";
  const std::string plain = small_file(tmp, false, true);
  const std::string zstd = small_file(tmp, true, true);
  rec::McapWriter empty;
  empty.open(tmp, {});
  empty.close();
  const std::map<std::string, std::string> files{
      {"uncompressed", std::string(1, '\0') + plain},
      {"uncompressed_repair", std::string(1, '\x80') + plain},
      {"zstd", std::string(1, '\0') + zstd},
      {"empty", std::string(1, '\0') + file_bytes(tmp)},
      {"killed_writer", std::string(1, '\x80') + small_file(tmp, false, false)},
      {"truncated", std::string(1, '\x80') + plain.substr(0, plain.size() / 2)},
      {"not_mcap", std::string("\0not an mcap file", 17)},
  };
  std::remove(tmp.c_str());
  for (const auto& [name, bytes] : files) {
    std::ofstream out(dir + "/" + name, std::ios::binary | std::ios::trunc);
    out << bytes;
    if (!out) return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Writes the MCAP sample of record_mcap_peer and what it wrote (JSON), the fuzz seeds, or a benchmark file."};
  std::string out_path, expected_path, seeds_dir;
  std::size_t bench_messages = 0;
  app.add_option("out", out_path, "the MCAP file to write");
  app.add_option("expected", expected_path, "where to write, as JSON, what the sample holds");
  app.add_option("--bench", bench_messages, "write N distinct ~600-byte JSON messages to OUT and print size and speed")
      ->check(auv::io::cli::positive());
  app.add_option("--seeds", seeds_dir, "write the fuzz_mcap seeds into DIR");
  if (const auto status = auv::io::cli::parse(app, argc, argv)) return *status;
  const auto usage = [](const char* what) {
    std::fprintf(stderr, "write_sample_mcap: usage error: %s (see --help)\n", what);
    return auv::io::cli::kExitUsage;
  };
  if (!seeds_dir.empty()) return out_path.empty() && bench_messages == 0 ? seeds(seeds_dir) : usage("--seeds takes no other argument");
  if (bench_messages > 0) return !out_path.empty() && expected_path.empty() ? bench(bench_messages, out_path) : usage("--bench N needs OUT only");
  if (out_path.empty() || expected_path.empty()) return usage("OUT.mcap and EXPECTED.json are needed");
  rec::McapWriterOptions options;
  options.profile = "";
  options.chunk_size = 32 * 1024;
  rec::McapWriter w;
  w.open(out_path, options);
  for (const char* name : kSchemas) w.add_schema(name, "jsonschema", "{\"type\":\"object\",\"title\":\"" + std::string(name) + "\"}");
  for (const Topic& t : kTopics) w.add_channel(static_cast<std::uint16_t>(t.schema), t.name, "json");
  w.add_metadata({"run", {{"scenario", "healthy"}, {"seed", "7"}}});
  constexpr std::size_t kMessages = 2000;
  std::map<std::size_t, std::size_t> counts;
  std::map<std::size_t, std::string> first;
  for (std::size_t i = 0; i < kMessages; ++i) {
    const std::size_t ch = i % 7 < 3 ? 0 : i % 7 < 5 ? 1 : i % 7 < 6 ? 2 : 3;  // uneven rates
    const std::string p = payload(ch, i, 100 + i % 50);
    if (counts[ch]++ == 0) first[ch] = p;
    w.write(static_cast<std::uint16_t>(ch), static_cast<std::uint32_t>(counts[ch]), 1'000'000ull * i, 1'700'000'000'000'000'000ull + i, p);
    if (i == kMessages / 2) w.add_attachment({1'000'000ull * i, 0, "config.yaml", "application/yaml", "vehicle: auv\n"});
    // The second half a chunk per message, as the monitor flushes a chunk per drain: about 90 kB of Chunk
    // Index records, more than one block of the writer's spool, all read back into the summary.
    if (i >= kMessages / 2) w.flush();
  }
  w.close();
  std::ofstream out(expected_path);
  out << "{\"profile\":\"\",\"library\":\"auv-record\",\"messages\":" << kMessages << ",\"min_chunks\":1000,\"schemas\":[";
  for (std::size_t i = 0; i < 3; ++i) out << (i ? "," : "") << "{\"id\":" << i + 1 << ",\"name\":" << json_string(kSchemas[i]) << ",\"encoding\":\"jsonschema\"}";
  out << "],\"channels\":[";
  for (std::size_t i = 0; i < 4; ++i)
    out << (i ? "," : "") << "{\"id\":" << i << ",\"topic\":" << json_string(kTopics[i].name) << ",\"schemaId\":" << kTopics[i].schema
        << ",\"messageEncoding\":\"json\"}";
  out << "],\"messageCounts\":{";
  for (const auto& [ch, n] : counts) out << (ch ? "," : "") << "\"" << ch << "\":" << n;
  out << "},\"firstPayloads\":{";
  for (const auto& [ch, p] : first) out << (ch ? "," : "") << "\"" << ch << "\":" << json_string(p);
  out << "},\"attachments\":[{\"name\":\"config.yaml\",\"mediaType\":\"application/yaml\",\"size\":13}],"
      << "\"metadata\":[{\"name\":\"run\",\"values\":{\"scenario\":\"healthy\",\"seed\":\"7\"}}]}\n";
  return out ? 0 : 1;
}
