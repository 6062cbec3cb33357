#include "auv/io/cli.hpp"
#include "auv/node/runtime.hpp"

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <system_error>

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

namespace auv::node {
namespace {

std::atomic<bool> g_stop{false};
/// Added to CLOCK_REALTIME by wall_ns() (ns).
std::atomic<std::int64_t> g_wall_offset_ns{0};

/// The variable Cyclone DDS reads its configuration from.
constexpr const char* kDdsConfigVariable = "CYCLONEDDS_URI";
/// The stack's DDS configuration (loopback, no multicast, 1 s participant lease).
constexpr const char* kDefaultDdsConfig = AUV_DEFAULT_DDS_CONFIG;

extern "C" void on_signal(int) { g_stop.store(true); }

std::int64_t clock_ns(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace

void use_default_dds_config() {
  // setenv(…, 0) keeps a value the user chose; the library reads the variable at its first entity.
  const char* chosen = std::getenv(kDdsConfigVariable);
  if (chosen && *chosen) {
    spdlog::debug("DDS configuration: {} (from {})", chosen, kDdsConfigVariable);
    return;
  }
  std::error_code unreadable;  // a folder this user may not enter reads as missing, never throws
  if (!std::filesystem::exists(kDefaultDdsConfig, unreadable)) {
    spdlog::warn("{} is unset and {} is missing: Cyclone DDS uses its own defaults (set {} to the stack's)",
                 kDdsConfigVariable, kDefaultDdsConfig, kDdsConfigVariable);
    return;
  }
  setenv(kDdsConfigVariable, (std::string("file://") + kDefaultDdsConfig).c_str(), 1);
  spdlog::debug("DDS configuration: {} (default)", kDefaultDdsConfig);
}

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: blocking waits return so loops see the flag
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
}

bool stop_requested() { return g_stop.load(std::memory_order_relaxed); }

void request_stop() { g_stop.store(true); }

std::int64_t monotonic_ns() { return clock_ns(CLOCK_MONOTONIC); }

std::int64_t wall_ns() { return clock_ns(CLOCK_REALTIME) + g_wall_offset_ns.load(std::memory_order_relaxed); }

void set_wall_clock_offset_ns(std::int64_t offset_ns) { g_wall_offset_ns.store(offset_ns); }

void sleep_until_monotonic(std::int64_t deadline_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(deadline_ns % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    if (stop_requested()) return;
  }
}

void add_security_option(CLI::App& app, CommonOptions& o) {
  app.add_option("--secure", o.secure_dir,
                 "DDS Security credentials folder made by deploy/security/make-credentials.sh (this process "
                 "uses its own identity in it)")
      ->check(CLI::ExistingDirectory);
}

void add_common_options(CLI::App& app, CommonOptions& o) {
  app.add_option("--scenario", o.scenario, "scenario name (deploy/scenarios/NAME.yaml) or a YAML file")
      ->capture_default_str();
  app.add_option("--domain", o.domain, "DDS domain id (default: $AUV_DOMAIN, else 0)")->check(auv::io::cli::range(0, 232));
  app.add_option("--log-level", o.log_level, "trace, debug, info, warn, error")->capture_default_str();
  add_security_option(app, o);
  app.add_option("--clock-offset", o.clock_offset_s,
                 "seconds added to this process's wall clock (tests: a computer whose clock is off)")
      ->check(auv::io::cli::range(-3600.0, 3600.0));
}

void append_dds_config(const std::string& item) {
  const char* base = std::getenv(kDdsConfigVariable);
  const std::string uri = (base && *base ? std::string(base) + "," : std::string()) + item;
  setenv(kDdsConfigVariable, uri.c_str(), 1);
}

bool use_security_config(const std::string& secure_dir, const std::string& identity) {
  const std::filesystem::path fragment = std::filesystem::path(secure_dir) / identity / "security.xml";
  if (!std::filesystem::exists(fragment)) {
    spdlog::error("--secure {}: {} is missing (no credentials for identity '{}': run "
                  "deploy/security/make-credentials.sh)",
                  secure_dir, fragment.string(), identity);
    return false;
  }
  append_dds_config("file://" + std::filesystem::absolute(fragment).string());
  spdlog::info("DDS Security: identity '{}' from {}", identity, secure_dir);
  return true;
}

int setup_process(const std::string& name, const CommonOptions& o) {
  auto logger = spdlog::stderr_color_mt(name);
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%n] [%^%l%$] %v");
  spdlog::set_level(spdlog::level::from_str(o.log_level));
  use_default_dds_config();
  if (!o.secure_dir.empty() && !use_security_config(o.secure_dir, name)) std::exit(2);
  if (o.clock_offset_s != 0.0) {
    set_wall_clock_offset_ns(static_cast<std::int64_t>(std::llround(o.clock_offset_s * 1e9)));
    spdlog::warn("wall clock offset by {:+.3f} s (--clock-offset)", o.clock_offset_s);
  }
  int domain = o.domain;
  if (domain < 0) {
    const char* env = std::getenv("AUV_DOMAIN");
    domain = env && *env ? std::atoi(env) : 0;
  }
  return domain;
}

bool RateLimiter::allow() {
  const std::int64_t now = monotonic_ns();
  if (last_ns_ >= 0 && now - last_ns_ < interval_ns_) {
    ++held_;
    return false;
  }
  last_ns_ = now;
  suppressed_ = held_;
  held_ = 0;
  return true;
}

void PeriodStats::add(std::int64_t p) {
  ++n_;
  const double d = static_cast<double>(p) - mean_;
  mean_ += d / static_cast<double>(n_);
  m2_ += d * (static_cast<double>(p) - mean_);
  if (p > max_) max_ = p;
}

std::int64_t PeriodStats::jitter_ns() const {
  return n_ > 1 ? static_cast<std::int64_t>(std::sqrt(m2_ / static_cast<double>(n_ - 1))) : 0;
}

}  // namespace auv::node
