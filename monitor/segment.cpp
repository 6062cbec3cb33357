#include "segment.hpp"

#include <filesystem>

namespace auv::monitor {

RunSegment choose_segment_dir(const std::string& out_dir) {
  namespace fs = std::filesystem;
  for (int n = 1;; ++n) {
    const fs::path dir = n == 1 ? fs::path(out_dir) : fs::path(out_dir) / ("segment-" + std::to_string(n));
    fs::create_directories(dir);
    if (fs::create_directory(dir / kTopicsDir)) return {dir.string(), n};  // false: an earlier recording's
  }
}

}  // namespace auv::monitor
