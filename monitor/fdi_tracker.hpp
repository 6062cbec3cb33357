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

/// One vehicle's motion estimate from its state and command samples.
class FdiTracker {
 public:
  /// Unpaired samples kept of each topic (the newest): a second of states at 1 kHz beyond which one
  /// unanswered is dropped.
  static constexpr std::size_t kMaxPending = 1024;

  /// The nominal model, B and the estimator's tuning from the configuration; one update per control period.
  explicit FdiTracker(const ScenarioConfig& c);
  /// A state sample; returns its simulated time (s) when its command had come first and it updated the estimate.
  std::optional<double> observe(const dds::StateSample& s);
  /// A command; returns the simulated time (s) of the state it answers when that state was waiting and the
  /// estimate was updated. A failsafe command answers a state already used and is ignored.
  std::optional<double> observe(const dds::CommandSample& c);
  /// The estimate after the last update; empty before the first.
  const std::optional<FdiEstimate>& estimate() const { return estimate_; }
  /// Pairs used so far.
  std::uint64_t updates() const { return updates_; }
  /// Simulated time (s) of the state of the last update; empty before the first.
  std::optional<double> last_update_t() const { return last_update_t_; }

 private:
  double update(std::uint64_t seq, const VehicleState& s, const Vec8& u);

  MotionFdi fdi_;
  double period_s_;
  std::map<std::uint64_t, VehicleState> states_;  // by seq: waiting for their command
  std::map<std::uint64_t, Vec8> commands_;        // by state_seq: waiting for their state
  std::optional<FdiEstimate> estimate_;
  std::uint64_t updates_ = 0;
  std::optional<double> last_update_t_;
};

}  // namespace auv::monitor
