#pragma once
/// A thruster device with nothing behind it, like ros2_control's mock_components GenericSystem:
/// it reports as output exactly what it was sent and is alive unless told to go silent. Tests
/// (and a dry run of the stack) put it in the bridge's place of an autopilot or a board.
#include <cstdint>
#include <optional>
#include <string>

#include "auv/bridge/device.hpp"
#include "auv/io/config_fields.hpp"

namespace auv::bridge {

/// The mock's configuration (`device: {protocol: mock, …}`).
struct MockDeviceConfig {
  /// Go silent this long after the first non-neutral send (s); empty: never. A scripted loss for tests.
  std::optional<double> silent_after_s;
  double silent_for_s = 0.0;  ///< how long the scripted silence lasts (s); 0: for ever
};

/// The field list of MockDeviceConfig (the bridge config loader walks it).
template <class V>
void visit_fields(V& v, MockDeviceConfig& c) {
  v.field(io::Field{"silent_after_s", "s", io::non_negative(io::kMaxDurationS),
                    "go silent this long after the first non-neutral send (absent: never)"},
          c.silent_after_s);
  v.field(io::Field{"silent_for_s", "s", io::non_negative(io::kMaxDurationS), "length of that silence (0: for ever)"},
          c.silent_for_s);
}

/// The mock device.
class MockDevice final : public ThrusterDevice {
 public:
  /// neutral_us: each thruster's neutral (what "non-neutral" is measured against).
  MockDevice(const MockDeviceConfig& config, const std::array<double, kThrusters>& neutral_us);
  bool send(const std::array<double, kThrusters>& pwm_us, std::int64_t now_ns) override;
  void poll(std::int64_t now_ns, std::int64_t timeout_ns) override;
  const DeviceFeedback& feedback() const override { return feedback_; }
  const DeviceCounters& counters() const override { return counters_; }
  bool alive(std::int64_t now_ns) const override;
  std::string describe() const override;

  /// Tests: go silent now (no feedback, not alive) or speak again.
  void set_silent(bool silent) { forced_silent_ = silent; }

 private:
  bool silent(std::int64_t now_ns) const;

  MockDeviceConfig config_;
  std::array<double, kThrusters> neutral_{};
  DeviceFeedback feedback_{};
  DeviceCounters counters_{};
  bool forced_silent_ = false;
  std::optional<std::int64_t> first_active_ns_;  ///< first send that was not neutral
};

}  // namespace auv::bridge
