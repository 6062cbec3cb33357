#pragma once
/// Building the fault timeline auv-faults publishes: from a scenario, a timeline file and/or one ad hoc
/// event given on the command line. No DDS here, so every check runs before anything is published.
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "auv/core/faults.hpp"
#include "auv/io/config.hpp"

namespace auv::faults {

/// One ad hoc fault as typed on the command line; an unset optional means the option was absent.
struct AdHocOptions {
  std::optional<std::string> thruster;      ///< --thruster: "1".."8" or "all"
  std::optional<double> effectiveness;      ///< --effectiveness E (0..1)
  std::optional<double> bias;               ///< --bias N
  std::optional<double> stuck;              ///< --stuck N
  bool dead = false;                        ///< --dead
  std::optional<double> intermittent;       ///< --intermittent E (0..1), with --period
  std::optional<double> period_s;           ///< --period S
  std::optional<double> at_s;               ///< --at S (onset, simulated s; default 0)
  std::optional<double> ramp_s;             ///< --ramp S
  std::optional<double> for_s;              ///< --for S (0 = permanent)
  bool silent = false;                      ///< --silent (announced = false)

  /// True when any ad hoc option was given (then the whole set must describe one valid event).
  bool any() const;
};

/// The events to publish, in timeline order, and where they came from.
struct Timeline {
  std::vector<FaultEvent> events;   ///< event_id i+1 is events[i]
  std::optional<io::StackParams> stack;  ///< the stack section of the first scenario loaded, if one was
  std::vector<std::string> sources; ///< files / "command line", for the log
};

/// The faults of a scenario (name or YAML file), validated as a whole file by io::load_run_config.
/// Throws io::ConfigError. Events come in onset order (FaultSchedule keeps them sorted).
Timeline load_scenario_timeline(const std::string& name_or_path);

/// A timeline file: a whole scenario (loaded like --scenario), or a mapping holding only `faults:`, or a
/// bare list of events. Each event goes through io::parse_fault_event, so errors name file and key.
/// Throws io::ConfigError. Events are put in onset order (stable), as a scenario's are.
Timeline load_timeline_file(const std::string& path);

/// The one event the ad hoc options describe; throws InputError naming the option at fault.
FaultEvent make_ad_hoc_event(const AdHocOptions& options);

/// Appends more events (and sources); throws InputError("--timeline"...) beyond kMaxFaultEvents, the most a
/// FaultCommand.timeline_size may announce.
void append(Timeline& timeline, const Timeline& more);

/// The event ids a timeline gets: first, first+1, .. first+size-1.
struct EventIds {
  std::int32_t first = 1;                ///< event_id of the first event
  std::vector<std::int32_t> collisions;  ///< ids also held by another injector (their events get replaced)
};

/// Chooses the ids of a timeline of size events for a vehicle on which other injectors hold held (their
/// event ids). requested (--first-event-id) wins when given, and collisions lists what it overwrites;
/// otherwise the ids start one above the highest held (1 when none), so nothing is overwritten.
/// Throws InputError("--first-event-id", ...) when the ids would not fit an int32.
EventIds choose_event_ids(std::optional<std::int32_t> requested, std::size_t size, const std::set<std::int32_t>& held);

/// "effectiveness thruster=3 value=0.83 start=20 s ramp=0 s duration=permanent announced" (logs, --dry-run).
std::string describe(const FaultEvent& event);

}  // namespace auv::faults
