#pragma once
// Helpers of the MCAP tests: files as bytes, and a walk over a file's top-level records.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace auv::record::test {

inline std::string tmp_path(const std::string& name) {
  std::filesystem::create_directories(AUV_TEST_TMP_DIR);
  return std::string(AUV_TEST_TMP_DIR) + "/" + name;
}

inline std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

inline std::uint64_t le(const std::string& b, std::size_t at, std::size_t n) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(static_cast<unsigned char>(b.at(at + i))) << (8 * i);
  return v;
}

/// A top-level record: its opcode, where it starts and its content length.
struct RecordAt {
  int op;
  std::size_t at;
  std::uint64_t length;
};

/// The top-level records of a well-formed file (magic to closing magic).
inline std::vector<RecordAt> records_of(const std::string& b) {
  std::vector<RecordAt> out;
  for (std::size_t at = 8; at + 9 <= b.size() - 8;) {
    const RecordAt r{static_cast<unsigned char>(b[at]), at, le(b, at + 1, 8)};
    out.push_back(r);
    at += 9 + r.length;
  }
  return out;
}

}  // namespace auv::record::test
