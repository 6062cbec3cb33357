#include "plant_node.hpp"

#include "realtime_schedule.hpp"

#include "auv/dds/core_samples.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <thread>

#include <spdlog/spdlog.h>

#include "auv/dds/conversion.hpp"
#include "auv/dds/take_valid.hpp"
#include "auv/node/realtime.hpp"
#include "auv/node/runtime.hpp"

namespace auv::plant {
namespace {

using std::chrono::nanoseconds;

constexpr dds_attach_t kCommandToken = 1;
// Every wait outside the loop is cut into slices this long so that it sees a stop request: the
// signal handler only sets a flag, and a wait that never looks at it ignores SIGTERM.
constexpr nanoseconds kStopCheck = std::chrono::milliseconds(20);
// After a stop request the recorder still gets this long to acknowledge the last samples.
constexpr nanoseconds kStopGrace = std::chrono::milliseconds(200);
// Bound on the end-of-run wait for acknowledgements when nobody asks us to stop.
constexpr nanoseconds kAckTimeout = std::chrono::seconds(5);

// Polls done() until it holds, timeout passes or a stop is requested; true when done() held.
template <class Done>
bool wait_unless_stopped(Done&& done, nanoseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (node::stop_requested() || std::chrono::steady_clock::now() >= until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

}  // namespace

void CommandAgeStats::add(std::int64_t age_ns) {
  const std::int64_t bin = std::clamp<std::int64_t>(age_ns / 1'000'000, 0, kBins - 1);
  ++bins_[static_cast<std::size_t>(bin)];
  ++n_;
  max_ns_ = std::max(max_ns_, age_ns);
}

double CommandAgeStats::quantile_s(double q) const {
  if (n_ == 0) return 0.0;
  const auto want = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(n_)));
  std::uint64_t seen = 0;
  for (int b = 0; b < kBins; ++b) {
    seen += bins_[static_cast<std::size_t>(b)];
    if (seen >= want) return (b + 1) * 1e-3;
  }
  return kBins * 1e-3;
}

PlantNode::PlantNode(const io::RunConfig& config, dds::DomainParticipant& participant, const PlantOptions& options)
    : config_(config),
      options_(options),
      participant_(participant),
      qos_(config, options.mode == TimingMode::kLockstep),
      pubsub_(participant, dds::partitions_of(config.stack)),
      state_topic_(participant, dds::kVehicleStateTopic),
      command_topic_(participant, dds::kThrusterCommandTopic),
      status_topic_(participant, dds::kThrusterStatusTopic),
      fault_topic_(participant, dds::kFaultCommandTopic),
      state_writer_(pubsub_.publisher, state_topic_, dds::recorded_writer_qos(qos_.state, qos_.recorder_backpressure)),
      status_writer_(pubsub_.publisher, status_topic_,
                     dds::recorded_writer_qos(qos_.thruster_status, qos_.recorder_backpressure)),
      command_reader_(pubsub_.subscriber, command_topic_,
                      qos_.command),
      fault_reader_(pubsub_.subscriber, fault_topic_, dds::fault_command_qos()),
      waitset_(participant),
      plant_(true_plant_model(config.scenario), config.scenario.plant.initial, FaultSchedule{}),
      noise_(config.scenario.plant.sensor_noise) {
  waitset_.attach_status(command_reader_, DDS_DATA_AVAILABLE_STATUS, kCommandToken);
}

void PlantNode::poll_faults() {
  bool changed = false;
  dds::take_valid(
      fault_reader_,
      [&](const dds::FaultSample& f, const auv_msgs_FaultCommand&, const dds_sample_info_t& info) {
        if (f.vehicle_id != config_.stack.vehicle_id) return;
        faults_[f.event_id] = f.event;
        WriterTimeline& w = fault_writers_[info.publication_handle];
        w.event_ids.insert(f.event_id);
        w.size = std::max(w.size, f.timeline_size);
        changed = true;
        spdlog::info("fault event {} received: thruster {} {} value {} from t = {} s (ramp {} s, duration {} s){}",
                     f.event_id, f.event.thruster == 0 ? std::string("all") : std::to_string(f.event.thruster),
                     to_string(f.event.kind), f.event.value, f.event.start_s, f.event.ramp_s, f.event.duration_s,
                     f.event.announced ? "" : ", silent");
      },
      // Fault events are few and each one matters: every refusal is logged.
      [](const auv_msgs_FaultCommand&, const std::string& why) { spdlog::error("rejected a fault command: {}", why); });
  if (!changed) return;
  FaultSchedule& s = plant_.faults();
  s.clear();
  for (const auto& [id, e] : faults_)
    if (!s.add(e)) spdlog::error("fault event {} dropped: the schedule holds at most {} events", id, kMaxFaultEvents);
  report_.faults_known = static_cast<int>(faults_.size());
}

bool PlantNode::timeline_complete() const {
  // The stack's own timeline is the configuration's: some injector must announce one of that size
  // (an ad hoc injector's timeline of one is not it), and no injector may be missing an event.
  const int expected = config_.scenario.faults.size();
  const auto whole = [](const auto& w) { return static_cast<int>(w.second.event_ids.size()) >= w.second.size; };
  const bool ours = std::any_of(fault_writers_.begin(), fault_writers_.end(),
                                [&](const auto& w) { return w.second.size == expected; });
  return !fault_writers_.empty() && ours && std::all_of(fault_writers_.begin(), fault_writers_.end(), whole);
}

int PlantNode::timeline_events_expected() const {
  int n = 0;
  for (const auto& w : fault_writers_) n += w.second.size;
  return n;
}

template <class F>
void PlantNode::take_commands(F&& on_command) {
  // Malformed or non-finite commands are counted and logged, never applied.
  dds::take_valid(
      command_reader_,
      [&](const dds::CommandSample& c) {
        if (c.vehicle_id == config_.stack.vehicle_id) on_command(c);
      },
      dds::RejectCounter{report_.commands_rejected, reject_log_, "thruster command"});
}

void PlantNode::publish_state() {
  // With sensor noise the state goes out as a navigation filter would hand it over; the truth of that instant waits
  // for the period's ThrusterStatus, which only the monitor reads for the metrics.
  published_truth_ = plant_.state();
  const VehicleState measured = noise_.measure(*published_truth_);
  const auto msg = dds::to_msg(measured, config_.stack.vehicle_id, ++state_seq_, node::wall_ns(),
                               static_cast<std::uint32_t>(config_.stack.state_source_id));
  if (const dds_return_t rc = state_writer_.write(msg); rc != DDS_RETCODE_OK)
    spdlog::error("VehicleState write failed: {}", dds_strretcode(rc));
  ++report_.states_published;
}

void PlantNode::publish_thruster_status(double sim_time, const Vec8& commanded, bool failsafe) {
  const bool truth_now = has_sensor_noise(config_.scenario) && published_truth_ && published_truth_->t == sim_time;
  dds::ThrusterStatusSample s = dds::emulator_status_sample(
      config_.stack.vehicle_id, ++status_seq_, sim_time, commanded, plant_.applied(),
      plant_.fault_state().effectiveness, truth_now ? published_truth_ : std::nullopt, node::wall_ns());
  s.device_state = failsafe ? DeviceState::kFailsafe : DeviceState::kRunning;
  s.failsafe = failsafe;
  s.commands_rejected = report_.commands_rejected;
  if (const dds_return_t rc = status_writer_.write(dds::to_msg(s)); rc != DDS_RETCODE_OK)
    spdlog::error("ThrusterStatus write failed: {}", dds_strretcode(rc));
}

bool PlantNode::wait_for_peers() {
  const auto timeout = dds::from_seconds(options_.startup_timeout_s);
  const auto start = std::chrono::steady_clock::now();
  auto remaining = [&] {
    return std::max(nanoseconds(0), timeout - std::chrono::duration_cast<nanoseconds>(
                                                  std::chrono::steady_clock::now() - start));
  };
  // Telemetry goes to the monitor, and to a controller allocating from it (which must not miss
  // the first period's, or a lockstep run would not be deterministic).
  const auto status_readers = static_cast<std::uint32_t>(
      std::max(0, options_.expect_readers - 1 + (allocates_from_telemetry(config_.scenario) ? 1 : 0)));
  // In a fleet (stack.own_partition) only this vehicle's controller and the monitor share its partition.
  const int state_readers = options_.expect_readers;
  spdlog::info("waiting for {} state reader(s), {} telemetry reader(s) and a command writer (up to {:.0f} s)",
               state_readers, status_readers, options_.startup_timeout_s);
  // Not the dds layer's wait_for_readers/wait_for_writers: those do not look at the stop flag, so a
  // SIGTERM during the startup wait was ignored for up to --startup-timeout.
  // Peers only: an observer already up (auv-live, auv-tap) never stands in for the monitor or controller.
  const auto readers = [](const auto& writer) { return dds::matched_peers(writer, true); };
  const bool matched =
      wait_unless_stopped([&] { return readers(state_writer_) >= static_cast<std::uint32_t>(state_readers); },
                          remaining()) &&
      wait_unless_stopped([&] { return readers(status_writer_) >= status_readers; }, remaining()) &&
      wait_unless_stopped([&] { return dds::matched_peers(command_reader_, false) >= 1; }, remaining());
  if (node::stop_requested()) {
    spdlog::info("stop requested while waiting for peers");
    return false;
  }
  if (!matched) {
    spdlog::error("peers did not appear within {:.0f} s: state readers {}, command writers {}",
                  options_.startup_timeout_s, state_writer_.publication_matched_status().current_count,
                  command_reader_.subscription_matched_status().current_count);
    return false;
  }
  if (options_.expect_faults) {
    spdlog::info("waiting for the fault timeline");
    if (!wait_unless_stopped([&] { return dds::matched_peers(fault_reader_, false) >= 1; }, remaining())) {
      if (node::stop_requested()) spdlog::info("stop requested while waiting for the fault service");
      else spdlog::error("no fault service appeared within {:.0f} s", options_.startup_timeout_s);
      return false;
    }
    // Transient-local history arrives shortly after matching; timeline_size says when it is whole.
    dds::WaitSet ws(participant_);
    ws.attach_status(fault_reader_, DDS_DATA_AVAILABLE_STATUS, 1);
    for (;;) {
      poll_faults();
      if (timeline_complete()) break;
      if (node::stop_requested()) {
        spdlog::info("stop requested while waiting for the fault timeline");
        return false;
      }
      if (remaining() <= nanoseconds(0)) {
        spdlog::error("fault timeline incomplete: {} of {} events", faults_.size(), timeline_events_expected());
        return false;
      }
      ws.wait(std::min(remaining(), nanoseconds(std::chrono::milliseconds(100))));
    }
    spdlog::info("fault timeline complete: {} event(s)", faults_.size());
  }
  return true;
}

int PlantNode::run() {
  // A stop before the run started is a clean stop, not a failure.
  if (!wait_for_peers()) return node::stop_requested() ? 0 : 1;
  // The plant's timer drives a realtime loop's states, as a hardware bridge's would: its thread gets the
  // controller's scheduling. Lockstep has no timer; its spin-wait must not run SCHED_FIFO.
  if (options_.mode == TimingMode::kRealtime) (void)node::apply_realtime(config_.stack.realtime);
  const int rc = options_.mode == TimingMode::kLockstep ? run_lockstep() : run_realtime();
  flush();
  spdlog::info("plant done at t = {:.3f} s: {} steps, {} states, {} commands applied, {} rejected, {} failsafe "
               "periods, {} lockstep timeouts, {} overruns, {} fault events, {} realtime wake-ups",
               plant_.state().t, report_.steps, report_.states_published, report_.commands_applied,
               report_.commands_rejected, report_.failsafe_periods, report_.lockstep_timeouts, report_.overruns,
               report_.faults_known, report_.wakeups);
  // Who read this vehicle's states: its controller and the monitor, plus any tap; in a fleet in partitions
  // (stack.own_partition) never another vehicle's controller.
  spdlog::info("{} state reader(s) and {} command writer(s) matched over the run",
               state_writer_.publication_matched_status().total_count,
               command_reader_.subscription_matched_status().total_count);
  if (const CommandAgeStats& a = report_.command_age; a.count() > 0)
    spdlog::info("command age at the plant: p50 {:.0f} ms, p99 {:.0f} ms, p99.9 {:.0f} ms, max {:.1f} ms over {} steps; "
                 "{} failsafe trips (stack.command_timeout_s = {:.3f} s)",
                 a.quantile_s(0.5) * 1e3, a.quantile_s(0.99) * 1e3, a.quantile_s(0.999) * 1e3, a.max_s() * 1e3,
                 a.count(), report_.failsafe_trips, config_.stack.command_timeout_s);
  return rc;
}

int PlantNode::run_lockstep() {
  const ScenarioConfig& sc = config_.scenario;
  const int substeps = static_cast<int>(std::lround(sc.plant_rate_hz / sc.controller_rate_hz));
  const double h = 1.0 / sc.plant_rate_hz;
  const long periods = std::lround(sc.duration_s * sc.controller_rate_hz);
  const nanoseconds wait = dds::from_seconds(config_.stack.lockstep_timeout_s);
  int consecutive_timeouts = 0;
  const std::int64_t wall0 = node::monotonic_ns();
  double next_progress = sc.duration_s / 4.0;
  // Same sequence as the offline Simulation: state at t_k, the command answering it, then one
  // control period of plant steps — so a lockstep run reproduces auv-sim exactly.
  for (long k = 0; k <= periods && !node::stop_requested(); ++k) {
    poll_faults();
    const double t = plant_.state().t;
    publish_state();
    const std::uint64_t expected = state_seq_;
    std::optional<Vec8> command;
    const std::int64_t waited_from = node::monotonic_ns();
    const std::int64_t until = waited_from + wait.count();
    while (!command && !node::stop_requested()) {
      take_commands([&](const dds::CommandSample& c) {
        if (c.state_seq == expected) command = c.u;
      });
      if (command) break;
      const std::int64_t now = node::monotonic_ns();
      const std::int64_t left = until - now;
      if (left <= 0) break;
      // The answer usually comes within ~100 µs: yield-polling a while beats a waitset wake-up.
      if (now - waited_from < node::kLockstepPollNs) {
        std::this_thread::yield();
        continue;
      }
      dds_attach_t token = 0;
      if (waitset_.wait(&token, 1, nanoseconds(std::min<std::int64_t>(left, 100'000'000))) < 0)
        spdlog::error("waitset failed");
    }
    if (node::stop_requested()) break;
    bool failsafe = false;
    if (!command) {
      ++report_.lockstep_timeouts;
      ++report_.failsafe_periods;
      failsafe = true;
      spdlog::error("no command answered state {} (t = {:.3f} s) within {:.2f} s: zero thrust for this period",
                    expected, t, config_.stack.lockstep_timeout_s);
      if (++consecutive_timeouts >= options_.max_lockstep_timeouts) {
        spdlog::error("{} consecutive lockstep timeouts: the controller is gone, stopping", consecutive_timeouts);
        return 1;
      }
      command = Vec8::Zero();
    } else {
      consecutive_timeouts = 0;
      ++report_.commands_applied;
    }
    plant_.set_command(*command);
    for (int s = 0; s < substeps; ++s) plant_.step(h);
    report_.steps += static_cast<std::uint64_t>(substeps);
    publish_thruster_status(t, *command, failsafe);
    if (t >= next_progress) {
      const double wall = static_cast<double>(node::monotonic_ns() - wall0) * 1e-9;
      spdlog::info("t = {:.0f} / {:.0f} s simulated, {:.0f}× real time", t, sc.duration_s, wall > 0 ? t / wall : 0.0);
      next_progress += sc.duration_s / 4.0;
    }
  }
  const double wall = static_cast<double>(node::monotonic_ns() - wall0) * 1e-9;
  spdlog::info("lockstep: {:.1f} s simulated in {:.2f} s wall ({:.0f}× real time)", plant_.state().t, wall,
               wall > 0 ? plant_.state().t / wall : 0.0);
  return 0;
}

int PlantNode::run_realtime() {
  // The plant steps at rates.plant_hz on the wall clock's grid, but it wakes only when something must
  // happen (RealtimeSchedule): a state period to publish, a command arriving, the failsafe expiring.
  // Each wake first runs the steps whose instants have passed, in order, with the command each had:
  // a 1 kHz loop with a perfect timer, for about 200 wake-ups a second instead of 1000 (on a VM a
  // wake-up costs tens of µs, the step 0.3 µs; a fleet of 16 plants spent 1.6 cores waking up). With a
  // state due at every step (a 1 kHz controller) it is the 1 kHz loop itself, one wake-up a step.
  const ScenarioConfig& sc = config_.scenario;
  const double h = 1.0 / sc.plant_rate_hz;
  RealtimeSchedule schedule(node::monotonic_ns(), static_cast<std::int64_t>(std::llround(h * 1e9)),
                            std::lround(sc.duration_s * sc.plant_rate_hz),
                            std::max(1L, std::lround(sc.plant_rate_hz / config_.stack.state_rate_hz)),
                            static_cast<std::int64_t>(config_.stack.command_timeout_s * 1e9));
  Vec8 command = Vec8::Zero();
  double next_progress = sc.duration_s / 4.0;
  const auto run_step = [&](const ScheduledStep& s) {
    if (s.command_age_ns) report_.command_age.add(*s.command_age_ns);
    if (s.tripped) {
      ++report_.failsafe_trips;
      // The newest command's age at the step's due instant: the timeout counts from its receipt, not its send.
      spdlog::warn("commands stale for more than {:.3f} s at t = {:.3f} s: zero thrust (failsafe; the newest command "
                   "was taken {:.3f} ms before this step was due)",
                   config_.stack.command_timeout_s, plant_.state().t,
                   static_cast<double>(s.command_age_ns.value_or(0)) * 1e-6);
    } else if (s.failsafe_changed && !s.failsafe) {
      spdlog::info("commands arriving at t = {:.3f} s: failsafe cleared", plant_.state().t);
    }
    if (s.publishes_state) {
      if (s.late) ++report_.overruns;
      poll_faults();
      if (s.failsafe) ++report_.failsafe_periods;
      publish_state();
    }
    const double t = plant_.state().t;
    const Vec8 applied_cmd = s.failsafe ? Vec8::Zero() : command;
    plant_.set_command(applied_cmd);
    plant_.step(h);
    ++report_.steps;
    // A change is reported at once, not at the next state period: the zero-thrust latency is measured from it.
    if (s.publishes_state || s.failsafe_changed) publish_thruster_status(t, applied_cmd, s.failsafe);
    if (t >= next_progress) {
      spdlog::info("t = {:.0f} / {:.0f} s simulated", t, sc.duration_s);
      next_progress += sc.duration_s / 4.0;
    }
  };
  while (!schedule.done() && !node::stop_requested()) {
    const ScheduleWait w = schedule.next_wait();
    if (const std::int64_t wait_ns = w.until_ns - node::monotonic_ns(); wait_ns > 0) {
      if (w.clock_only) {
        node::sleep_until_monotonic(w.until_ns);
      } else {
        dds_attach_t token = 0;
        if (waitset_.wait(&token, 1, nanoseconds(wait_ns)) < 0) spdlog::error("waitset failed");
      }
    }
    const std::int64_t now = node::monotonic_ns();
    ++report_.wakeups;
    // Woken by a command: the steps before its arrival ran with the command they had.
    if (!w.clock_only)
      while (const auto s = schedule.take_step(now, false)) run_step(*s);
    take_commands([&](const dds::CommandSample& c) {
      command = c.u;
      schedule.command_arrived(now);
      ++report_.commands_applied;
    });
    while (const auto s = schedule.take_step(now, true)) run_step(*s);
  }
  return 0;
}

void PlantNode::flush() {
  // Every sample should reach the recorder before this process goes: wait for the acknowledgements,
  // in slices, because a recorder slow to acknowledge used to hold a SIGTERM-ed plant here for up to
  // 5 s per writer (the cause of "the lockstep plant ignored SIGTERM right after its last state").
  // After a stop request the recorder gets kStopGrace more, then we leave.
  const auto start = std::chrono::steady_clock::now();
  std::optional<std::chrono::steady_clock::time_point> stop_deadline;
  for (dds_entity_t w : {state_writer_.handle(), status_writer_.handle()}) {
    dds_return_t rc = DDS_RETCODE_TIMEOUT;
    for (;;) {
      const auto now = std::chrono::steady_clock::now();
      if (node::stop_requested() && !stop_deadline) stop_deadline = now + kStopGrace;
      const auto until = stop_deadline ? std::min(*stop_deadline, start + kAckTimeout) : start + kAckTimeout;
      if (now >= until) break;
      const auto slice = std::min<nanoseconds>(kStopCheck, until - now);
      rc = dds_wait_for_acks(w, slice.count());
      if (rc != DDS_RETCODE_TIMEOUT) break;
    }
    if (rc != DDS_RETCODE_OK)
      spdlog::warn("not every sample was acknowledged{}: {}", stop_deadline ? " (stop requested)" : "",
                   dds_strretcode(rc));
  }
}

}  // namespace auv::plant
