// libFuzzer target: the thrust-table CSV parser of `auv-sim replay`. Any bytes either parse to a
// table (times finite, non-decreasing, from >= 0 to <= the limit; thrusts finite) or are refused
// with a ReplayInputError; anything else is a bug.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "fuzz_support.hpp"
#include "offline_run.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  auv::fuzz::only_throws<auv::sim::ReplayInputError>([&] {
    const double limit = auv::sim::kReplayDefaultMaxDurationS;
    const auv::sim::ThrustTable table = auv::sim::parse_thrust_table(in, "fuzz.csv", limit);
    if (table.times.empty() || table.times.size() != table.thrust.size()) auv::fuzz::fail("table sizes");
    for (std::size_t i = 0; i < table.times.size(); ++i) {
      const double t = table.times[i];
      if (!std::isfinite(t) || t < 0.0 || t > limit || (i > 0 && t < table.times[i - 1]))
        auv::fuzz::fail("row " + std::to_string(i) + ": time " + std::to_string(t) + " accepted");
      if (!table.thrust[i].allFinite()) auv::fuzz::fail("row " + std::to_string(i) + ": non-finite thrust accepted");
    }
  });
  return 0;
}
