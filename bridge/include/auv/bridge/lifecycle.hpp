#pragma once
/// The bridge's lifecycle, as ros2_control's hardware interfaces and autopilots have one: what the
/// thrusters are sent in each state, and every transition with its reason. Pure: no DDS, no I/O,
/// no clock (time is an argument, CLOCK_MONOTONIC ns), so it is tested alone.
///
///   unconfigured ─configure─▶ disarmed ─arm request─▶ armed ─fresh commands and a live device─▶ running
///                                  ▲                                                        │   ▲
///                                  └──────────── disarm (from any configured state) ─────────┘   │
///                                                                      stale commands or a silent device
///                                                                                  ▼   │ both back
///                                                                                failsafe
///
/// Only running sends calibrated widths (thrust_to_pwm, then slew_step from the last width);
/// every other state sends each thruster's neutral at once (a failsafe never waits on the slew
/// limit). A command never arms: arming is an explicit request, and commands count as fresh only
/// when received after it. Non-finite commands are refused whole and counted; they never reach a width.
#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "auv/core/device_state.hpp"
#include "auv/core/thruster_curve.hpp"
#include "auv/core/types.hpp"

namespace auv::bridge {

/// The lifecycle's states are core's DeviceState (the IDL's, ThrusterStatus.device_state).
using LifecycleState = DeviceState;

/// One change of state, for the log and the status topic.
struct Transition {
  LifecycleState from;  ///< state before
  LifecycleState to;    ///< state after
  std::string reason;   ///< why, in words ("arm requested by ops", "device silent", …)
};

/// Counters the node reports at the end.
struct LifecycleCounters {
  std::uint64_t commands_accepted = 0;   ///< finite commands taken
  std::uint64_t commands_nonfinite = 0;  ///< commands refused for a non-finite thrust (never sent)
  std::uint64_t failsafe_trips = 0;      ///< running → failsafe transitions
  std::uint64_t arms = 0;                ///< accepted arm requests that armed
  std::uint64_t disarms = 0;             ///< accepted disarm requests that disarmed
  std::int64_t running_ns = 0;           ///< time spent running (ns)
};

/// What the thrusters get at one step.
struct LifecycleOutput {
  std::array<double, kThrusters> pwm_us{};  ///< pulse widths to send (µs)
  Vec8 commanded = Vec8::Zero();            ///< thrust the thrusters were told (N): zero unless running
  bool failsafe = false;                    ///< true in failsafe (neutral because of a loss)
};

/// Age beyond which an arm/disarm request is refused (s): a request is an operator's act, now.
inline constexpr double kRequestMaxAgeS = 1.0;

/// Why an arm/disarm request must be refused before the lifecycle sees it, or empty: it is for
/// another vehicle, or its stamp (CLOCK_REALTIME ns) is more than kRequestMaxAgeS from now
/// (old, or from a clock that is ahead).
std::optional<std::string> request_refusal(int request_vehicle, std::int64_t stamp_ns, int our_vehicle,
                                           std::int64_t wall_now_ns);

/// The lifecycle of one bridge.
class Lifecycle {
 public:
  /// calibration: every thruster's curve; command_timeout_s: commands older than this are stale.
  Lifecycle(const Calibration& calibration, double command_timeout_s);

  /// The device is open and neutral: unconfigured → disarmed.
  std::optional<Transition> configure(std::int64_t now_ns);
  /// An explicit arm request (who: for the log): disarmed → armed. Refused (nullopt, *why set)
  /// when unconfigured; nothing to do when already armed, running or in failsafe.
  std::optional<Transition> arm(std::int64_t now_ns, const std::string& who, std::string* why = nullptr);
  /// A disarm request: any configured state → disarmed (nullopt when already disarmed or unconfigured).
  std::optional<Transition> disarm(std::int64_t now_ns, const std::string& who);
  /// A thrust command (N) received at now_ns; false (counted) when any element is not finite.
  bool command(const Vec8& thrust_n, std::int64_t now_ns);
  /// One send period at now_ns with the device alive or not: the state follows freshness and the
  /// device (armed → running, running ↔ failsafe), then the output is decided. Returns the
  /// transition, if any. No allocation unless a transition happens.
  std::optional<Transition> step(std::int64_t now_ns, bool device_alive);

  /// The current state.
  LifecycleState state() const { return state_; }
  /// The output of the last step (neutral before any).
  const LifecycleOutput& output() const { return out_; }
  /// Counters so far.
  const LifecycleCounters& counters() const { return counters_; }
  /// The neutral widths (µs).
  const std::array<double, kThrusters>& neutral() const { return neutral_; }

 private:
  std::optional<Transition> go(LifecycleState to, std::string reason);
  bool commands_fresh(std::int64_t now_ns) const;
  void send_neutral(bool failsafe);

  Calibration calibration_;
  std::int64_t timeout_ns_;
  std::array<double, kThrusters> neutral_{};
  LifecycleState state_ = LifecycleState::kUnconfigured;
  LifecycleOutput out_;
  Vec8 last_command_ = Vec8::Zero();
  std::optional<std::int64_t> last_command_ns_;  ///< when the newest finite command arrived
  std::optional<std::int64_t> armed_ns_;         ///< when the last arm request armed
  std::optional<std::int64_t> last_step_ns_;     ///< the previous step (slew's dt)
  LifecycleCounters counters_;
};

}  // namespace auv::bridge
