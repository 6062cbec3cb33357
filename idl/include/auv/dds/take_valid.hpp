#pragma once
/// The one take → validate → count loop of every reader of the stack (monitor, plant, auv-tap, controller).
#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>

#include <spdlog/spdlog.h>

#include "auv/dds/conversion.hpp"
#include "auv/dds/reader.hpp"
#include "auv/node/runtime.hpp"

namespace auv::dds {

/// Where refused samples go: counted in *count and warned about at most once per limiter interval
/// ("rejected a <what>: <reason> (<n> more held back)"). Holds references: the node owns both.
struct RejectCounter {
  std::uint64_t& count;        ///< refused samples so far
  node::RateLimiter& limiter;  ///< rate of the warning
  const char* what;            ///< the reader, for the log ("thruster command")
  /// Counts one refused sample and maybe logs why.
  template <class Msg>
  void operator()(const Msg&, const std::string& why) const {
    ++count;
    if (limiter.allow()) spdlog::warn("rejected a {}: {} ({} more held back)", what, why, limiter.suppressed());
  }
};

/// Takes every available sample of reader and converts it with from_msg (conversion.hpp). A valid one
/// goes to on_valid(const Sample&) — or on_valid(const Sample&, const Msg&) when the raw sample is wanted
/// too, or on_valid(const Sample&, const Msg&, const dds_sample_info_t&) for the writer's publication_handle
/// (per-writer sequences); a refused one to on_reject(const Msg&, const std::string& reason) (e.g. a RejectCounter) and never
/// further. With max, it stops after about max samples and *more says whether the reader may hold more.
/// Returns the number of valid samples. Throws what take_each throws (a DDS error).
template <class Msg, class OnValid, class OnReject>
std::size_t take_valid(DataReader<Msg>& reader, OnValid&& on_valid, OnReject&& on_reject,
                       std::size_t max = std::numeric_limits<std::size_t>::max(), bool* more = nullptr) {
  std::size_t valid = 0;
  std::string why;
  reader.take_each([&](const Msg& m, const dds_sample_info_t& info) {
    const auto s = from_msg(m, &why);
    if (!s) {
      on_reject(m, why);
      return;
    }
    ++valid;
    using Sample = std::decay_t<decltype(*s)>;
    if constexpr (std::is_invocable_v<OnValid&, const Sample&, const Msg&, const dds_sample_info_t&>)
      on_valid(*s, m, info);
    else if constexpr (std::is_invocable_v<OnValid&, const Sample&, const Msg&>)
      on_valid(*s, m);
    else
      on_valid(*s);
  }, max, more);
  return valid;
}

}  // namespace auv::dds
