#include "replay_node.hpp"

#include <chrono>
#include <cmath>
#include <thread>

#include <spdlog/spdlog.h>

#include "auv/dds/conversion.hpp"
#include "auv/node/runtime.hpp"

namespace auv::nav {

ReplayNode::ReplayNode(const io::RunConfig& config, dds::DomainParticipant& participant, std::vector<NavRow> track,
                       const ReplayOptions& options)
    : config_(config),
      options_(options),
      track_(std::move(track)),
      qos_(config, /*lockstep=*/false),
      topic_(participant, dds::kVehicleStateTopic),
      writer_(participant, topic_, dds::recorded_writer_qos(qos_.state, qos_.recorder_backpressure)) {}

int ReplayNode::run() {
  const std::int64_t give_up = node::monotonic_ns() + static_cast<std::int64_t>(options_.startup_timeout_s * 1e9);
  spdlog::info("waiting for {} state reader(s) (up to {:.0f} s)", options_.expect_readers, options_.startup_timeout_s);
  while (writer_.publication_matched_status().current_count < static_cast<std::uint32_t>(options_.expect_readers)) {
    if (node::stop_requested()) return 0;
    if (node::monotonic_ns() >= give_up) {
      spdlog::error("only {} of {} state reader(s) within {:.0f} s", writer_.publication_matched_status().current_count,
                    options_.expect_readers, options_.startup_timeout_s);
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const double t_first = track_.front().t, t_last = track_.back().t;
  spdlog::info("replaying {} rows, t = {:.3f} .. {:.3f} s, source id {}", track_.size(), t_first, t_last,
               config_.stack.state_source_id);
  const std::int64_t t0 = node::monotonic_ns();
  std::uint64_t late = 0;
  double next_progress = t_first + (t_last - t_first) / 4.0;
  for (const NavRow& r : track_) {
    // Each row at its recorded simulated time, measured from the first, on CLOCK_MONOTONIC.
    const std::int64_t due = t0 + static_cast<std::int64_t>(std::llround((r.t - t_first) * 1e9));
    node::sleep_until_monotonic(due);
    if (node::stop_requested()) break;
    if (node::monotonic_ns() - due > 10'000'000) ++late;
    VehicleState state;
    state.t = r.t;
    state.eta = r.eta;
    state.nu = r.nu;
    const auto msg = dds::to_msg(state, config_.stack.vehicle_id, ++seq_, node::wall_ns(),
                                 static_cast<std::uint32_t>(config_.stack.state_source_id));
    if (const dds_return_t rc = writer_.write(msg); rc != DDS_RETCODE_OK)
      spdlog::error("VehicleState write failed: {}", dds_strretcode(rc));
    if (r.t >= next_progress) {
      spdlog::info("t = {:.0f} / {:.0f} s replayed", r.t, t_last);
      next_progress += (t_last - t_first) / 4.0;
    }
  }
  // The recorder should have every sample before we go (bounded, and cut short by a stop).
  for (int i = 0; i < 50 && !node::stop_requested(); ++i)
    if (dds_wait_for_acks(writer_.handle(), 20'000'000) != DDS_RETCODE_TIMEOUT) break;
  spdlog::info("replay done: {} states published, {} more than 10 ms late", seq_, late);
  return 0;
}

}  // namespace auv::nav
