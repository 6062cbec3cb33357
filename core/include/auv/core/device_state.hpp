#pragma once
/// The lifecycle of whatever drives the thrusters (the plant emulator, a hardware bridge), as
/// ros2_control's hardware interfaces and autopilots have one, and the requests that move it.
/// The IDL enums DeviceState and BridgeRequestKind list the same values in the same order.

namespace auv {

/// Lifecycle state of a thruster driver.
enum class DeviceState {
  kUnconfigured,  ///< no configuration or device yet: nothing is sent
  kDisarmed,      ///< configured, device open: neutral only
  kArmed,         ///< armed by an explicit request: neutral until fresh commands and a live device
  kRunning,       ///< commands fresh and device alive: calibrated outputs
  kFailsafe,      ///< was running; commands stale or device lost: neutral, reported, recovers by itself
};
inline constexpr int kDeviceStateCount = 5;  ///< enumerators of DeviceState

/// What an arm/disarm request asks.
enum class BridgeRequestKind { kArm, kDisarm };
inline constexpr int kBridgeRequestKindCount = 2;  ///< enumerators of BridgeRequestKind

/// The lower-case name of a state ("running").
constexpr const char* to_string(DeviceState s) {
  constexpr const char* kNames[kDeviceStateCount] = {"unconfigured", "disarmed", "armed", "running", "failsafe"};
  const int i = static_cast<int>(s);
  return i >= 0 && i < kDeviceStateCount ? kNames[i] : "?";
}

/// The lower-case name of a request ("arm").
constexpr const char* to_string(BridgeRequestKind k) { return k == BridgeRequestKind::kArm ? "arm" : "disarm"; }

}  // namespace auv
