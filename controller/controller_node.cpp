#include "controller_node.hpp"

#include <chrono>
#include <algorithm>
#include <cmath>
#include <thread>

#include <spdlog/spdlog.h>

namespace auv::controller {
namespace {

using std::chrono::nanoseconds;

constexpr dds_attach_t kStateToken = 1;
constexpr std::int64_t kSpinNs = 300'000;  // lockstep: poll this long before blocking

const char* status_text(ControlStatus s) {
  switch (s) {
    case ControlStatus::kOk: return "ok";
    case ControlStatus::kNonFiniteInput: return "non-finite input";
    case ControlStatus::kSingularAttitude: return "singular attitude (|cos θ| too small)";
    case ControlStatus::kNonFiniteOutput: return "non-finite output";
    case ControlStatus::kNoFreshState: return "no fresh state";
  }
  return "?";
}

}  // namespace

ControllerNode::ControllerNode(const io::RunConfig& config, dds::DomainParticipant& participant, TimingMode mode)
    : config_(config),
      mode_(mode),
      participant_(participant),
      qos_(config.scenario.controller_rate_hz, config.stack.deadline_periods, config.stack.liveliness_lease_s),
      state_topic_(participant, dds::kVehicleStateTopic),
      command_topic_(participant, dds::kThrusterCommandTopic),
      status_topic_(participant, dds::kControllerStatusTopic),
      // Keep-last 1 on the reader: the controller only ever wants the freshest state.
      state_reader_(participant, state_topic_, qos_.state),
      command_writer_(participant, command_topic_,
                      dds::recorded_writer_qos(qos_.command)),
      status_writer_(participant, status_topic_,
                     dds::recorded_writer_qos(qos_.controller_status)),
      waitset_(participant),
      law_(nominal_model(config.scenario), thruster_matrix(config.scenario), controller_params(config.scenario)),
      estimator_(estimator_params(config.scenario)),
      dt_(1.0 / config.scenario.controller_rate_hz) {
  law_.allocator().set_strategy(config.scenario.allocation);
  if (config.scenario.controller.active_allocation) {
    // Thruster telemetry (the plant's, or a hardware bridge's) feeds Ê; every sample, in order.
    telemetry_topic_.emplace(participant, dds::kThrusterStatusTopic);
    telemetry_reader_.emplace(participant, *telemetry_topic_,
                              dds::recorder_reader_qos(qos_.thruster_status));
  }
  waitset_.attach_status(state_reader_, DDS_DATA_AVAILABLE_STATUS, kStateToken);
}

int ControllerNode::run() {
  spdlog::info("{} ({}), {} mode at {:.0f} Hz; state older than {:.0f} ms is refused, zero thrust after {} periods "
               "without state",
               to_string(config_.scenario.controller.mode), to_string(config_.scenario.allocation),
               mode_ == TimingMode::kLockstep ? "lockstep" : "realtime", config_.scenario.controller_rate_hz,
               config_.stack.state_max_age_s * 1e3, config_.stack.missing_state_periods);
  const int rc = mode_ == TimingMode::kLockstep ? run_lockstep() : run_realtime();
  const dds_return_t ack = dds_wait_for_acks(command_writer_.handle(), DDS_SECS(2));
  if (ack != DDS_RETCODE_OK) spdlog::warn("not every command was acknowledged: {}", dds_strretcode(ack));
  (void)dds_wait_for_acks(status_writer_.handle(), DDS_SECS(2));
  spdlog::info("controller stopped after {} steps: {} stale and {} invalid states refused, {} deadline misses, "
               "period mean {:.3f} ms, max {:.3f} ms, jitter {:.3f} ms",
               steps_, timing_.stale_rejected, timing_.nonfinite_rejected, timing_.deadline_misses,
               static_cast<double>(periods_.mean_ns()) * 1e-6, static_cast<double>(periods_.max_ns()) * 1e-6,
               static_cast<double>(periods_.jitter_ns()) * 1e-6);
  return rc;
}

StateVerdict ControllerNode::take_state(std::int64_t now_wall_ns, bool check_age) {
  StateVerdict verdict = StateVerdict::kNone;
  state_reader_.take_each([&](const auv_msgs_VehicleState& msg, const dds_sample_info_t&) {
    std::string why;
    auto s = dds::from_msg(msg, &why);
    if (!s) {
      ++timing_.nonfinite_rejected;
      verdict = StateVerdict::kInvalid;
      if (invalid_log_.allow())
        spdlog::warn("refused a state sample: {} ({} more held back)", why, invalid_log_.suppressed());
      return;
    }
    if (s->vehicle_id != config_.stack.vehicle_id) return;
    const double age_s = static_cast<double>(now_wall_ns - s->stamp_ns) * 1e-9;
    if (s->seq <= last_used_seq_ || (check_age && age_s > config_.stack.state_max_age_s)) {
      ++timing_.stale_rejected;
      verdict = StateVerdict::kStale;
      if (stale_log_.allow())
        spdlog::warn("refused a stale state sample (seq {}, last used {}, age {:.1f} ms) ({} more held back)", s->seq,
                     last_used_seq_, age_s * 1e3, stale_log_.suppressed());
      return;
    }
    latest_ = *s;
    verdict = StateVerdict::kFresh;
  });
  return latest_ ? StateVerdict::kFresh : verdict;
}

void ControllerNode::publish(const ControlOutput& out, std::uint64_t state_seq, double sim_time) {
  const auto cmd = dds::to_command_msg(out, config_.scenario.controller.mode, config_.stack.vehicle_id,
                                       ++command_seq_, state_seq);
  if (const dds_return_t rc = command_writer_.write(cmd); rc != DDS_RETCODE_OK)
    spdlog::error("ThrusterCommand write failed: {}", dds_strretcode(rc));
  const auto st = dds::to_status_msg(out, timing_, config_.stack.vehicle_id, ++status_seq_, sim_time);
  if (const dds_return_t rc = status_writer_.write(st); rc != DDS_RETCODE_OK)
    spdlog::error("ControllerStatus write failed: {}", dds_strretcode(rc));
}

void ControllerNode::control(const dds::StateSample& s, std::int64_t loop_start_ns) {
  const ReferenceSample ref = sample_reference(config_.scenario.reference, s.state.t);
  // Lockstep: the nominal period, exactly as offline (bit-identical runs). Realtime: the simulated
  // time between the states actually used, so a scheduling stall does not mis-integrate the
  // integrals and the adaptation (bounded, so one outlier cannot kick them).
  double dt = dt_;
  if (mode_ == TimingMode::kRealtime && last_state_t_) dt = std::clamp(s.state.t - *last_state_t_, 0.2 * dt_, 5.0 * dt_);
  if (telemetry_reader_) update_effectiveness(last_state_t_);
  last_state_t_ = s.state.t;
  const ControlOutput out = law_.step(dt, s.state, ref);
  if (out.status != ControlStatus::kOk && invalid_log_.allow())
    spdlog::error("control step at t = {:.3f} s: {}: zero thrust", s.state.t, status_text(out.status));
  last_used_seq_ = s.seq;
  ++steps_;
  timing_.compute_time_ns = node::monotonic_ns() - loop_start_ns;
  timing_.zero_thrust_failsafe = false;
  publish(out, s.seq, s.state.t);
}

void ControllerNode::update_effectiveness(std::optional<double> until_t) {
  auto take = [&] {
    telemetry_reader_->take_each([&](const auv_msgs_ThrusterStatus& msg, const dds_sample_info_t&) {
      std::string why;
      const auto s = dds::from_msg(msg, &why);
      if (!s) {
        ++timing_.nonfinite_rejected;
        if (telemetry_log_.allow()) spdlog::warn("refused thruster telemetry: {}", why);
        return;
      }
      if (s->vehicle_id != config_.stack.vehicle_id || s->sim_time <= last_telemetry_t_) return;
      estimator_.update(s->commanded, s->applied, dt_);
      last_telemetry_t_ = s->sim_time;
    });
  };
  take();
  if (mode_ == TimingMode::kLockstep && until_t) {
    // The plant sends the period's telemetry before the next state, but on another topic: wait
    // (bounded) until it is here, so Ê is the same as offline.
    const std::int64_t give_up = node::monotonic_ns() + 1'000'000'000;
    while (last_telemetry_t_ < *until_t - 1e-9 && node::monotonic_ns() < give_up && !node::stop_requested()) {
      std::this_thread::yield();
      take();
    }
    if (last_telemetry_t_ < *until_t - 1e-9 && telemetry_log_.allow())
      spdlog::warn("no thruster telemetry for t = {:.3f} s within 1 s: Ê not updated", *until_t);
  }
  law_.set_effectiveness_estimate(estimator_.estimate());
}

void ControllerNode::command_zero(const char* why) {
  ControlOutput out;  // zero thrust; the status carries the reason
  out.status = ControlStatus::kNoFreshState;
  out.beta_hat = law_.beta_hat();
  if (!timing_.zero_thrust_failsafe) spdlog::error("{}: commanding zero thrust", why);
  timing_.zero_thrust_failsafe = true;
  publish(out, last_used_seq_, latest_ ? latest_->state.t : 0.0);
}

int ControllerNode::run_lockstep() {
  std::int64_t last_ns = -1;
  std::int64_t last_state_ns = node::monotonic_ns();
  while (!node::stop_requested()) {
    take_state(node::wall_ns(), false);  // lockstep: simulated time, wall age is meaningless
    if (!latest_) {
      // The next state usually follows within ~100 µs of our command: yield-poll that long
      // before blocking on the waitset (a wake-up costs as much again).
      if (node::monotonic_ns() - last_state_ns < kSpinNs) {
        std::this_thread::yield();
        continue;
      }
      dds_attach_t token = 0;
      const dds_return_t n = waitset_.wait(&token, 1, std::chrono::milliseconds(50));
      if (n < 0) {
        spdlog::error("waitset failed: {}", dds_strretcode(n));
        return 1;
      }
      take_state(node::wall_ns(), false);
    }
    const std::int64_t start = node::monotonic_ns();
    if (!latest_) {
      // Idle between runs or before the first state: the loop is alive, say so.
      (void)participant_.assert_liveliness();
      continue;
    }
    if (last_ns >= 0) periods_.add(start - last_ns);
    last_ns = start;
    const dds::StateSample s = *latest_;
    latest_.reset();
    control(s, start);
    last_state_ns = node::monotonic_ns();
  }
  return 0;
}

int ControllerNode::run_realtime() {
  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / config_.scenario.controller_rate_hz));
  std::int64_t next = node::monotonic_ns() + period_ns;
  std::int64_t last_wake = -1;
  while (!node::stop_requested()) {
    node::sleep_until_monotonic(next);
    const std::int64_t wake = node::monotonic_ns();
    if (last_wake >= 0) periods_.add(wake - last_wake);
    last_wake = wake;
    timing_.period_mean_ns = periods_.mean_ns();
    timing_.period_max_ns = periods_.max_ns();
    timing_.period_jitter_ns = periods_.jitter_ns();
    const StateVerdict v = take_state(node::wall_ns(), true);
    if (v == StateVerdict::kFresh && latest_) {
      periods_without_state_ = 0;
      const dds::StateSample s = *latest_;
      latest_.reset();
      control(s, wake);
    } else if (last_used_seq_ == 0) {
      // No state yet is "not started", not "lost": nothing to command, nothing to alarm about.
      (void)participant_.assert_liveliness();
    } else if (++periods_without_state_ >= config_.stack.missing_state_periods) {
      // No fresh state for too long: whatever the law would say is a guess. Stop pushing.
      command_zero("no fresh vehicle state for too many periods");
    } else {
      (void)participant_.assert_liveliness();
    }
    const auto sts = state_reader_.requested_deadline_missed_status();
    timing_.deadline_misses = sts.total_count;
    next += period_ns;
    const std::int64_t after = node::monotonic_ns();
    if (after > next) {
      // Overran a whole period: count it and re-anchor instead of bursting to catch up.
      ++timing_.deadline_misses;
      next = after + period_ns - (after - next) % period_ns;
    }
  }
  return 0;
}

}  // namespace auv::controller
