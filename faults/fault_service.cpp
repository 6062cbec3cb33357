#include "fault_service.hpp"

#include <array>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>

#include <spdlog/spdlog.h>

#include "auv/dds/conversion.hpp"
#include "auv/node/runtime.hpp"
#include "timeline.hpp"

namespace auv::faults {
namespace {

// How often the idle loop looks at the stop flag and the matched-reader count.
constexpr std::chrono::milliseconds kPollInterval{50};

dds::Qos writer_qos() {
  dds::Qos q = dds::fault_command_qos();
  // Cyclone's default auto-disposes a writer's instances when it is deleted; readers would then see every
  // event as disposed, as if the fault had been cleared. Ending the injector does not clear a fault, so
  // keep the instances alive-until-unregistered (readers see NOT_ALIVE_NO_WRITERS, the events stand).
  q.autodispose(false);
  return q;
}

}  // namespace

FaultService::FaultService(int domain, std::int32_t vehicle_id, const std::vector<std::string>& partitions)
    : vehicle_id_(vehicle_id),
      participant_(static_cast<dds_domainid_t>(domain)),
      pubsub_(participant_, partitions),
      topic_(participant_, dds::kFaultCommandTopic),
      writer_(pubsub_.publisher, topic_, writer_qos()) {}

std::set<std::int32_t> FaultService::scan_held_event_ids(std::chrono::nanoseconds window) {
  // A reader of our own, only for the scan: the history of every live injector arrives shortly after
  // it matches them (TRANSIENT_LOCAL). Our writer has written nothing yet, so all of it is theirs.
  dds::DataReader<auv_msgs_FaultCommand> reader(pubsub_.subscriber, topic_, dds::fault_command_qos());
  std::set<std::int32_t> ids;
  std::set<dds_instance_handle_t> writers;
  const auto until = std::chrono::steady_clock::now() + window;
  for (;;) {
    reader.take_each([&](const auv_msgs_FaultCommand& msg, const dds_sample_info_t& info) {
      // The raw key, valid or not: an id to keep clear of either way.
      if (msg.vehicle_id != vehicle_id_) return;
      ids.insert(msg.event_id);
      writers.insert(info.publication_handle);
    });
    if (node::stop_requested() || std::chrono::steady_clock::now() >= until) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  spdlog::info("scanned {} for {:.1f} s: {} event(s) of vehicle {} held by {} other injector(s){}",
               dds::kFaultCommandTopic, std::chrono::duration<double>(window).count(), ids.size(), vehicle_id_,
               writers.size(), ids.empty() ? std::string() : fmt::format(", highest event_id {}", *ids.rbegin()));
  return ids;
}

bool FaultService::plant_matched() const {
  std::array<dds_instance_handle_t, 64> handles{};
  const dds_return_t n = dds_get_matched_subscriptions(writer_.handle(), handles.data(), handles.size());
  if (n <= 0) return false;
  std::vector<dds_guid_t> fault_readers;
  for (dds_return_t i = 0; i < n && static_cast<std::size_t>(i) < handles.size(); ++i) {
    if (dds_builtintopic_endpoint_t* ep = dds_get_matched_subscription_data(writer_.handle(), handles[i])) {
      fault_readers.push_back(ep->participant_key);
      dds_builtintopic_free_endpoint(ep);
    }
  }
  // Which of those participants also write vehicle states: DDS's built-in publication topic says.
  const dds_entity_t builtin = dds_create_reader(participant_.handle(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  if (builtin < 0) return false;
  bool found = false;
  constexpr std::size_t kMax = 256;
  std::array<void*, kMax> buf{};
  std::array<dds_sample_info_t, kMax> info{};
  const dds_return_t got = dds_read(builtin, buf.data(), info.data(), kMax, kMax);
  for (dds_return_t i = 0; i < got && !found; ++i) {
    if (!info[static_cast<std::size_t>(i)].valid_data) continue;
    const auto* ep = static_cast<const dds_builtintopic_endpoint_t*>(buf[static_cast<std::size_t>(i)]);
    if (ep->topic_name == nullptr || std::strcmp(ep->topic_name, dds::kVehicleStateTopic) != 0) continue;
    for (const dds_guid_t& p : fault_readers)
      if (std::memcmp(p.v, ep->participant_key.v, sizeof p.v) == 0) found = true;
  }
  if (got > 0) (void)dds_return_loan(builtin, buf.data(), got);
  (void)dds_delete(builtin);
  return found;
}

bool FaultService::wait_for_plant(std::chrono::nanoseconds timeout) {
  spdlog::info("waiting up to {:.1f} s for a plant (a {} reader that writes {})",
               std::chrono::duration<double>(timeout).count(), dds::kFaultCommandTopic, dds::kVehicleStateTopic);
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (!plant_matched()) {
    if (node::stop_requested() || std::chrono::steady_clock::now() >= until) return false;
    std::this_thread::sleep_for(kPollInterval);
  }
  spdlog::info("a plant matched ({} reader(s) in all)", matched_readers());
  return true;
}

bool FaultService::wait_for_readers(std::uint32_t count, std::chrono::nanoseconds timeout) {
  spdlog::info("waiting up to {:.1f} s for {} reader(s) of {}", std::chrono::duration<double>(timeout).count(),
               count, dds::kFaultCommandTopic);
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (matched_readers() < count) {
    if (node::stop_requested() || std::chrono::steady_clock::now() >= until) {
      spdlog::warn("{} of {} reader(s) matched; publishing anyway (TRANSIENT_LOCAL serves late joiners)",
                   matched_readers(), count);
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  spdlog::info("{} reader(s) matched", matched_readers());
  return true;
}

void FaultService::publish(const std::vector<FaultEvent>& events, std::int32_t first_event_id) {
  const auto size = static_cast<std::int32_t>(events.size());
  std::vector<auv_msgs_FaultCommand> msgs;
  msgs.reserve(events.size());
  for (std::int32_t i = 0; i < size; ++i) {
    dds::FaultSample s;
    s.vehicle_id = vehicle_id_;
    s.event_id = first_event_id + i;
    s.timeline_size = size;
    s.event = events[static_cast<std::size_t>(i)];
    std::string why;
    auto m = dds::to_msg(s, &why);
    // main validated already; this is the last line of defence before anything reaches the wire.
    if (!m) throw std::runtime_error("event " + std::to_string(s.event_id) + ": " + why);
    msgs.push_back(*m);
  }
  for (std::size_t i = 0; i < msgs.size(); ++i) {
    writer_.write_or_throw(msgs[i]);
    spdlog::info("published event_id {} ({}/{}, vehicle {}): {}", msgs[i].event_id, i + 1, size, vehicle_id_,
                 describe(events[i]));
  }
}

void FaultService::hold(std::optional<std::chrono::nanoseconds> exit_after) {
  const auto start = std::chrono::steady_clock::now();
  std::uint32_t readers = matched_readers();
  spdlog::info("holding the timeline for late joiners ({} reader(s) now){}", readers,
               exit_after ? fmt::format(", exiting after {:.1f} s", std::chrono::duration<double>(*exit_after).count())
                          : std::string(" until SIGINT/SIGTERM"));
  while (!node::stop_requested()) {
    if (exit_after && std::chrono::steady_clock::now() - start >= *exit_after) {
      spdlog::info("--exit-after elapsed");
      break;
    }
    // Idle wait, not a synchronisation: nothing is waiting on this loop but the stop flag.
    std::this_thread::sleep_for(kPollInterval);
    const std::uint32_t now = matched_readers();
    if (now != readers) spdlog::info("readers matched: {} (was {})", now, readers);
    readers = now;
  }
  if (node::stop_requested()) spdlog::info("stop requested");
}

std::uint32_t FaultService::matched_readers() const { return dds::matched_peers(writer_, true); }

}  // namespace auv::faults
