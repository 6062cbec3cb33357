#include "auv/bridge/mavlink_device.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

#include "auv/bridge/mavlink.hpp"
#include "auv/io/config.hpp"

namespace auv::bridge {

namespace mav = mavlink;

// ---------------------------------------------------------------------------------- validation

namespace {

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

/// Checks every number of a field list against its Field's range (the list is the one place the
/// ranges are written).
class RangeChecker {
 public:
  RangeChecker(std::string file, std::string key) : file_(std::move(file)), key_(std::move(key)) {}
  void field(const io::Field& f, double& x) const { check(f, f.key, x); }
  void field(const io::Field& f, int& x) const { check(f, f.key, x); }
  template <std::size_t N>
  void field(const io::Field& f, std::array<int, N>& xs) const {
    for (std::size_t i = 0; i < N; ++i) check(f, std::string(f.key) + "[" + std::to_string(i) + "]", xs[i]);
  }
  template <class E, std::enable_if_t<std::is_enum_v<E>, int> = 0>
  void field(const io::Field&, E&) const {}  // the loader only produces named values

 private:
  void check(const io::Field& f, const std::string& k, double x) const {
    if (!std::isfinite(x)) throw io::ConfigError(file_, key_ + "." + k, "must be a finite number");
    if (!f.range.contains(x))
      throw io::ConfigError(file_, key_ + "." + k,
                            "must be within [" + number_text(f.range.lo) + ", " + number_text(f.range.hi) + "]" +
                                (*f.unit ? std::string(" ") + f.unit : std::string()) + ", got " + number_text(x));
  }
  std::string file_, key_;
};

}  // namespace

void validate(const MavlinkDeviceConfig& config, const std::string& file, const std::string& key) {
  MavlinkDeviceConfig c = config;
  RangeChecker check(file, key);
  visit_fields(check, c);
  const bool actuator = c.message == MavlinkCommand::kActuatorTarget;
  for (std::size_t i = 0; i < c.channel.size(); ++i) {
    const std::string ki = key + ".channel[" + std::to_string(i) + "]";
    if (actuator && c.channel[i] > kActuatorControls)
      throw io::ConfigError(file, ki, "actuator_target has controls 1..8, got " + std::to_string(c.channel[i]));
    for (std::size_t j = 0; j < i; ++j)
      if (c.channel[j] == c.channel[i])
        throw io::ConfigError(file, ki, "channel " + std::to_string(c.channel[i]) + " is already thruster " +
                                            std::to_string(j + 1) + "'s");
  }
  for (std::size_t i = 0; i < c.servo.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (c.servo[j] == c.servo[i])
        throw io::ConfigError(file, key + ".servo[" + std::to_string(i) + "]",
                              "output " + std::to_string(c.servo[i]) + " is already thruster " + std::to_string(j + 1) + "'s");
  if (c.sysid == c.target_sysid && c.compid == c.target_compid)
    throw io::ConfigError(file, key + ".compid", "our (sysid, compid) must differ from the autopilot's (target_sysid, target_compid)");
}

// ---------------------------------------------------------------------------------- the device

namespace {

class MavlinkDevice final : public ThrusterDevice {
 public:
  MavlinkDevice(const MavlinkDeviceConfig& config, const Calibration& calibration, std::unique_ptr<ByteLink> link)
      : config_(config),
        calibration_(calibration),
        link_(std::move(link)),
        timeout_ns_(static_cast<std::int64_t>(std::llround(config.timeout_s * 1e9))) {}

  bool send(const std::array<double, kThrusters>& pwm_us, std::int64_t now_ns) noexcept override {
    std::array<double, kThrusters> width{};
    for (std::size_t i = 0; i < width.size(); ++i) {
      const ThrusterCalibration& c = calibration_.thrusters[i];
      const double w = std::isfinite(pwm_us[i]) ? pwm_us[i] : c.neutral_us;
      width[i] = std::clamp(w, c.min_us, c.max_us);
    }
    bool ok = false;
    if (config_.message == MavlinkCommand::kRcOverride) {
      mav::RcChannelsOverride m;  // every channel "ignore" until set
      m.target_system = static_cast<std::uint8_t>(config_.target_sysid);
      m.target_component = static_cast<std::uint8_t>(config_.target_compid);
      for (std::size_t i = 0; i < width.size(); ++i) {
        // RC_CHANNELS_OVERRIDE carries whole µs: what is commanded is what the wire holds.
        width[i] = std::round(width[i]);
        m.chan_raw[static_cast<std::size_t>(config_.channel[i] - 1)] = static_cast<std::uint16_t>(width[i]);
      }
      ok = write(m);
    } else {
      mav::SetActuatorControlTarget m;
      m.time_usec = static_cast<std::uint64_t>(std::max<std::int64_t>(now_ns, 0) / 1000);
      m.group_mlx = 0;
      m.target_system = static_cast<std::uint8_t>(config_.target_sysid);
      m.target_component = static_cast<std::uint8_t>(config_.target_compid);
      for (std::size_t i = 0; i < width.size(); ++i)
        m.controls[static_cast<std::size_t>(config_.channel[i] - 1)] =
            static_cast<float>(pwm_to_normalised(calibration_.thrusters[i], width[i]));
      ok = write(m);
    }
    for (std::size_t i = 0; i < width.size(); ++i) {
      Output& o = outputs_[i];
      if (!o.commanded) {
        o.lo = o.hi = width[i];
      } else {
        o.lo = std::min(o.lo, width[i]);
        o.hi = std::max(o.hi, width[i]);
      }
      o.commanded = width[i];
    }
    return ok;
  }

  void poll(std::int64_t now_ns, std::int64_t timeout_ns) noexcept override {
    now_ns_ = now_ns;
    if (!last_heartbeat_sent_ || now_ns - *last_heartbeat_sent_ >= kHeartbeatPeriodNs) {
      mav::Heartbeat hb;
      hb.type = kMavTypeOnboardController;
      hb.autopilot = kMavAutopilotInvalid;
      hb.system_status = kMavStateActive;
      write(hb);
      // Scheduled from the last one, not from now: a late poll does not drift the 1 Hz.
      last_heartbeat_sent_ = last_heartbeat_sent_ && now_ns - *last_heartbeat_sent_ < 2 * kHeartbeatPeriodNs
                                 ? *last_heartbeat_sent_ + kHeartbeatPeriodNs
                                 : now_ns;
    }
    auto on_frame = [this](const mav::Frame& f) { accept(f); };
    // Drain what has arrived (bounded, so a flood cannot hold the caller's loop).
    for (int reads = 0; reads < kMaxReadsPerPoll; ++reads) {
      const long n = link_->read(buf_.data(), buf_.size(), reads == 0 ? timeout_ns : 0);
      if (n < 0) {
        note_link(false);
        break;
      }
      note_link(true);
      if (n == 0) break;
      parser_.feed(buf_.data(), static_cast<std::size_t>(n), on_frame);
      if (link_->datagrams()) parser_.end_of_input(on_frame);
    }
    const mav::ParserStats& s = parser_.stats();
    counters_.bad_crc = s.bad_crc;
    counters_.malformed = s.signed_refused + s.bad_flags + s.truncated;
    counters_.lost = seq_.stats().lost;
  }

  const DeviceFeedback& feedback() const override { return feedback_; }
  const DeviceCounters& counters() const override { return counters_; }

  bool alive(std::int64_t now_ns) const override {
    return link_->up() && last_heartbeat_heard_ && now_ns - *last_heartbeat_heard_ <= timeout_ns_;
  }

  std::string describe() const override {
    const char* what = config_.message == MavlinkCommand::kRcOverride ? "rc_override" : "actuator_target";
    return std::string("mavlink ") + what + " over " + link_->describe() + " (sysid " + std::to_string(config_.sysid) +
           ", autopilot " + std::to_string(config_.target_sysid) + "/" + std::to_string(config_.target_compid) + ")";
  }

 private:
  static constexpr int kMaxReadsPerPoll = 64;

  /// What is known of one thruster's output, for the SERVO_OUTPUT_RAW comparison.
  struct Output {
    std::optional<double> commanded;  ///< the last width sent (µs)
    double lo = 0.0, hi = 0.0;        ///< range of widths in effect since the previous report (µs)
    int disagreeing = 0;              ///< consecutive reports outside that range
  };

  template <class M>
  bool write(const M& m) noexcept {
    const mav::EncodedFrame f = mav::encode(m, static_cast<std::uint8_t>(config_.sysid),
                                            static_cast<std::uint8_t>(config_.compid), seq_out_);
    ++seq_out_;  // wraps at 256, as MAVLink's counter does; a refused write still used its number
    const bool ok = link_->write(f.data(), f.size);
    note_link(link_->up());
    if (ok) ++counters_.frames_sent;
    return ok;
  }

  void note_link(bool up) noexcept {
    if (link_was_up_ && !up) ++counters_.link_down;
    link_was_up_ = up;
  }

  void accept(const mav::Frame& f) noexcept {
    if (f.header.sysid != config_.target_sysid || f.header.compid != config_.target_compid) {
      ++counters_.wrong_source;
      return;
    }
    if (!seq_.observe(f.header.sysid, f.header.compid, f.header.seq).accepted()) {
      ++counters_.replayed;
      return;
    }
    ++counters_.frames_received;
    feedback_.last_heard_ns = now_ns_;
    if (f.header.msgid == mav::Heartbeat::kId) {
      last_heartbeat_heard_ = now_ns_;
    } else if (const std::optional<mav::ServoOutputRaw> s = mav::decode<mav::ServoOutputRaw>(f)) {
      report(*s);
    }
  }

  /// One SERVO_OUTPUT_RAW: each thruster's output, and the comparison with what was commanded.
  /// The autopilot may be one report behind (RC passthrough latency plus the stream's period): an
  /// output agrees when it is within tolerance of any width in effect since the previous report,
  /// and a disagreement counts only when the next report of that output still disagrees.
  void report(const mav::ServoOutputRaw& s) noexcept {
    for (std::size_t i = 0; i < outputs_.size(); ++i) {
      const int n = config_.servo[i] - 1;
      if (n / 16 != s.port) continue;  // this output is in the other port's message
      const std::uint16_t raw = s.servo_raw[static_cast<std::size_t>(n % 16)];
      ThrusterMeasurement& m = feedback_.thrusters[i];
      Output& o = outputs_[i];
      if (raw == 0) {  // 0: the output is not in use (or not reported)
        m.output_us.reset();
        o.disagreeing = 0;
      } else {
        m.output_us = raw;
        if (o.commanded) {
          const double tol = config_.output_tolerance_us;
          const bool agrees = raw >= o.lo - tol && raw <= o.hi + tol;
          o.disagreeing = agrees ? 0 : o.disagreeing + 1;
          if (o.disagreeing >= 2) ++counters_.output_mismatches;
        }
      }
      if (o.commanded) o.lo = o.hi = *o.commanded;
    }
  }

  MavlinkDeviceConfig config_;
  Calibration calibration_;
  std::unique_ptr<ByteLink> link_;
  std::int64_t timeout_ns_;
  mav::Parser parser_;
  mav::SequenceTracker seq_;
  std::uint8_t seq_out_ = 0;
  std::array<std::uint8_t, 2048> buf_{};  ///< one datagram (MAVLink routers send one frame each; larger ones are cut and counted by the link)
  std::array<Output, kThrusters> outputs_{};
  DeviceFeedback feedback_;
  DeviceCounters counters_;
  std::optional<std::int64_t> last_heartbeat_sent_, last_heartbeat_heard_;
  std::int64_t now_ns_ = 0;
  bool link_was_up_ = true;
};

}  // namespace

std::unique_ptr<ThrusterDevice> make_mavlink_device(const MavlinkDeviceConfig& config, const Calibration& calibration,
                                                    std::unique_ptr<ByteLink> link) {
  return std::make_unique<MavlinkDevice>(config, calibration, std::move(link));
}

}  // namespace auv::bridge
