#pragma once
/// auv-tap's commands (list, echo, hz), in the spirit of `ros2 topic`. Every wait is a WaitSet wait in short
/// slices, bounded by the caller's duration and ended early by SIGINT/SIGTERM (node::stop_requested).
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "auv/dds/dds.hpp"
#include "topics.hpp"

namespace auv::tap {

/// Exit status when --count samples (or --wait-for's writer) did not arrive within --duration, or echo's
/// first sample not within --timeout.
inline constexpr int kExitTimedOut = 3;

/// A read-only participant on one domain; it never writes, so tapping cannot disturb the stack.
class Tap {
 public:
  /// Joins domain, reading in the given partitions (none: the default one; a fleet's vehicle K is in
  /// vehicle-K); throws std::runtime_error on failure.
  explicit Tap(int domain, const std::vector<std::string>& partitions = {});

  /// Prints the six topics, their types, how many writers each has now and the QoS those writers offer
  /// (from discovery's DCPSPublication topic; "-" when none).
  /// Discovers for `duration`, or less once wait_for (if set) has a writer. Exit status (0, or kExitTimedOut).
  int list(std::chrono::nanoseconds duration, std::optional<TopicId> wait_for, std::FILE* out);

  /// Prints every sample of topic, one line each, until count samples, duration, or a signal.
  /// Exit status: 0, or kExitTimedOut when no sample arrived within timeout (an error names the topic and
  /// domain) or count was set and not reached before duration ran out.
  int echo(TopicId topic, std::optional<std::uint64_t> count, std::optional<std::chrono::nanoseconds> duration,
           std::chrono::nanoseconds timeout, std::FILE* out);

  /// Prints the arrival rate of topic once a second over the last `window`, until duration or a signal.
  /// source_time: use the writers' source timestamps instead of reception time. Exit status 0.
  int hz(TopicId topic, std::chrono::nanoseconds window, std::optional<std::chrono::nanoseconds> duration,
         bool source_time, std::FILE* out);

 private:
  template <class T>
  int echo_typed(const TopicInfo& topic, std::optional<std::uint64_t> count,
                 std::optional<std::chrono::nanoseconds> duration, std::chrono::nanoseconds timeout, std::FILE* out);
  template <class T>
  int hz_typed(const TopicInfo& topic, std::chrono::nanoseconds window,
               std::optional<std::chrono::nanoseconds> duration, bool source_time, std::FILE* out);

  int domain_;  // for messages
  dds::DomainParticipant participant_;
  dds::Subscriber subscriber_;  // every tap reader's parent: the partitions tapped
};

}  // namespace auv::tap
