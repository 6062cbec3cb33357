#pragma once
/// What every process of the stack shares: shutdown signals, clocks, logging and the common CLI.
#include <atomic>
#include <cstdint>
#include <string>

namespace CLI {
class App;
}

namespace auv::node {

/// Installs SIGINT/SIGTERM handlers that only set a flag (async-signal-safe).
void install_signal_handlers();
/// True once SIGINT or SIGTERM arrived.
bool stop_requested();
/// Sets the stop flag (tests, fatal errors).
void request_stop();

/// CLOCK_MONOTONIC now (ns): loop timing.
std::int64_t monotonic_ns();
/// CLOCK_REALTIME now (ns) plus the process's configured clock offset (--clock-offset, 0 by
/// default): stamps that cross processes, and so cross computers whose clocks may differ.
std::int64_t wall_ns();
/// Sets the offset wall_ns() adds (ns): a test stands in for a computer whose clock is off.
void set_wall_clock_offset_ns(std::int64_t offset_ns);
/// Sleeps until the absolute CLOCK_MONOTONIC time (ns); returns early on a signal.
void sleep_until_monotonic(std::int64_t deadline_ns);

/// Lockstep: how long a process yield-polls for the other end's answer before it blocks on its waitset (ns). The
/// answer usually comes within ~100 µs, and a waitset wake-up costs as much again (bench/README.md, "The lockstep
/// yield-poll": in the four-process stack it neither helps nor hurts).
inline constexpr std::int64_t kLockstepPollNs = 300'000;

/// Options every process takes.
struct CommonOptions {
  std::string scenario = "fault1";  ///< scenario name or YAML file
  int domain = -1;                  ///< DDS domain id; -1: $AUV_DOMAIN or 0
  std::string log_level = "info";   ///< spdlog level
  std::string secure_dir;           ///< DDS Security credentials folder (make-credentials.sh); "" = none
  double clock_offset_s = 0.0;      ///< added to this process's wall clock (s): tests of clock skew
};

/// Adds --secure DIR (DDS Security credentials) to app: tools with their own options take it too.
void add_security_option(CLI::App& app, CommonOptions& options);

/// Adds --scenario, --domain, --log-level, --secure and --clock-offset to app.
void add_common_options(CLI::App& app, CommonOptions& options);

/// Points CYCLONEDDS_URI at the project's deploy/cyclonedds-loopback.xml (path compiled in) unless
/// it is set: every process and tool, and so deploy/launch.sh's stack, finds the same peers without
/// a hint. Call before the first DDS entity.
void use_default_dds_config();

/// Appends one item (file://PATH or inline <CycloneDDS> XML) to CYCLONEDDS_URI, which Cyclone merges in order.
/// Call before the first DDS entity.
void append_dds_config(const std::string& item);

/// With credentials (--secure DIR): appends DIR/<identity>/security.xml, the <Security> fragment
/// make-credentials.sh wrote for this process's identity, to CYCLONEDDS_URI (Cyclone merges a
/// comma-separated list). Returns false (and logs why) when the fragment is missing.
bool use_security_config(const std::string& secure_dir, const std::string& identity);

/// Sets up spdlog (stderr, "[time] [name] [level] msg"), the DDS configuration
/// (use_default_dds_config, then use_security_config with name as the identity), the clock offset,
/// and returns the resolved domain id. Exits 2 when the credentials are unusable.
int setup_process(const std::string& name, const CommonOptions& options);

/// Lets through at most one event per interval; counts the ones it held back.
class RateLimiter {
 public:
  /// interval_ns between events let through.
  explicit RateLimiter(std::int64_t interval_ns = 1'000'000'000) : interval_ns_(interval_ns) {}
  /// True when this event may be logged; suppressed() tells how many were held back before it.
  bool allow();
  /// Events held back since the last one allowed.
  std::uint64_t suppressed() const { return suppressed_; }

 private:
  std::int64_t interval_ns_;
  std::int64_t last_ns_ = -1;
  std::uint64_t suppressed_ = 0;
  std::uint64_t held_ = 0;
};

/// Running statistics of a loop period (Welford): mean, standard deviation (jitter), max.
class PeriodStats {
 public:
  /// Adds one measured period (ns).
  void add(std::int64_t period_ns);
  /// Mean period (ns).
  std::int64_t mean_ns() const { return static_cast<std::int64_t>(mean_); }
  /// Standard deviation (ns).
  std::int64_t jitter_ns() const;
  /// Longest period (ns).
  std::int64_t max_ns() const { return max_; }
  /// Periods added.
  std::uint64_t count() const { return n_; }

 private:
  std::uint64_t n_ = 0;
  double mean_ = 0.0;
  double m2_ = 0.0;
  std::int64_t max_ = 0;
};

}  // namespace auv::node
