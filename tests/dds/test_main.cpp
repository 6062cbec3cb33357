// Catch2 main of the DDS tests. Every test process uses the loopback configuration (no multicast needed);
// children spawned by the tests inherit it.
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
