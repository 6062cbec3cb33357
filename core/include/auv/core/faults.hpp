#pragma once
/// Thruster fault model τu = B E (sat(u) + Δu) (spec §2) and a timeline of fault events.
#include <array>
#include <cstdint>

#include "auv/core/types.hpp"

namespace auv {

/// What a fault does to one thruster.
enum class FaultKind : std::uint8_t {
  kEffectiveness,  ///< eᵢ ← value (0..1), reached linearly over ramp_s
  kBias,           ///< Δuᵢ ← value (N), reached linearly over ramp_s
  kStuck,          ///< output held at value (N) whatever the command
  kDead,           ///< eᵢ ← 0
  kIntermittent,   ///< eᵢ = value during the first half of every period_s, 1 otherwise
};

/// Thruster id meaning "every thruster".
inline constexpr int kAllThrusters = 0;
/// Most events one schedule holds (fixed size: no allocation in a plant step).
inline constexpr int kMaxFaultEvents = 32;

/// One fault event on the scenario timeline.
struct FaultEvent {
  int thruster = kAllThrusters;              ///< 1..8, or kAllThrusters
  FaultKind kind = FaultKind::kEffectiveness;
  double value = 1.0;                        ///< effectiveness (unitless), bias or stuck thrust (N)
  double start_s = 0.0;                      ///< onset (simulated s)
  double ramp_s = 0.0;                       ///< 0: abrupt; else linear transition time (s)
  double duration_s = 0.0;                   ///< 0: permanent; else the fault clears at start+duration
  double period_s = 1.0;                     ///< intermittent faults only: on/off period (s)
  bool announced = true;                     ///< false: a silent fault, the controller is not told
};

/// The thrusters' condition at one instant.
struct ThrusterFaultState {
  Vec8 effectiveness = Vec8::Ones();  ///< E = diag(e1..e8), 1 healthy, 0 dead
  Vec8 bias_n = Vec8::Zero();         ///< Δu (N)
  std::array<bool, kThrusters> stuck{};  ///< thruster output frozen at stuck_n
  Vec8 stuck_n = Vec8::Zero();        ///< the frozen output (N)
};

/// A time-ordered set of fault events; evaluation is allocation-free.
class FaultSchedule {
 public:
  /// Adds an event; false when the schedule is full or the event is malformed.
  bool add(const FaultEvent& event);
  /// Removes every event.
  void clear() { count_ = 0; }
  /// Number of events held.
  int size() const { return count_; }
  /// Event i (0 ≤ i < size()).
  const FaultEvent& event(int i) const { return events_[static_cast<std::size_t>(i)]; }
  /// Thruster condition at time t (s): events applied in start order, later ones overriding.
  ThrusterFaultState evaluate(double t) const;
  /// Earliest onset over all events, or a negative number when there is none.
  double first_onset_s() const;

 private:
  std::array<FaultEvent, kMaxFaultEvents> events_{};
  int count_ = 0;
};

/// Thrust each thruster really delivers: stuck ? stuckᵢ : eᵢ (sat(uᵢ) + Δuᵢ) (N).
Vec8 applied_thrust(const ThrusterFaultState& fault, const Vec8& command_n, double umax_n);

/// True when the event's fields are in range (thruster id, effectiveness in [0,1], finite times…).
bool fault_event_is_valid(const FaultEvent& event, const char** reason = nullptr);

}  // namespace auv
