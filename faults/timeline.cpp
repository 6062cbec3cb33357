#include "timeline.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <utility>

#include <spdlog/fmt/fmt.h>
#include <yaml-cpp/yaml.h>

#include "auv/core/scenario.hpp"
#include "auv/io/config.hpp"
#include "input_error.hpp"

namespace auv::faults {
namespace {

// Onset order, stable for equal onsets: the order FaultSchedule (and so --scenario) gives, so a timeline
// file and the same faults inside a scenario publish identical event ids.
void sort_by_onset(std::vector<FaultEvent>& events) {
  std::stable_sort(events.begin(), events.end(),
                   [](const FaultEvent& a, const FaultEvent& b) { return a.start_s < b.start_s; });
}

int parse_thruster(const std::string& text) {
  if (text == "all") return kAllThrusters;
  std::size_t used = 0;
  int id = -1;
  try {
    id = std::stoi(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty())
    throw InputError("--thruster", "expected 1..8 or 'all', got '" + text + "'");
  if (id < 1 || id > kThrusters)
    throw InputError("--thruster", "unknown thruster id " + text + " (expected 1..8 or 'all')");
  return id;
}

void require_finite(const std::optional<double>& v, const char* option) {
  if (v && !std::isfinite(*v)) throw InputError(option, "must be a finite number");
}

}  // namespace

bool AdHocOptions::any() const {
  return thruster || effectiveness || bias || stuck || dead || intermittent || period_s || at_s || ramp_s || for_s ||
         silent;
}

Timeline load_scenario_timeline(const std::string& name_or_path) {
  const io::RunConfig rc = io::load_run_config(name_or_path);
  Timeline t;
  for (int i = 0; i < rc.scenario.faults.size(); ++i) t.events.push_back(rc.scenario.faults.event(i));
  t.stack = rc.stack;
  t.sources.push_back(rc.source.empty() ? io::resolve_scenario_path(name_or_path) : rc.source);
  return t;
}

Timeline load_timeline_file(const std::string& path) {
  // The configuration's loader: an empty file, a directory, a duplicate key or a second document
  // is refused here exactly as in a scenario.
  const YAML::Node top = io::load_yaml_file(path);
  YAML::Node list;
  std::string prefix;
  if (top.IsSequence()) {
    list = top;
  } else if (top.IsMap()) {
    const bool only_faults =
        std::all_of(top.begin(), top.end(), [](const auto& kv) { return kv.first.Scalar() == "faults"; });
    // Anything beside faults: it is a scenario; validate all of it the way the other processes will.
    // "./" keeps resolve_scenario_path from reading a bare file name as a shipped scenario's name.
    if (!only_faults) return load_scenario_timeline(path.find('/') == std::string::npos ? "./" + path : path);
    list = top["faults"];
    prefix = "faults";
    if (!list.IsSequence()) throw io::ConfigError(path, "faults", "expected a list of fault events");
  } else {
    throw io::ConfigError(path, "(top level)", "expected a scenario, a mapping with 'faults:', or a list of events");
  }
  if (list.size() > static_cast<std::size_t>(kMaxFaultEvents))
    throw io::ConfigError(path, prefix.empty() ? "(top level)" : prefix,
                          "too many fault events (at most " + std::to_string(kMaxFaultEvents) + ")");
  Timeline t;
  for (std::size_t i = 0; i < list.size(); ++i)
    t.events.push_back(io::parse_fault_event(list[i], path, prefix + "[" + std::to_string(i) + "]"));
  sort_by_onset(t.events);
  t.sources.push_back(path);
  return t;
}

FaultEvent make_ad_hoc_event(const AdHocOptions& o) {
  // Exactly one kind: which option set it is what the error messages name.
  std::vector<const char*> kinds;
  if (o.effectiveness) kinds.push_back("--effectiveness");
  if (o.bias) kinds.push_back("--bias");
  if (o.stuck) kinds.push_back("--stuck");
  if (o.dead) kinds.push_back("--dead");
  if (o.intermittent) kinds.push_back("--intermittent");
  if (kinds.size() > 1)
    throw InputError(kinds[0], std::string("conflicts with ") + kinds[1] + ": give exactly one fault kind");
  if (!o.thruster) {
    throw InputError(kinds.empty() ? "--thruster" : kinds[0],
                     "an ad hoc fault needs --thruster N|all and exactly one of --effectiveness, --bias, --stuck, "
                     "--dead, --intermittent");
  }
  if (kinds.empty())
    throw InputError("--thruster",
                     "needs exactly one of --effectiveness E, --bias N, --stuck N, --dead, --intermittent E --period S");
  const char* kind_option = kinds[0];
  if (o.period_s && !o.intermittent) throw InputError("--period", "only applies to --intermittent");
  if (o.intermittent && !o.period_s) throw InputError("--intermittent", "needs --period S (the on/off period)");

  for (const auto& [v, name] : {std::pair{o.effectiveness, "--effectiveness"}, std::pair{o.bias, "--bias"},
                                std::pair{o.stuck, "--stuck"}, std::pair{o.intermittent, "--intermittent"},
                                std::pair{o.period_s, "--period"}, std::pair{o.at_s, "--at"},
                                std::pair{o.ramp_s, "--ramp"}, std::pair{o.for_s, "--for"}})
    require_finite(v, name);

  FaultEvent e;
  e.thruster = parse_thruster(*o.thruster);
  if (o.effectiveness) {
    e.kind = FaultKind::kEffectiveness;
    e.value = *o.effectiveness;
  } else if (o.bias) {
    e.kind = FaultKind::kBias;
    e.value = *o.bias;
  } else if (o.stuck) {
    e.kind = FaultKind::kStuck;
    e.value = *o.stuck;
  } else if (o.dead) {
    e.kind = FaultKind::kDead;
    e.value = 0.0;
  } else {
    e.kind = FaultKind::kIntermittent;
    e.value = *o.intermittent;
    e.period_s = *o.period_s;
  }
  e.start_s = o.at_s.value_or(0.0);
  e.ramp_s = o.ramp_s.value_or(0.0);
  e.duration_s = o.for_s.value_or(0.0);
  e.announced = !o.silent;

  const char* why = nullptr;
  if (!fault_event_is_valid(e, &why)) {
    // Point at the option the user has to change, from the core's reason.
    const std::string r = why ? why : "invalid fault event";
    std::string option = kind_option;
    if (r.find("thruster id") != std::string::npos) option = "--thruster";
    else if (r.find("start") != std::string::npos) option = "--at";
    else if (r.find("ramp") != std::string::npos) option = "--ramp";
    else if (r.find("duration") != std::string::npos) option = "--for";
    else if (r.find("period") != std::string::npos) option = "--period";
    throw InputError(option, r);
  }
  return e;
}

void append(Timeline& t, const Timeline& more) {
  if (t.events.size() + more.events.size() > static_cast<std::size_t>(kMaxFaultEvents))
    throw InputError("--timeline", "the timeline would hold " + std::to_string(t.events.size() + more.events.size()) +
                                       " events; at most " + std::to_string(kMaxFaultEvents) + " fit one timeline");
  t.events.insert(t.events.end(), more.events.begin(), more.events.end());
  t.sources.insert(t.sources.end(), more.sources.begin(), more.sources.end());
  if (!t.stack) t.stack = more.stack;
}

EventIds choose_event_ids(std::optional<std::int32_t> requested, std::size_t size, const std::set<std::int32_t>& held) {
  constexpr std::int64_t kMaxId = std::numeric_limits<std::int32_t>::max();
  const std::int64_t first = requested ? *requested : (held.empty() ? 1 : std::int64_t{*held.rbegin()} + 1);
  if (first < 1) throw InputError("--first-event-id", "must be >= 1");
  if (first + static_cast<std::int64_t>(size) - 1 > kMaxId)
    throw InputError("--first-event-id", requested ? "too large for the timeline's event ids"
                                                   : "another injector holds event ids up to the largest int32");
  EventIds ids;
  ids.first = static_cast<std::int32_t>(first);
  for (auto it = held.lower_bound(ids.first); it != held.end() && *it < first + static_cast<std::int64_t>(size); ++it)
    ids.collisions.push_back(*it);
  return ids;
}

std::string describe(const FaultEvent& e) {
  const std::string thruster = e.thruster == kAllThrusters ? std::string("all") : std::to_string(e.thruster);
  std::string s = fmt::format("{} thruster={} value={:g} start={:g} s ramp={:g} s duration={}", to_string(e.kind),
                              thruster, e.value, e.start_s, e.ramp_s,
                              e.duration_s > 0.0 ? fmt::format("{:g} s", e.duration_s) : std::string("permanent"));
  if (e.kind == FaultKind::kIntermittent) s += fmt::format(" period={:g} s", e.period_s);
  s += e.announced ? " announced" : " silent";
  return s;
}

}  // namespace auv::faults
