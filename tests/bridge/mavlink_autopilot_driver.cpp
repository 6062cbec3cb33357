// The C++ half of bridge_mavlink_autopilot (tests/bridge/peer/run_autopilot.sh): the MAVLink
// device, over UDP, in front of node-mavlink playing the autopilot (peer/autopilot.js).
//   mavlink_autopilot_driver --message rc_override|actuator_target --remote 127.0.0.1:PORT
//                            --calibration t200.yaml --json STEPS.json
// It writes the scripted thrusts and what the calibration makes of them (the exact wire values
// the peer must decode, the outputs the peer reports back) to STEPS.json BEFORE its first frame,
// then:
//   1. polls until the device is alive (the peer's HEARTBEAT);
//   2. sends each step and waits until SERVO_OUTPUT_RAW shows that step's widths (one step
//      is reported wrong twice: one output_mismatch);
//   3. waits until the peer's corrupted frame, wrong-sysid frame and replayed frame are each
//      counted, and checks none of them changed the outputs;
//   4. the peer is silent from then on: checks the device reports not alive within timeout_s.
// send() and poll() must not allocate. No fixed sleeps: every wait is a poll() with a timeout.
// Exit status: 0 passed, 1 a check failed (each printed), 2 usage.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "auv/bridge/mavlink.hpp"
#include "auv/bridge/mavlink_device.hpp"
#include "auv/bridge/udp_link.hpp"
#include "auv/core/thruster_curve.hpp"
#include "auv/io/calibration.hpp"
#include "auv/io/cli.hpp"
#include "auv/io/config.hpp"

#include "../support/allocation_counter.hpp"

namespace bridge = auv::bridge;
using Widths = std::array<double, auv::kThrusters>;

namespace {

constexpr std::size_t kSteps = 300;       ///< enough for our sequence numbers to wrap
constexpr std::size_t kMisreported = 150; ///< the step the peer reports wrong, twice
constexpr std::uint16_t kMisreportUs = 1990;  ///< what it reports for thruster 1 then (beyond max_us)

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

/// One scripted step: the thrusts and everything the calibration makes of them.
struct Step {
  Widths thrust{};                        ///< N
  Widths width{};                         ///< thrust_to_pwm (µs), what send() is given
  std::array<double, 18> chan{};          ///< RC_CHANNELS_OVERRIDE chan1..18 as the wire must hold them
  std::array<double, 8> controls{};       ///< SET_ACTUATOR_CONTROL_TARGET controls (float, as sent)
  std::array<std::uint16_t, 16> servo{};  ///< the outputs the peer reports (port 0)
  bool misreport = false;                 ///< the peer reports thruster 1 at kMisreportUs, twice
};

/// Thrusts covering the curve: zero, the dead band's edges, interpolated points, beyond the ends
/// (clamped), both directions; thruster 1 alternates sign so that consecutive steps differ.
std::vector<Step> script(const auv::Calibration& cal, const bridge::MavlinkDeviceConfig& cfg) {
  const double special[] = {0.0, 0.3, -0.3, 60.0, -50.0, 51.48, -40.21, 1e-9};
  std::vector<Step> steps(kSteps);
  for (std::size_t k = 0; k < kSteps; ++k) {
    Step& s = steps[k];
    for (std::size_t i = 0; i < auv::kThrusters; ++i) {
      const double wave = 45.0 * std::sin(0.037 * static_cast<double>(k) + 0.8 * static_cast<double>(i));
      s.thrust[i] = (k + i) % 11 == 0 ? special[(k / 11 + i) % 8] : wave;
    }
    s.thrust[0] = (k % 2 ? -1.0 : 1.0) * (2.0 + static_cast<double>(k % 37));
    s.chan.fill(0.0);
    for (std::size_t c = 0; c < 8; ++c) s.chan[c] = bridge::mavlink::RcChannelsOverride::kIgnore1to8;
    for (std::size_t i = 0; i < auv::kThrusters; ++i) {
      const auv::ThrusterCalibration& c = cal.thrusters[i];
      s.width[i] = auv::thrust_to_pwm(c, s.thrust[i]);
      const auto ch = static_cast<std::size_t>(cfg.channel[i] - 1);
      const double rounded = std::round(s.width[i]);
      s.chan[ch] = rounded;
      if (ch < 8) s.controls[ch] = static_cast<float>(auv::pwm_to_normalised(c, s.width[i]));
      s.servo[static_cast<std::size_t>(cfg.servo[i] - 1)] = static_cast<std::uint16_t>(rounded);
    }
    s.misreport = k == kMisreported;
  }
  return steps;
}

template <std::size_t N, class T>
void json_array(std::ostream& out, const std::array<T, N>& a) {
  out << '[';
  for (std::size_t i = 0; i < N; ++i) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", static_cast<double>(a[i]));
    out << (i ? ", " : "") << buf;
  }
  out << ']';
}

bool write_json(const std::string& path, const bridge::MavlinkDeviceConfig& cfg, const std::vector<Step>& steps) {
  std::ofstream out(path);
  const bool rc = cfg.message == bridge::MavlinkCommand::kRcOverride;
  out << "{\n  \"message\": \"" << (rc ? "rc_override" : "actuator_target") << "\", \"msgid\": " << (rc ? 70 : 139)
      << ", \"sysid\": " << cfg.sysid << ", \"compid\": " << cfg.compid << ", \"target_sysid\": " << cfg.target_sysid
      << ", \"target_compid\": " << cfg.target_compid << ", \"misreport_servo\": " << cfg.servo[0]
      << ", \"misreport_us\": " << kMisreportUs << ",\n  \"steps\": [\n";
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const Step& s = steps[k];
    out << "    {\"thrust\": ";
    json_array(out, s.thrust);
    out << ", \"width_us\": ";
    json_array(out, s.width);
    out << ", \"chan\": ";
    json_array(out, s.chan);
    out << ", \"controls\": ";
    json_array(out, s.controls);
    out << ", \"servo\": ";
    json_array(out, s.servo);
    out << ", \"misreport\": " << (s.misreport ? "true" : "false") << "}" << (k + 1 < steps.size() ? "," : "") << "\n";
  }
  out << "  ]\n}\n";
  return static_cast<bool>(out);
}

class Driver {
 public:
  explicit Driver(bridge::ThrusterDevice& d) : dev_(d) {}

  /// Polls until pred() holds or `wait_s` of wall time pass; false on the latter.
  template <class Pred>
  bool until(double wait_s, Pred pred) {
    const std::int64_t end = now_ns() + static_cast<std::int64_t>(wait_s * 1e9);
    while (now_ns() < end) {
      const std::int64_t t = now_ns();
      const std::size_t before = g_allocations.load();
      dev_.poll(t, 10000000);
      allocations_ += g_allocations.load() - before;
      if (pred(now_ns())) return true;
    }
    return false;
  }
  bool send(const Widths& w) {
    const std::int64_t t = now_ns();
    const std::size_t before = g_allocations.load();
    const bool ok = dev_.send(w, t);
    allocations_ += g_allocations.load() - before;
    return ok;
  }
  void expect(bool ok, const std::string& what) {
    if (ok) return;
    std::cerr << "driver: " << what << "\n";
    ++problems_;
  }
  bool outputs_are(const Widths& w, std::optional<double> first = std::nullopt) const {
    for (std::size_t i = 0; i < w.size(); ++i) {
      const double want = i == 0 && first ? *first : std::round(w[i]);
      if (dev_.feedback().thrusters[i].output_us != want) return false;
    }
    return true;
  }
  int problems() const { return problems_; }
  std::size_t allocations() const { return allocations_; }

 private:
  bridge::ThrusterDevice& dev_;
  int problems_ = 0;
  std::size_t allocations_ = 0;
};

std::string counters_text(const bridge::DeviceCounters& c) {
  return "sent " + std::to_string(c.frames_sent) + ", received " + std::to_string(c.frames_received) + ", bad_crc " +
         std::to_string(c.bad_crc) + ", wrong_source " + std::to_string(c.wrong_source) + ", replayed " +
         std::to_string(c.replayed) + ", lost " + std::to_string(c.lost) + ", malformed " + std::to_string(c.malformed) +
         ", output_mismatches " + std::to_string(c.output_mismatches);
}

int run(const std::string& message, const std::string& remote, const std::string& calibration_path,
        const std::string& json_path, double timeout_s) {
  const auv::Calibration cal = auv::io::load_calibration(calibration_path);
  bridge::MavlinkDeviceConfig cfg;
  cfg.message = message == "rc_override" ? bridge::MavlinkCommand::kRcOverride : bridge::MavlinkCommand::kActuatorTarget;
  cfg.channel = {2, 1, 4, 3, 6, 5, 8, 7};  // not the identity, so the peer sees the mapping applied
  cfg.servo = cfg.channel;                 // SERVOn_FUNCTION = RCINn: output n carries channel n
  cfg.timeout_s = timeout_s;
  bridge::validate(cfg, "(driver)", "device");
  const bridge::UdpLinkConfig link{"127.0.0.1:0", remote};
  bridge::validate(link, "(driver)", "device.link.udp");
  const std::vector<Step> steps = script(cal, cfg);
  if (!write_json(json_path, cfg, steps)) {
    std::cerr << "driver: cannot write " << json_path << "\n";
    return 1;
  }
  const auto device = bridge::make_mavlink_device(cfg, cal, bridge::make_udp_link(link));
  const bridge::DeviceCounters& c = device->counters();
  Driver d(*device);
  std::cout << "driver: " << device->describe() << ", " << steps.size() << " steps\n";

  // 1. The peer answers our first HEARTBEAT with its own.
  if (!d.until(5.0, [&](std::int64_t t) { return device->alive(t); })) {
    std::cerr << "driver: the peer's HEARTBEAT never came (" << counters_text(c) << ")\n";
    return 1;
  }
  // 2. Every step, and its SERVO_OUTPUT_RAW.
  std::vector<double> round_trip_ms;  // send() to the report that shows it (figures only)
  round_trip_ms.reserve(steps.size());
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const Step& s = steps[k];
    const std::int64_t sent_at = now_ns();
    d.expect(d.send(s.width), "step " + std::to_string(k) + ": send() failed");
    const bool seen = s.misreport ? d.until(2.0, [&](std::int64_t) {
      return d.outputs_are(s.width, double{kMisreportUs}) && c.output_mismatches == 1;
    })
                                  : d.until(2.0, [&](std::int64_t) { return d.outputs_are(s.width); });
    if (!seen) {
      d.expect(false, "step " + std::to_string(k) + ": SERVO_OUTPUT_RAW never showed its widths (" + counters_text(c) + ")");
      return 1;
    }
    round_trip_ms.push_back(static_cast<double>(now_ns() - sent_at) * 1e-6);
  }
  std::sort(round_trip_ms.begin(), round_trip_ms.end());
  std::printf("driver: set-point to SERVO_OUTPUT_RAW round trip: median %.3f ms, max %.3f ms\n",
              round_trip_ms[round_trip_ms.size() / 2], round_trip_ms.back());
  d.expect(c.output_mismatches == 1, "output_mismatches " + std::to_string(c.output_mismatches) +
                                         ", expected 1 (the step reported wrong twice)");
  // 3. The peer's three bad frames: each counted, none used.
  const bool counted = d.until(3.0, [&](std::int64_t) { return c.bad_crc >= 1 && c.wrong_source >= 1 && c.replayed >= 1; });
  d.expect(counted, "the corrupted, wrong-sysid and replayed frames were not all counted (" + counters_text(c) + ")");
  d.expect(c.bad_crc == 1 && c.wrong_source == 1 && c.replayed == 1 && c.malformed == 0,
           "expected exactly one of each refusal and nothing malformed (" + counters_text(c) + ")");
  d.expect(d.outputs_are(steps.back().width), "a refused frame changed the outputs");
  d.expect(c.output_mismatches == 1, "a refused frame was compared with the command");
  // 4. Silence: not alive within timeout_s of the last frame heard.
  const std::int64_t last = device->feedback().last_heard_ns.value_or(0);
  d.expect(device->alive(now_ns()), "not alive before the peer went silent");
  std::int64_t lost_at = 0;
  const bool lost = d.until(timeout_s + 2.0, [&](std::int64_t t) {
    lost_at = t;
    return !device->alive(t);
  });
  const double after_s = static_cast<double>(lost_at - last) * 1e-9;
  d.expect(lost, "still alive " + std::to_string(timeout_s + 2.0) + " s into the peer's silence");
  d.expect(after_s <= timeout_s + 0.25, "reported lost " + std::to_string(after_s) + " s after the last frame (timeout_s " +
                                            std::to_string(timeout_s) + ")");
  d.expect(after_s >= timeout_s - 0.1, "reported lost too early: " + std::to_string(after_s) + " s after the last frame");
  if (AUV_COUNT_ALLOCATIONS)
    d.expect(d.allocations() == 0, std::to_string(d.allocations()) + " allocations in send() and poll()");
  std::cout << "driver: " << counters_text(c) << "; lost " << after_s << " s after the last frame; " << d.problems()
            << " problems\n";
  return d.problems() == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Drives the MAVLink device against a MAVLink peer playing the autopilot (bridge_mavlink_autopilot)."};
  std::string message = "rc_override", remote, calibration, json;
  double timeout_s = 1.0;
  app.add_option("--message", message, "set-point message")->check(CLI::IsMember({"rc_override", "actuator_target"}));
  app.add_option("--remote", remote, "the peer's ip:port")->required();
  app.add_option("--calibration", calibration, "thruster calibration file")->required()->check(CLI::ExistingFile);
  app.add_option("--json", json, "where to write the scripted steps for the peer")->required();
  app.add_option("--timeout", timeout_s, "the device's timeout_s (s)")->check(auv::io::cli::range(0.1, 10.0));
  if (const auto status = auv::io::cli::parse(app, argc, argv)) return *status;
  try {
    return run(message, remote, calibration, json, timeout_s);
  } catch (const std::exception& e) {
    std::cerr << "driver: " << e.what() << "\n";
    return 1;
  }
}
