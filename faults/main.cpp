// auv-faults: plays a fault timeline (scenario, timeline file and/or one ad hoc event) on auv_FaultCommand.
// Thin main: parse, validate everything, wire the FaultService, run. Exit 0 ok, 1 DDS failure, 2 bad input.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "auv/io/cli.hpp"
#include "auv/io/config.hpp"
#include "auv/node/runtime.hpp"
#include "fault_service.hpp"
#include "input_error.hpp"
#include "timeline.hpp"

namespace {

constexpr int kExitDdsError = 1;  // also: no plant matched (the injection reached nothing)
constexpr int kExitBadInput = 2;

std::chrono::nanoseconds seconds(double s) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
}

// Reads a numeric option into an optional only when it was given, so "absent" and "0" stay distinct.
struct NumberOption {
  double value = 0.0;
  CLI::Option* option = nullptr;
  std::optional<double> get() const { return option->count() > 0 ? std::optional<double>(value) : std::nullopt; }
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"auv-faults: publish a thruster fault timeline on " + std::string(auv::dds::kFaultCommandTopic) +
               " (reliable, transient-local: late joiners get every event). Sources: --scenario, --timeline and one ad "
               "hoc event (appended); with neither --timeline nor an ad hoc event, the --scenario default is played"};
  auv::node::CommonOptions common;
  auv::node::add_common_options(app, common);

  std::string timeline_file;
  app.add_option("--timeline", timeline_file, "YAML file: a scenario, or just a faults: list")->check(CLI::ExistingFile);
  int vehicle_id = -1;
  app.add_option("--vehicle-id", vehicle_id, "vehicle id key (default: the scenario's stack.vehicle_id, else 1)")
      ->check(auv::io::cli::non_negative());
  int first_event_id = 1;
  auto* first_id_opt =
      app.add_option("--first-event-id", first_event_id,
                     "event_id of the first event (default: one above the highest id another injector holds for "
                     "the vehicle, found by --scan-time; an explicit id that replaces a held event is warned about)")
          ->check(auv::io::cli::positive());
  double scan_time_s = 1.0;
  app.add_option("--scan-time", scan_time_s,
                 "how long to read the events other injectors hold before choosing ids (s)")
      ->check(auv::io::cli::range(0.01, 60.0))
      ->capture_default_str();

  auv::faults::AdHocOptions adhoc;
  std::string thruster;
  auto* thruster_opt = app.add_option("--thruster", thruster, "ad hoc fault: thruster 1..8 or 'all'")->group("Ad hoc");
  NumberOption eff, bias, stuck, inter, period, at, ramp, dur;
  eff.option = app.add_option("--effectiveness", eff.value, "ad hoc: effectiveness E in [0, 1]")->group("Ad hoc");
  bias.option = app.add_option("--bias", bias.value, "ad hoc: thrust bias (N)")->group("Ad hoc");
  stuck.option = app.add_option("--stuck", stuck.value, "ad hoc: output stuck at thrust (N)")->group("Ad hoc");
  app.add_flag("--dead", adhoc.dead, "ad hoc: thruster dead (effectiveness 0)")->group("Ad hoc");
  inter.option = app.add_option("--intermittent", inter.value, "ad hoc: effectiveness E during the first half of every "
                                                               "--period")->group("Ad hoc");
  period.option = app.add_option("--period", period.value, "ad hoc: intermittent on/off period (s)")->group("Ad hoc");
  at.option = app.add_option("--at", at.value, "ad hoc: onset, simulated s (default 0)")->group("Ad hoc");
  ramp.option = app.add_option("--ramp", ramp.value, "ad hoc: linear ramp time (s, default 0 = abrupt)")->group("Ad hoc");
  dur.option = app.add_option("--for", dur.value, "ad hoc: duration (s, default 0 = permanent)")->group("Ad hoc");
  app.add_flag("--silent", adhoc.silent, "ad hoc: silent fault (announced = false)")->group("Ad hoc");

  double exit_after_s = -1.0;
  app.add_option("--exit-after", exit_after_s, "exit after this many wall seconds (default: run until SIGINT/SIGTERM)")
      ->check(auv::io::cli::non_negative());
  unsigned wait_readers = 0;
  app.add_option("--wait-readers", wait_readers, "wait (bounded by --wait-timeout) for N matched readers first");
  double wait_timeout_s = 10.0;
  app.add_option("--wait-timeout", wait_timeout_s,
                 "bound of the wait for a plant (then exit 1, nothing published) and of --wait-readers (s)")
      ->check(auv::io::cli::range(0.01, 3600.0))
      ->capture_default_str();
  bool allow_no_plant = false;
  app.add_flag("--allow-no-plant", allow_no_plant,
               "publish even when no plant matched (one that starts later gets the events: transient-local)");
  bool dry_run = false;
  app.add_flag("--dry-run", dry_run, "validate and print the timeline, publish nothing");

  if (const auto status = auv::io::cli::parse(app, argc, argv)) return *status;

  const int domain = auv::node::setup_process("faults", common);
  auv::node::install_signal_handlers();

  if (thruster_opt->count() > 0) adhoc.thruster = thruster;
  adhoc.effectiveness = eff.get();
  adhoc.bias = bias.get();
  adhoc.stuck = stuck.get();
  adhoc.intermittent = inter.get();
  adhoc.period_s = period.get();
  adhoc.at_s = at.get();
  adhoc.ramp_s = ramp.get();
  adhoc.for_s = dur.get();

  // Validate everything before the first DDS call: bad input publishes nothing.
  auv::faults::Timeline timeline;
  try {
    const bool scenario_given = app.count("--scenario") > 0;
    // With no source at all, play the (default) scenario, like every other process of the stack.
    if (scenario_given || (timeline_file.empty() && !adhoc.any()))
      auv::faults::append(timeline, auv::faults::load_scenario_timeline(common.scenario));
    if (!timeline_file.empty()) auv::faults::append(timeline, auv::faults::load_timeline_file(timeline_file));
    if (adhoc.any()) {
      auv::faults::Timeline one;
      one.events.push_back(auv::faults::make_ad_hoc_event(adhoc));
      one.sources.emplace_back("command line");
      auv::faults::append(timeline, one);
    }
    // The explicit id's range is known now; the default's only once the held ids are scanned.
    if (first_id_opt->count() > 0) auv::faults::choose_event_ids(first_event_id, timeline.events.size(), {});
  } catch (const auv::io::ConfigError& e) {
    spdlog::error("invalid timeline: {}: {}: {}", e.file(), e.key(), e.reason());
    return kExitBadInput;
  } catch (const auv::faults::InputError& e) {
    spdlog::error("invalid option {}: {}", e.option(), e.reason());
    return kExitBadInput;
  }
  // The vehicle (its id and stack.own_partition name its partition): the scenario's, or the defaults.
  auv::io::StackParams stack = timeline.stack.value_or(auv::io::StackParams{});
  if (vehicle_id >= 0) stack.vehicle_id = vehicle_id;
  const std::int32_t vid = stack.vehicle_id;

  std::string sources;
  for (const auto& s : timeline.sources) sources += (sources.empty() ? "" : ", ") + s;
  spdlog::info("timeline of {} event(s) for vehicle {} from {}", timeline.events.size(), vid, sources);
  if (timeline.events.empty()) spdlog::warn("the timeline is empty: nothing to publish");

  const std::optional<std::int32_t> requested_id =
      first_id_opt->count() > 0 ? std::optional<std::int32_t>(first_event_id) : std::nullopt;
  if (dry_run) {
    // No DDS: without --first-event-id the ids shown are those of a vehicle nobody else injects on.
    const std::int32_t first = requested_id.value_or(1);
    for (std::size_t i = 0; i < timeline.events.size(); ++i)
      std::printf("event %lld/%zu vehicle %d: %s\n", static_cast<long long>(first) + static_cast<long long>(i),
                  timeline.events.size(), vid, auv::faults::describe(timeline.events[i]).c_str());
    return 0;
  }

  try {
    auv::faults::FaultService service(domain, vid, auv::dds::partitions_of(stack));
    spdlog::info("domain {}, topic {}", domain, auv::dds::kFaultCommandTopic);
    if (!timeline.events.empty()) {
      const auto ids =
          auv::faults::choose_event_ids(requested_id, timeline.events.size(), service.scan_held_event_ids(seconds(scan_time_s)));
      std::string clash;
      for (const auto id : ids.collisions) clash += (clash.empty() ? "" : ", ") + std::to_string(id);
      if (!clash.empty())
        spdlog::warn("--first-event-id {}: event id(s) {} of vehicle {} are held by another injector; this "
                     "timeline replaces those events", *requested_id, clash, vid);
      if (!allow_no_plant && !service.wait_for_plant(seconds(wait_timeout_s))) {
        if (auv::node::stop_requested()) {
          spdlog::info("stop requested before a plant matched: nothing published");
          return 0;
        }
        spdlog::error("no plant matched on domain {} within {:g} s (--wait-timeout): nothing sent. Is the "
                      "stack running on this domain with this CYCLONEDDS_URI? --allow-no-plant publishes for a "
                      "plant that starts later", domain, wait_timeout_s);
        return kExitDdsError;
      }
      if (wait_readers > 0) service.wait_for_readers(wait_readers, seconds(wait_timeout_s));
      service.publish(timeline.events, ids.first);
    }
    std::optional<std::chrono::nanoseconds> exit_after;
    if (exit_after_s >= 0.0) exit_after = seconds(exit_after_s);
    service.hold(exit_after);
  } catch (const auv::faults::InputError& e) {
    spdlog::error("invalid option {}: {}", e.option(), e.reason());
    return kExitBadInput;
  } catch (const std::exception& e) {
    spdlog::error("DDS failure: {}", e.what());
    return kExitDdsError;
  }
  spdlog::info("exiting");
  return 0;
}
