#pragma once
/// The exit-status policy every executable shares: a configuration that does not validate exits 2
/// (the message names file, key and reason), any other failure exits 1 — logged, never a crash.
#include <exception>

#include <spdlog/spdlog.h>

#include "auv/io/config.hpp"

namespace auv::io {

/// Exit status for a configuration that did not validate.
inline constexpr int kExitInvalidConfig = 2;

/// Runs body() and maps what it throws to the exit statuses above; returns body's own status.
template <class F>
int run_checked(F&& body) {
  try {
    return body();
  } catch (const ConfigError& e) {
    spdlog::error("invalid configuration: {}", e.what());
    return kExitInvalidConfig;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}

}  // namespace auv::io
