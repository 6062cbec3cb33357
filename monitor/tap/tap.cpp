#include "tap.hpp"

#include <array>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "auv/dds/take_valid.hpp"
#include "auv/node/runtime.hpp"
#include "rate_meter.hpp"
#include "sample_format.hpp"

namespace auv::tap {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::nanoseconds;

// Longest single WaitSet wait: how quickly a signal or the end of --duration is noticed.
constexpr std::chrono::milliseconds kWaitSlice{100};
// hz prints this often.
constexpr std::chrono::seconds kHzReportInterval{1};

constexpr dds_attach_t kDataToken = 1;
constexpr dds_attach_t kStatusToken = 2;

// The end of a bounded run, or Clock::time_point::max() for "until a signal".
Clock::time_point deadline_after(std::optional<nanoseconds> duration) {
  return duration ? Clock::now() + *duration : Clock::time_point::max();
}

// The next wait: one slice, or less when the deadline is nearer.
nanoseconds next_wait(Clock::time_point until) {
  if (until == Clock::time_point::max()) return kWaitSlice;
  const auto left = until - Clock::now();
  return left <= nanoseconds::zero() ? nanoseconds::zero() : std::min<nanoseconds>(left, kWaitSlice);
}

// Reports matches and QoS mismatches of a tap reader on stderr (stdout carries only data).
// Cyclone reports a writer in another partition as an incompatible PARTITION policy: say where to look.
std::string incompatible_policy(std::uint32_t id) {
  if (id == DDS_PARTITION_QOS_POLICY_ID) return "partition: a writer in a partition not tapped, see --partition";
  return "policy id " + std::to_string(id);
}

template <class T>
void log_reader_status(const dds::DataReader<T>& reader, const TopicInfo& topic) {
  const auto matched = reader.subscription_matched_status();
  if (matched.current_count_change != 0)
    spdlog::info("{}: {} writer(s) matched", topic.name, matched.current_count);
  const auto incompatible = reader.requested_incompatible_qos_status();
  if (incompatible.total_count_change != 0)
    spdlog::warn("{}: {} writer(s) offer incompatible QoS (last {})", topic.name, incompatible.total_count,
                 incompatible_policy(incompatible.last_policy_id));
}

// The QoS every live writer of each topic offers, as discovery (DCPSPublication) reports it, by topic name.
std::map<std::string, std::set<std::string>> offered_qos(const dds::Entity& publications) {
  constexpr std::int32_t kMax = 256;  // endpoints read at once: far more than a stack has
  std::array<void*, kMax> buf{};
  std::array<dds_sample_info_t, kMax> info{};
  const dds_return_t n =
      dds::check(dds_read_mask(publications.handle(), buf.data(), info.data(), kMax, kMax,
                               DDS_ANY_SAMPLE_STATE | DDS_ANY_VIEW_STATE | DDS_ALIVE_INSTANCE_STATE),
                 "dds_read_mask(DCPSPublication)");
  std::map<std::string, std::set<std::string>> out;
  for (dds_return_t i = 0; i < n; ++i) {
    if (!info[static_cast<std::size_t>(i)].valid_data) continue;
    const auto* ep = static_cast<const dds_builtintopic_endpoint_t*>(buf[static_cast<std::size_t>(i)]);
    out[ep->topic_name].insert(describe_qos(ep->qos));
  }
  if (n > 0) (void)dds_return_loan(publications.handle(), buf.data(), n);
  return out;
}

std::string join(const std::set<std::string>& s) {
  std::string r;
  for (const auto& x : s) r += (r.empty() ? "" : " | ") + x;
  return r.empty() ? std::string("-") : r;
}

// A tap reader of one topic and the waitset that wakes on its data and on its match/QoS statuses.
template <class T>
struct TopicTap {
  TopicTap(const dds::DomainParticipant& p, const dds::Subscriber& sub, const TopicInfo& info)
      : topic(p, info.name), reader(sub, topic, tap_reader_qos(writer_profile(info.id))), data(reader, DDS_ANY_STATE),
        waitset(p) {
    waitset.attach(data, kDataToken);
    waitset.attach_status(reader, DDS_SUBSCRIPTION_MATCHED_STATUS | DDS_REQUESTED_INCOMPATIBLE_QOS_STATUS,
                          kStatusToken);
  }
  dds::Topic<T> topic;
  dds::DataReader<T> reader;
  dds::ReadCondition data;
  dds::WaitSet waitset;
};

// One reader of the `list` command, type-erased: list only needs the handle for status queries.
struct ListEntry {
  const TopicInfo* topic = nullptr;
  std::unique_ptr<dds::Entity> topic_entity;
  std::unique_ptr<dds::Entity> reader;  // declared after the topic: destroyed first
};

}  // namespace

Tap::Tap(int domain, const std::vector<std::string>& partitions)
    : domain_(domain), participant_(static_cast<dds_domainid_t>(domain)), subscriber_(participant_, partitions) {}

int Tap::list(nanoseconds duration, std::optional<TopicId> wait_for, std::FILE* out) {
  std::vector<ListEntry> entries;
  // Discovery's own record of every writer, with the QoS it offers (not the profile we would guess).
  const dds::Entity publications(dds::check(
      dds_create_reader(participant_.handle(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr),
      "dds_create_reader(DCPSPublication)"));
  dds::WaitSet waitset(participant_);
  for (const auto& t : topics()) {
    ListEntry e;
    e.topic = &t;
    visit_type(t.id, [&](auto tag) {
      using T = typename decltype(tag)::type;
      auto topic = std::make_unique<dds::Topic<T>>(participant_, t.name);
      auto reader = std::make_unique<dds::DataReader<T>>(subscriber_, *topic, tap_reader_qos(writer_profile(t.id)));
      e.topic_entity = std::move(topic);
      e.reader = std::move(reader);
    });
    waitset.attach_status(*e.reader, DDS_SUBSCRIPTION_MATCHED_STATUS, static_cast<dds_attach_t>(entries.size()));
    entries.push_back(std::move(e));
  }
  auto writers = [](const ListEntry& e) {
    dds_subscription_matched_status_t s{};
    dds::check(dds_get_subscription_matched_status(e.reader->handle(), &s), "dds_get_subscription_matched_status");
    return s.current_count;
  };
  auto wanted_found = [&] {
    if (!wait_for) return false;
    for (const auto& e : entries)
      if (e.topic->id == *wait_for) return writers(e) > 0;
    return false;
  };
  // Discovery has no "done" event: wait the whole duration unless the caller named the writer it needs.
  const auto until = deadline_after(duration);
  bool found = wanted_found();
  while (!found && !node::stop_requested()) {
    const nanoseconds wait = next_wait(until);
    if (wait == nanoseconds::zero()) break;
    (void)waitset.wait(wait);
    // Reading a status resets its trigger; unread, the waitset would return at once and spin.
    for (const auto& e : entries) (void)writers(e);
    found = wanted_found();
  }

  const auto offered = offered_qos(publications);
  std::fprintf(out, "%-22s %-18s %-27s %7s  %s\n", "TOPIC", "SHORT", "TYPE", "WRITERS", "QOS (offered by the writers)");
  for (const auto& e : entries) {
    dds_requested_incompatible_qos_status_t inc{};
    dds::check(dds_get_requested_incompatible_qos_status(e.reader->handle(), &inc),
               "dds_get_requested_incompatible_qos_status");
    const auto it = offered.find(e.topic->name);
    std::string qos = it == offered.end() ? std::string("-") : join(it->second);
    if (inc.total_count > 0)
      qos += " [" + std::to_string(inc.total_count) + " writer(s) with incompatible QoS, last " +
             incompatible_policy(inc.last_policy_id) + "]";
    std::fprintf(out, "%-22s %-18s %-27s %7u  %s\n", e.topic->name, e.topic->short_name, e.topic->type_name,
                 static_cast<unsigned>(writers(e)), qos.c_str());
  }
  std::fflush(out);
  if (wait_for && !found) {
    spdlog::warn("no writer of {} within the duration", info(*wait_for).name);
    return kExitTimedOut;
  }
  return 0;
}

int Tap::echo(TopicId topic, std::optional<std::uint64_t> count, std::optional<nanoseconds> duration,
              nanoseconds timeout, std::FILE* out) {
  return visit_type(topic, [&](auto tag) {
    return echo_typed<typename decltype(tag)::type>(info(topic), count, duration, timeout, out);
  });
}

int Tap::hz(TopicId topic, nanoseconds window, std::optional<nanoseconds> duration, bool source_time,
            std::FILE* out) {
  return visit_type(topic, [&](auto tag) {
    return hz_typed<typename decltype(tag)::type>(info(topic), window, duration, source_time, out);
  });
}

template <class T>
int Tap::echo_typed(const TopicInfo& info, std::optional<std::uint64_t> count, std::optional<nanoseconds> duration,
                    nanoseconds timeout, std::FILE* out) {
  TopicTap<T> tap(participant_, subscriber_, info);
  auto& reader = tap.reader;
  auto& waitset = tap.waitset;

  const auto until = deadline_after(duration);
  const auto first_by = Clock::now() + timeout;
  std::uint64_t printed = 0, invalid = 0;
  auto done = [&] { return count && printed >= *count; };
  // Valid or not, every sample is shown (format_sample marks the invalid ones); the invalid are counted.
  auto print = [&](const T& sample) {
    if (done()) return;  // the rest of the batch is beyond --count
    std::fprintf(out, "%s\n", format_sample(sample).c_str());
    ++printed;
  };
  while (!done() && !node::stop_requested()) {
    nanoseconds wait = next_wait(until);
    if (wait == nanoseconds::zero()) break;
    if (printed == 0) {
      const auto left = first_by - Clock::now();
      if (left <= nanoseconds::zero()) {
        const auto matched = reader.subscription_matched_status().current_count;
        spdlog::error("no sample on {} in domain {} within {:g} s ({} writer(s) matched){}", info.name, domain_,
                      std::chrono::duration<double>(timeout).count(), matched,
                      matched ? "" : ": is the stack running on this domain, with the same CYCLONEDDS_URI?");
        return kExitTimedOut;
      }
      wait = std::min<nanoseconds>(wait, left);
    }
    for (dds_attach_t token : waitset.wait(wait)) {
      if (token == kStatusToken) log_reader_status(reader, info);
    }
    // Take even when only the status fired: cheap, and the condition is level-triggered anyway.
    dds::take_valid(
        reader, [&](const auto&, const T& sample) { print(sample); },
        [&](const T& sample, const std::string&) {
          ++invalid;
          print(sample);
        });
    std::fflush(out);
  }
  if (invalid > 0) spdlog::warn("{}: {} sample(s) refused by validation (marked INVALID)", info.name, invalid);
  if (count && printed < *count && !node::stop_requested()) {
    spdlog::warn("{}: {} of {} sample(s) before the duration ran out", info.name, printed, *count);
    return kExitTimedOut;
  }
  spdlog::debug("{}: {} sample(s)", info.name, printed);
  return 0;
}

template <class T>
int Tap::hz_typed(const TopicInfo& info, nanoseconds window, std::optional<nanoseconds> duration, bool source_time,
                  std::FILE* out) {
  TopicTap<T> tap(participant_, subscriber_, info);
  auto& reader = tap.reader;
  auto& waitset = tap.waitset;

  RateMeter meter(window.count());
  // Reception time uses the monotonic clock; source timestamps are the writers' wall clock, so compare
  // them with the wall clock when pruning the window.
  auto now_ns = [&] { return source_time ? node::wall_ns() : node::monotonic_ns(); };
  const double window_s = std::chrono::duration<double>(window).count();
  auto report = [&] {
    const auto s = meter.stats(now_ns());
    if (!s) {
      std::fprintf(out, "%s: no rate yet (%llu sample(s) so far, window %.1f s)\n", info.name,
                   static_cast<unsigned long long>(meter.total()), window_s);
    } else {
      std::fprintf(out, "%s: average rate %.3f Hz  min %.3f ms  max %.3f ms  jitter %.3f ms  window %zu samples\n",
                   info.name, s->rate_hz, s->min_period_s * 1e3, s->max_period_s * 1e3, s->jitter_s * 1e3,
                   s->samples);
    }
    std::fflush(out);
  };

  const auto until = deadline_after(duration);
  auto next_report = Clock::now() + kHzReportInterval;
  while (!node::stop_requested()) {
    const nanoseconds left = next_wait(until);
    if (left == nanoseconds::zero()) break;
    const nanoseconds to_report =
        std::max<nanoseconds>(nanoseconds::zero(), std::chrono::duration_cast<nanoseconds>(next_report - Clock::now()));
    for (dds_attach_t token : waitset.wait(std::min(left, to_report))) {
      if (token == kStatusToken) log_reader_status(reader, info);
    }
    const std::int64_t received = node::monotonic_ns();
    reader.take_each([&](const T&, const dds_sample_info_t& si) {
      meter.add(source_time ? static_cast<std::int64_t>(si.source_timestamp) : received);
    });
    if (Clock::now() >= next_report) {
      report();
      next_report += kHzReportInterval;
    }
  }
  return 0;
}

}  // namespace auv::tap
