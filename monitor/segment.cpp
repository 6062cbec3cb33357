#include "segment.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "auv/record/run_recording.hpp"

namespace auv::monitor {

RunSegment choose_segment_dir(const std::string& out_dir) {
  namespace fs = std::filesystem;
  for (int n = 1;; ++n) {
    const fs::path dir = n == 1 ? fs::path(out_dir) : fs::path(out_dir) / ("segment-" + std::to_string(n));
    fs::create_directories(dir);
    const fs::path marker = dir / record::kRunMcapFile;
    const int fd = ::open(marker.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd >= 0) {
      ::close(fd);
      return {dir.string(), n};
    }
    if (errno != EEXIST) throw std::runtime_error(marker.string() + ": cannot create: " + std::strerror(errno));
  }
}

}  // namespace auv::monitor
