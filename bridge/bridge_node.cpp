#include "bridge_node.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include <spdlog/spdlog.h>

#include "auv/dds/conversion.hpp"
#include "auv/dds/take_valid.hpp"
#include "auv/node/realtime.hpp"

namespace auv::bridge {
namespace {

constexpr std::int64_t kProgressNs = 10'000'000'000;  // a progress line every 10 s

/// Every thruster's value of one measurement, or empty when any thruster lacks it.
template <class Get>
auto all_of(const DeviceFeedback& f, Get&& get) -> std::optional<std::array<std::decay_t<decltype(*get(f.thrusters[0]))>, kThrusters>> {
  std::array<std::decay_t<decltype(*get(f.thrusters[0]))>, kThrusters> out{};
  for (std::size_t i = 0; i < kThrusters; ++i) {
    const auto v = get(f.thrusters[i]);
    if (!v) return std::nullopt;
    out[i] = *v;
  }
  return out;
}

Vec8 to_vec(const std::array<double, kThrusters>& a) {
  Vec8 v;
  for (std::size_t i = 0; i < kThrusters; ++i) v[static_cast<Eigen::Index>(i)] = a[i];
  return v;
}

}  // namespace

BridgeNode::BridgeNode(const io::RunConfig& config, const BridgeConfig& bridge, dds::DomainParticipant& participant,
                       const BridgeOptions& options)
    : config_(config),
      bridge_(bridge),
      options_(options),
      participant_(participant),
      qos_(config, /*lockstep=*/false),  // a bridge faces real time: the realtime profiles, as the plant's
      command_topic_(participant, dds::kThrusterCommandTopic),
      status_topic_(participant, dds::kThrusterStatusTopic),
      state_topic_(participant, dds::kVehicleStateTopic),
      request_topic_(participant, dds::kBridgeRequestTopic),
      status_writer_(participant, status_topic_,
                     dds::recorded_writer_qos(qos_.thruster_status, qos_.recorder_backpressure)),
      command_reader_(participant, command_topic_, qos_.command),
      state_reader_(participant, state_topic_, qos_.state),
      lifecycle_(bridge.calibration, bridge.params.command_timeout_s) {}

bool BridgeNode::wait_for_readers() {
  if (options_.expect_readers <= 0) return true;
  const std::int64_t give_up = node::monotonic_ns() + static_cast<std::int64_t>(options_.startup_timeout_s * 1e9);
  spdlog::info("waiting for {} ThrusterStatus reader(s) (up to {:.0f} s)", options_.expect_readers,
               options_.startup_timeout_s);
  while (status_writer_.publication_matched_status().current_count < static_cast<std::uint32_t>(options_.expect_readers)) {
    if (node::stop_requested()) return false;
    if (node::monotonic_ns() >= give_up) {
      spdlog::error("only {} of {} ThrusterStatus reader(s) within {:.0f} s",
                    status_writer_.publication_matched_status().current_count, options_.expect_readers,
                    options_.startup_timeout_s);
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

void BridgeNode::log(const std::optional<Transition>& t) {
  if (!t) return;
  const auto level = t->to == LifecycleState::kFailsafe ? spdlog::level::warn : spdlog::level::info;
  spdlog::log(level, "{} → {}: {}", to_string(t->from), to_string(t->to), t->reason);
  publish_status();  // a change is reported at once, not at the next period
}

void BridgeNode::take_requests(std::int64_t now_ns) {
  dds::take_valid(
      *request_reader_,
      [&](const dds::BridgeRequestSample& r) {
        const char* kind = to_string(r.request);
        std::string why = request_refusal(r.vehicle_id, r.stamp_ns, config_.stack.vehicle_id, node::wall_ns())
                              .value_or(std::string());
        if (why.empty()) {
          std::optional<Transition> t;
          if (r.request == BridgeRequestKind::kArm) {
            t = lifecycle_.arm(now_ns, r.requester, &why);
            // Already armed (or running) is what was asked: accepted, nothing to do.
            if (!t && lifecycle_.state() != LifecycleState::kUnconfigured) why.clear();
          } else {
            t = lifecycle_.disarm(now_ns, r.requester);
          }
          if (why.empty()) {
            ++report_.requests_accepted;
            if (!t) spdlog::info("{} request {} from {}: nothing to do ({})", kind, r.seq, r.requester, to_string(lifecycle_.state()));
            log(t);
            return;
          }
        }
        ++report_.requests_refused;
        spdlog::warn("refused {} request {} from '{}': {}", kind, r.seq, r.requester, why);
      },
      dds::RejectCounter{report_.requests_refused, request_log_, "bridge request"});
}

void BridgeNode::take_commands(std::int64_t now_ns) {
  dds::take_valid(
      command_reader_,
      [&](const dds::CommandSample& c) {
        if (c.vehicle_id == config_.stack.vehicle_id) lifecycle_.command(c.u, now_ns);
      },
      dds::RejectCounter{report_.commands_rejected, reject_log_, "thruster command"});
}

void BridgeNode::take_states() {
  std::uint64_t refused = 0;  // the controller counts and reports refused states; here they only give no time
  dds::take_valid(
      state_reader_,
      [&](const dds::StateSample& s) {
        if (s.vehicle_id == config_.stack.vehicle_id && s.source_id == static_cast<std::uint32_t>(config_.stack.state_source_id))
          sim_time_ = std::max(sim_time_, s.state.t);
      },
      [&](const auv_msgs_VehicleState&, const std::string&) { ++refused; });
}

void BridgeNode::publish_status() {
  const DeviceFeedback& f = device_->feedback();
  // The verdict the lifecycle stepped on this period, not a fresh one: a device falling silent
  // between the two must not give a "running" sample without its measurements.
  const bool alive = device_alive_;
  const LifecycleOutput& out = lifecycle_.output();
  dds::ThrusterStatusSample s;
  s.vehicle_id = config_.stack.vehicle_id;
  s.seq = ++status_seq_;
  s.sim_time = sim_time_;
  s.commanded = out.commanded;
  // Measurements of a device that no longer answers are old: only alive is known then (false).
  if (alive) {
    // Delivered thrust as the device knows it, through the calibration: from the measured RPM when
    // the device and the calibration have it (a stalled or slowed motor shows there), else from the
    // width its outputs really carry (pwm_to_thrust). Never an "applied" or an effectiveness: those
    // stay invalid.
    const auto rpm = all_of(f, [](const ThrusterMeasurement& m) { return m.rpm; });
    if (rpm) s.rpm = to_vec(*rpm);
    Vec8 thrust;
    bool from_rpm = rpm.has_value();
    for (std::size_t i = 0; from_rpm && i < kThrusters; ++i) {
      const std::optional<double> t = rpm_to_thrust(bridge_.calibration.thrusters[i], (*rpm)[i]);
      if (t) thrust[static_cast<Eigen::Index>(i)] = *t;
      from_rpm = t.has_value();
    }
    if (from_rpm) {
      s.thrust = thrust;
    } else if (const auto w = all_of(f, [](const ThrusterMeasurement& m) { return m.output_us; })) {
      for (std::size_t i = 0; i < kThrusters; ++i)
        thrust[static_cast<Eigen::Index>(i)] = pwm_to_thrust(bridge_.calibration.thrusters[i], (*w)[i]);
      s.thrust = thrust;
    }
    if (const auto a = all_of(f, [](const ThrusterMeasurement& m) { return m.current_a; })) s.current = to_vec(*a);
    if (const auto al = all_of(f, [](const ThrusterMeasurement& m) { return m.alive; })) s.thruster_alive = *al;
  } else {
    s.thruster_alive = std::array<bool, kThrusters>{};
  }
  for (std::size_t i = 0; i < kThrusters; ++i) s.fault_code[i] = f.thrusters[i].fault_code;
  s.device_state = lifecycle_.state();
  s.failsafe = out.failsafe;
  s.commands_rejected = report_.commands_rejected + lifecycle_.counters().commands_nonfinite;
  s.stamp_ns = node::wall_ns();
  if (const dds_return_t rc = status_writer_.write(dds::to_msg(s)); rc != DDS_RETCODE_OK)
    spdlog::error("ThrusterStatus write failed: {}", dds_strretcode(rc));
}

int BridgeNode::run() {
  device_ = make_device(bridge_);
  spdlog::info("device: {}", device_->describe());
  // Before anything: the device gets neutral, and the status says unconfigured until it is open.
  device_alive_ = device_->alive(node::monotonic_ns());
  publish_status();
  if (!wait_for_readers()) return node::stop_requested() ? 0 : 1;
  (void)node::apply_realtime(config_.stack.realtime);  // the fixed-rate loop below is this thread's
  const std::int64_t t_start = node::monotonic_ns();
  device_->send(lifecycle_.neutral(), t_start);
  device_alive_ = device_->alive(t_start);
  log(lifecycle_.configure(t_start));
  request_reader_.emplace(participant_, request_topic_, dds::bridge_request_qos());

  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / bridge_.params.rate_hz));
  const std::int64_t end_ns = options_.duration_s
                                 ? t_start + static_cast<std::int64_t>(*options_.duration_s * 1e9)
                                 : std::numeric_limits<std::int64_t>::max();
  const std::int64_t t0 = node::monotonic_ns();
  std::int64_t next_progress = t0 + kProgressNs;
  for (std::int64_t n = 1; !node::stop_requested(); ++n) {
    const std::int64_t deadline = t0 + n * period_ns;
    if (deadline > end_ns) break;
    node::sleep_until_monotonic(deadline);
    const std::int64_t now = node::monotonic_ns();
    if (now - deadline > period_ns) ++report_.overruns;
    take_requests(now);
    take_commands(now);
    take_states();
    device_->poll(now, 0);
    device_alive_ = device_->alive(now);
    log(lifecycle_.step(now, device_alive_));
    if (!device_->send(lifecycle_.output().pwm_us, now)) ++report_.sends_failed;
    device_->poll(now, 0);
    ++report_.periods;
    publish_status();
    if (now >= next_progress) {
      const LifecycleCounters& lc = lifecycle_.counters();
      spdlog::info("{:.0f} s: {}, {} commands taken, {} failsafe trips, {:.1f} s running, device {}",
                   static_cast<double>(now - t_start) * 1e-9, to_string(lifecycle_.state()), lc.commands_accepted,
                   lc.failsafe_trips, static_cast<double>(lc.running_ns) * 1e-9,
                   device_->alive(now) ? "alive" : "silent");
      next_progress += kProgressNs;
    }
  }
  // Leaving: the thrusters are told neutral, and the status says so.
  const std::int64_t now = node::monotonic_ns();
  device_alive_ = device_->alive(now);
  log(lifecycle_.disarm(now, "shutdown"));
  device_->send(lifecycle_.neutral(), now);
  publish_status();
  for (int i = 0; i < 10 && !node::stop_requested(); ++i)
    if (dds_wait_for_acks(status_writer_.handle(), 20'000'000) != DDS_RETCODE_TIMEOUT) break;

  const LifecycleCounters& lc = lifecycle_.counters();
  const DeviceCounters& dc = device_->counters();
  spdlog::info("bridge done after {:.1f} s: {} periods ({} overruns), {} commands taken, {} rejected ({} non-finite), "
               "{} arm/disarm requests accepted, {} refused, {} failsafe trips, {:.1f} s running",
               static_cast<double>(now - t_start) * 1e-9, report_.periods, report_.overruns, lc.commands_accepted,
               report_.commands_rejected + lc.commands_nonfinite, lc.commands_nonfinite, report_.requests_accepted,
               report_.requests_refused, lc.failsafe_trips, static_cast<double>(lc.running_ns) * 1e-9);
  spdlog::info("device frames: {} sent ({} refused by the link), {} received, {} bad CRC, {} wrong source, {} replayed, "
               "{} lost, {} malformed, {} output mismatches, link down {} time(s)",
               dc.frames_sent, report_.sends_failed, dc.frames_received, dc.bad_crc, dc.wrong_source, dc.replayed, dc.lost,
               dc.malformed, dc.output_mismatches, dc.link_down);
  return 0;
}

}  // namespace auv::bridge
