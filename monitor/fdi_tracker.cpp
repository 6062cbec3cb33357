#include "fdi_tracker.hpp"

namespace auv::monitor {
namespace {

/// Keeps a pending map to its newest kMaxPending entries.
template <class Map>
void trim(Map& m) {
  while (m.size() > FdiTracker::kMaxPending) m.erase(m.begin());
}

}  // namespace

FdiTracker::FdiTracker(const ScenarioConfig& c)
    : fdi_(nominal_model(c), thruster_matrix(c), motion_fdi_params(c)), period_s_(1.0 / c.controller_rate_hz) {}

std::optional<FdiUpdate> FdiTracker::observe(const dds::StateSample& s) {
  if (const auto it = commands_.find(s.seq); it != commands_.end()) {
    const Vec8 u = it->second;
    return update(s.seq, s.state, u);
  }
  states_[s.seq] = s.state;
  trim(states_);
  return std::nullopt;
}

std::optional<FdiUpdate> FdiTracker::observe(const dds::CommandSample& c) {
  if (c.status != ControlStatus::kOk) return std::nullopt;  // zero thrust: no law step answered a new state
  if (const auto it = states_.find(c.state_seq); it != states_.end()) {
    const VehicleState s = it->second;
    return update(c.state_seq, s, c.u);
  }
  commands_[c.state_seq] = c.u;
  trim(commands_);
  return std::nullopt;
}

FdiUpdate FdiTracker::update(std::uint64_t seq, const VehicleState& s, const Vec8& u) {
  // Everything up to this pair is done with: an older state unanswered by now never will be (a realtime
  // controller skipped it), and the estimator runs forward in time only.
  states_.erase(states_.begin(), states_.upper_bound(seq));
  commands_.erase(commands_.begin(), commands_.upper_bound(seq));
  fdi_.update(s, u, period_s_);
  estimate_ = fdi_.estimate();
  ++updates_;
  return FdiUpdate{s.t, *estimate_};
}

}  // namespace auv::monitor
