#pragma once
/// The motion estimator (core/motion_fdi.hpp) fed from the stack's topics: each ThrusterCommand is paired
/// with the VehicleState it answers (its state_seq), whichever of the two arrives first, and each pair is
/// one estimator update, as an offline run makes it after each control step. Pure logic (no DDS).
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>

#include "auv/core/motion_fdi.hpp"
#include "auv/core/scenario.hpp"
#include "auv/dds/conversion.hpp"

namespace auv::monitor {

/// One update of the estimator: the simulated time (s) of the state it used, and the estimate after it.
struct FdiUpdate {
  double t;
  FdiEstimate estimate;
};

/// One vehicle's motion estimate from its state and command samples.
class FdiTracker {
 public:
  /// Unpaired samples kept of each topic (the newest): a second of states at 1 kHz beyond which one
  /// unanswered is dropped.
  static constexpr std::size_t kMaxPending = 1024;

  /// The nominal model, B and the estimator's tuning from the configuration; one update per control period.
  explicit FdiTracker(const ScenarioConfig& c);
  /// A state sample; the update it made when its command had come first, else empty.
  std::optional<FdiUpdate> observe(const dds::StateSample& s);
  /// A command; the update it made when the state it answers was waiting, else empty. A failsafe command
  /// answers a state already used and is ignored.
  std::optional<FdiUpdate> observe(const dds::CommandSample& c);
  /// The estimate after the last update; empty before the first.
  const std::optional<FdiEstimate>& estimate() const { return estimate_; }
  /// Pairs used so far.
  std::uint64_t updates() const { return updates_; }

 private:
  FdiUpdate update(std::uint64_t seq, const VehicleState& s, const Vec8& u);

  MotionFdi fdi_;
  double period_s_;
  std::map<std::uint64_t, VehicleState> states_;  // by seq: waiting for their command
  std::map<std::uint64_t, Vec8> commands_;        // by state_seq: waiting for their state
  std::optional<FdiEstimate> estimate_;
  std::uint64_t updates_ = 0;
};

}  // namespace auv::monitor
