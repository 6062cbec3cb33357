// Catch2 main of the monitor tests; the tap tests use the loopback DDS configuration (no multicast).
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>

#include <cstdlib>

namespace {
// Runs before main(), hence before any participant is created.
const bool kLoopbackConfigured = [] {
  setenv("CYCLONEDDS_URI", "file://" AUV_DDS_TEST_CONFIG, 1);
  return true;
}();
}  // namespace
