#include "controller_node.hpp"

#include <algorithm>
#include <chrono>
#include <thread>

#include <spdlog/spdlog.h>

#include "auv/dds/take_valid.hpp"
#include "auv/node/realtime.hpp"
#include "auv/node/runtime.hpp"
#include "loop_timing.hpp"

namespace auv::controller {
namespace {

constexpr dds_attach_t kStateToken = 1;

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
      qos_(config, mode == TimingMode::kLockstep),
      pubsub_(participant, dds::partitions_of(config.stack)),
      state_topic_(participant, dds::kVehicleStateTopic),
      command_topic_(participant, dds::kThrusterCommandTopic),
      status_topic_(participant, dds::kControllerStatusTopic),
      // Keep-last 1 on the reader: the controller only ever wants the freshest state.
      state_reader_(pubsub_.subscriber, state_topic_, qos_.state, state_deadline_.listener()),
      command_writer_(pubsub_.publisher, command_topic_,
                      dds::recorded_writer_qos(qos_.command, qos_.recorder_backpressure)),
      status_writer_(pubsub_.publisher, status_topic_,
                     dds::recorded_writer_qos(qos_.controller_status, qos_.recorder_backpressure)),
      waitset_(participant),
      loop_(config, mode),
      estimator_(estimator_params(config.scenario)) {
  if (allocates_from_motion(config.scenario)) {
    // Ê from what the vehicle does (issue 12): the state and this controller's own command, as offline.
    motion_fdi_.emplace(nominal_model(config.scenario), thruster_matrix(config.scenario),
                        motion_fdi_params(config.scenario));
  } else if (allocates_from_telemetry(config.scenario)) {
    // Thruster telemetry (the plant's, or a hardware bridge's) feeds Ê; every sample, in order.
    telemetry_topic_.emplace(participant, dds::kThrusterStatusTopic);
    telemetry_reader_.emplace(pubsub_.subscriber, *telemetry_topic_,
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
  // After the participant made DDS's threads: SCHED_FIFO and the CPU are this thread's alone. Realtime only, as the
  // plant's: lockstep keeps no clock, and at SCHED_FIFO its yield-poll would hold off the plant that shares its CPU
  // (stack.lockstep_cpu) for the whole poll, since sched_yield gives way to no normal thread.
  if (mode_ == TimingMode::kRealtime) (void)node::apply_realtime(config_.stack.realtime);
  const int rc = mode_ == TimingMode::kLockstep ? run_lockstep() : run_realtime();
  const dds_return_t ack = dds_wait_for_acks(command_writer_.handle(), DDS_SECS(2));
  if (ack != DDS_RETCODE_OK) spdlog::warn("not every command was acknowledged: {}", dds_strretcode(ack));
  (void)dds_wait_for_acks(status_writer_.handle(), DDS_SECS(2));
  const LoopCounters& c = loop_.counters();
  const node::PeriodStats& p = loop_.periods();
  spdlog::info("controller stopped after {} steps: {} stale and {} invalid states refused, {} state deadline misses (DDS), "
               "{} loop overruns, period mean {:.3f} ms, max {:.3f} ms, jitter {:.3f} ms",
               c.steps, c.stale_rejected, c.invalid_rejected, c.dds_deadline_misses, c.overruns,
               static_cast<double>(p.mean_ns()) * 1e-6, static_cast<double>(p.max_ns()) * 1e-6,
               static_cast<double>(p.jitter_ns()) * 1e-6);
  return rc;
}

Instant ControllerNode::now() { return Instant{node::monotonic_ns(), node::wall_ns()}; }

std::optional<StateInput> ControllerNode::take_state() {
  std::optional<StateInput> newest;
  dds::take_valid(
      state_reader_,
      [&](const dds::StateSample& s, const auv_msgs_VehicleState&, const dds_sample_info_t& info) {
        if (s.vehicle_id != config_.stack.vehicle_id) return;
        state_deadline_.note(own_state_instance_, info.instance_handle);
        // Sequences are per writer: a restarted plant or bridge is a new writer whose seq starts at 1.
        newest = StateInput{info.publication_handle, s.seq, s.source_id, s.stamp_ns, s.state};
      },
      dds::RejectCounter{loop_.invalid_counter(), invalid_log_, "state sample"});
  return newest;
}

void ControllerNode::publish(const LoopResult& r) {
  const auto cmd = dds::to_command_msg(r.output, config_.scenario.controller.mode, config_.stack.vehicle_id,
                                       ++command_seq_, r.state_seq, node::wall_ns());
  if (const dds_return_t rc = command_writer_.write(cmd); rc != DDS_RETCODE_OK)
    spdlog::error("ThrusterCommand write failed: {}", dds_strretcode(rc));
  const auto st = dds::to_status_msg(r.output, controller_timing(loop_, compute_time_ns_), config_.stack.vehicle_id,
                                    ++status_seq_, r.sim_time);
  if (const dds_return_t rc = status_writer_.write(st); rc != DDS_RETCODE_OK)
    spdlog::error("ControllerStatus write failed: {}", dds_strretcode(rc));
}

void ControllerNode::handle(const LoopResult& r, const std::optional<StateInput>& s, std::int64_t start) {
  if ((r.verdict == StateVerdict::kStale || r.verdict == StateVerdict::kOutOfOrder) && s && stale_log_.allow())
    spdlog::warn("refused a {} state sample (seq {}, last used from its writer {}, age {:.1f} ms) ({} more held back)",
                 r.verdict == StateVerdict::kStale ? "stale" : "out-of-order", s->seq, r.writer_last_seq,
                 r.state_age_s * 1e3, stale_log_.suppressed());
  if (r.verdict == StateVerdict::kWrongSource && s && source_log_.allow())
    spdlog::error("refused a state of navigation source {}: this controller follows source {} "
                  "(stack.state_source_id) ({} more held back)",
                  s->source_id, config_.stack.state_source_id, source_log_.suppressed());
  if (r.verdict == StateVerdict::kSecondWriter && s && source_log_.allow())
    spdlog::error("refused a state from a second writer of navigation source {} while the one in use is alive: "
                  "two plants, or a plant and a navigation source, publish VehicleState ({} more held back)",
                  s->source_id, source_log_.suppressed());
  if (r.clock_skew_started)
    spdlog::error("clock skew: the state writer's clock is {:+.3f} s off this computer's (less the least latency): "
                  "states are judged by their delay beyond the least one seen; synchronise the clocks "
                  "(chrony or PTP)",
                  loop_.counters().state_clock_offset_s.value_or(0.0));
  if (r.clock_skew_cleared)
    spdlog::info("clock skew gone: the state writer's clock is within {:.3f} s of this computer's",
                 config_.stack.clock_skew_tolerance_s);
  switch (r.action) {
    case LoopAction::kCommand:
      compute_time_ns_ = node::monotonic_ns() - start;
      if (r.failsafe_cleared) spdlog::info("fresh vehicle state again at t = {:.3f} s: commanding", r.sim_time);
      if (r.output.status != ControlStatus::kOk && invalid_log_.allow())
        spdlog::error("control step at t = {:.3f} s: {}: zero thrust", r.sim_time, status_text(r.output.status));
      publish(r);
      // From the state's publication (its judged age at the step) to the command's.
      loop_.record_answer(static_cast<std::int64_t>(r.state_age_s * 1e9) + (node::monotonic_ns() - start),
                          compute_time_ns_);
      if (motion_fdi_ && s) {
        // This period's state and command inform the next step's allocation, as offline (Simulation::advance),
        // after the command is out: its 20 µs never delay one.
        motion_fdi_->update(s->state, r.output.u, loop_.period_s());
        loop_.set_effectiveness_estimate(motion_allocation_estimate(motion_fdi_->estimate()));
      }
      break;
    case LoopAction::kFailsafe:
      if (r.failsafe_started)
        spdlog::error("no fresh vehicle state for {} periods: commanding zero thrust", config_.stack.missing_state_periods);
      publish(r);
      break;
    case LoopAction::kNone:
      (void)participant_.assert_liveliness();  // the loop is alive, say so
      break;
  }
}

void ControllerNode::update_effectiveness(std::optional<double> until_t) {
  auto take = [&] {
    dds::take_valid(
        *telemetry_reader_,
        [&](const dds::ThrusterStatusSample& s) {
          // Only what the device reports it delivered (an emulator's model, a bridge's estimate from
          // RPM): never ground truth, which a real device cannot give.
          if (s.vehicle_id != config_.stack.vehicle_id || s.sim_time <= last_telemetry_t_ || !s.thrust) return;
          estimator_.update(s.commanded, *s.thrust, loop_.period_s());
          last_telemetry_t_ = s.sim_time;
        },
        dds::RejectCounter{loop_.invalid_counter(), telemetry_log_, "thruster telemetry sample"});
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
  loop_.set_effectiveness_estimate(estimator_.estimate());
}

int ControllerNode::run_lockstep() {
  std::int64_t last_state_ns = node::monotonic_ns();
  while (!node::stop_requested()) {
    std::optional<StateInput> s = take_state();  // lockstep: simulated time, wall age is meaningless
    if (!s) {
      // The next state usually follows within ~100 µs of our command: yield-poll a while before
      // blocking on the waitset (a wake-up costs as much again).
      if (node::monotonic_ns() - last_state_ns < node::kLockstepPollNs) {
        std::this_thread::yield();
        continue;
      }
      dds_attach_t token = 0;
      const dds_return_t n = waitset_.wait(&token, 1, std::chrono::milliseconds(50));
      if (n < 0) {
        spdlog::error("waitset failed: {}", dds_strretcode(n));
        return 1;
      }
      s = take_state();
    }
    if (!s) {
      // Idle between runs or before the first state: the loop is alive, say so.
      (void)participant_.assert_liveliness();
      continue;
    }
    const Instant t = now();
    if (telemetry_reader_) update_effectiveness(loop_.last_state_time());
    const LoopResult r = loop_.step(t, s);
    handle(r, s, t.monotonic_ns);
    loop_.set_dds_deadline_misses(state_deadline_.misses(own_state_instance_));
    if (r.action == LoopAction::kCommand) last_state_ns = node::monotonic_ns();
  }
  return 0;
}

int ControllerNode::run_realtime() {
  // Each state's arrival triggers the step; the watchdog's deadline bounds the wait.
  std::int64_t deadline = loop_.start(node::monotonic_ns());
  while (!node::stop_requested()) {
    dds_attach_t token = 0;
    const dds_return_t n =
        waitset_.wait(&token, 1, std::chrono::nanoseconds(std::max<std::int64_t>(0, deadline - node::monotonic_ns())));
    if (n < 0) {
      spdlog::error("waitset failed: {}", dds_strretcode(n));
      return 1;
    }
    // A burst never runs the law faster than the configured rate: hold until the bucket allows.
    if (n > 0 && node::monotonic_ns() < loop_.ready_at()) node::sleep_until_monotonic(loop_.ready_at());
    const Instant t = now();
    const std::optional<StateInput> s = take_state();
    if (s && telemetry_reader_) update_effectiveness(loop_.last_state_time());
    const LoopResult r = loop_.step(t, s);
    handle(r, s, t.monotonic_ns);
    loop_.set_dds_deadline_misses(state_deadline_.misses(own_state_instance_));
    deadline = loop_.finish(t.monotonic_ns, node::monotonic_ns());
  }
  return 0;
}

}  // namespace auv::controller
