// The fault timeline auv-faults publishes (faults/timeline.cpp): parsing of scenarios, timeline files
// and ad hoc options, the order and ids of the events, and the errors that name what to fix.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "auv/io/config.hpp"
#include "input_error.hpp"
#include "timeline.hpp"

namespace fs = std::filesystem;
using auv::FaultKind;
using auv::faults::AdHocOptions;
using auv::faults::InputError;

namespace {

// Writes text to a fresh file under the test's tmp dir; returns its path.
std::string write_file(const std::string& name, const std::string& text) {
  fs::create_directories(AUV_TEST_TMP_DIR);
  const std::string path = std::string(AUV_TEST_TMP_DIR) + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// The option named by the InputError fn throws ("" if it throws none).
template <class F>
std::string input_error_option(F&& fn) {
  try {
    fn();
  } catch (const InputError& e) {
    return e.option();
  }
  return "";
}

// The key named by the ConfigError fn throws ("" if it throws none).
template <class F>
std::string config_error_key(F&& fn) {
  try {
    fn();
  } catch (const auv::io::ConfigError& e) {
    return e.key();
  }
  return "";
}

AdHocOptions effectiveness(const std::string& thruster, double e) {
  AdHocOptions o;
  o.thruster = thruster;
  o.effectiveness = e;
  return o;
}

struct ScenarioDir {
  ScenarioDir() { setenv("AUV_SCENARIO_DIR", AUV_TEST_SCENARIO_DIR, 1); }
};
const ScenarioDir kScenarioDir;

}  // namespace

TEST_CASE("a shipped scenario's timeline: its events in onset order and its vehicle id", "[faults][timeline]") {
  const auto t = auv::faults::load_scenario_timeline("fault1");
  REQUIRE(t.events.size() == 2);
  CHECK(t.events[0].thruster == 1);
  CHECK(t.events[1].thruster == 3);
  for (const auto& e : t.events) {
    CHECK(e.kind == FaultKind::kEffectiveness);
    CHECK(e.value == Approx(0.83));
    CHECK(e.start_s == 20.0);
  }
  REQUIRE(t.stack);
  CHECK(t.stack->vehicle_id == auv::io::StackParams{}.vehicle_id);
  REQUIRE(t.sources.size() == 1);
  CHECK(t.sources[0].find("fault1.yaml") != std::string::npos);
  CHECK(auv::faults::load_scenario_timeline("healthy").events.empty());
}

TEST_CASE("an unknown scenario is a ConfigError", "[faults][timeline]") {
  CHECK_THROWS_AS(auv::faults::load_scenario_timeline("no_such_scenario_here"), auv::io::ConfigError);
}

TEST_CASE("a timeline file: a bare list or a faults: mapping, sorted by onset (stable)", "[faults][timeline]") {
  const std::string list = "- {thruster: 4, kind: bias, value: 5, start_s: 30}\n"
                           "- {thruster: 2, kind: dead, start_s: 10}\n"
                           "- {thruster: all, kind: effectiveness, value: 0.5, start_s: 30}\n";
  for (const std::string& text : {list, "faults:\n" + [&] {
                                    std::string indented;
                                    for (std::size_t i = 0, j; i < list.size(); i = j + 1) {
                                      j = list.find('\n', i);
                                      indented += "  " + list.substr(i, j - i + 1);
                                    }
                                    return indented;
                                  }()}) {
    const auto t = auv::faults::load_timeline_file(write_file("list.yaml", text));
    REQUIRE(t.events.size() == 3);
    CHECK(t.events[0].thruster == 2);  // onset 10 first
    CHECK(t.events[0].kind == FaultKind::kDead);
    CHECK(t.events[1].thruster == 4);  // then the two at 30 s in file order
    CHECK(t.events[1].kind == FaultKind::kBias);
    CHECK(t.events[1].value == 5.0);
    CHECK(t.events[2].thruster == auv::kAllThrusters);
    CHECK_FALSE(t.stack);  // a bare list names no vehicle
  }
}

TEST_CASE("a timeline file that is a whole scenario is validated as one", "[faults][timeline]") {
  const auto t = auv::faults::load_timeline_file(
      write_file("scenario.yaml", "scenario: mine\nduration_s: 40\nstack:\n  vehicle_id: 7\nfaults:\n"
                                  "  - {thruster: 5, kind: stuck, value: 20, start_s: 3}\n"));
  REQUIRE(t.events.size() == 1);
  CHECK(t.events[0].kind == FaultKind::kStuck);
  REQUIRE(t.stack);
  CHECK(t.stack->vehicle_id == 7);
  // A scenario key with a bad value is refused with its key, as auv-sim would.
  CHECK(config_error_key([] {
          auv::faults::load_timeline_file(write_file("bad_scenario.yaml", "scenario: bad\nduration_s: -1\nfaults: []\n"));
        }) == "duration_s");
}

TEST_CASE("timeline file errors name the file's key", "[faults][timeline]") {
  CHECK(config_error_key([] {
          auv::faults::load_timeline_file(write_file("kind.yaml", "faults:\n  - {thruster: 2, kind: effectiveness, value: "
                                                                  "0.5, start_s: 1}\n  - {thruster: 4, kind: wobble, "
                                                                  "value: 0.5, start_s: 3}\n"));
        }) == "faults[1].kind");
  CHECK(config_error_key([] {
          auv::faults::load_timeline_file(write_file("list_kind.yaml", "- {thruster: 9, kind: dead, start_s: 1}\n"));
        }) == "[0].thruster");
  CHECK(config_error_key([] { auv::faults::load_timeline_file(write_file("notlist.yaml", "faults: 3\n")); }) ==
        "faults");
  CHECK(config_error_key([] { auv::faults::load_timeline_file(write_file("scalar.yaml", "just words\n")); }) ==
        "(top level)");
  // The configuration's own loader reads timeline files: the same refusals, the same keys.
  CHECK(config_error_key([] { auv::faults::load_timeline_file(write_file("syntax.yaml", "faults: [\n")); }) ==
        "line 2");
  CHECK(config_error_key([] { auv::faults::load_timeline_file(write_file("empty.yaml", "# nothing\n")); }) ==
        "(file)");
  CHECK(config_error_key([] { auv::faults::load_timeline_file(std::string(AUV_TEST_TMP_DIR)); }) == "(file)");
  CHECK(config_error_key([] {
          auv::faults::load_timeline_file(write_file("two_docs.yaml", "faults: []\n---\nfaults: []\n"));
        }) == "(document 2)");
  CHECK(config_error_key([] {
          auv::faults::load_timeline_file(write_file("dup.yaml", "faults: []\nfaults: []\n"));
        }) == "faults");
  CHECK(config_error_key([] { auv::faults::load_timeline_file(std::string(AUV_TEST_TMP_DIR) + "/missing.yaml"); }) ==
        "(file)");
  std::string many;
  for (int i = 0; i <= auv::kMaxFaultEvents; ++i) many += "- {thruster: 1, kind: dead, start_s: " + std::to_string(i) + "}\n";
  CHECK(config_error_key([&] { auv::faults::load_timeline_file(write_file("many.yaml", many)); }) == "(top level)");
}

TEST_CASE("ad hoc options make one event of each kind", "[faults][adhoc]") {
  auto o = effectiveness("3", 0.5);
  o.at_s = 12.0;
  o.ramp_s = 2.0;
  o.for_s = 5.0;
  o.silent = true;
  auto e = auv::faults::make_ad_hoc_event(o);
  CHECK(e.thruster == 3);
  CHECK(e.kind == FaultKind::kEffectiveness);
  CHECK(e.value == 0.5);
  CHECK(e.start_s == 12.0);
  CHECK(e.ramp_s == 2.0);
  CHECK(e.duration_s == 5.0);
  CHECK_FALSE(e.announced);

  AdHocOptions d;
  d.thruster = "all";
  d.dead = true;
  e = auv::faults::make_ad_hoc_event(d);
  CHECK(e.thruster == auv::kAllThrusters);
  CHECK(e.kind == FaultKind::kDead);
  CHECK(e.value == 0.0);
  CHECK(e.start_s == 0.0);  // defaults: now, abrupt, permanent, announced
  CHECK(e.duration_s == 0.0);
  CHECK(e.announced);

  AdHocOptions i;
  i.thruster = "7";
  i.intermittent = 0.2;
  i.period_s = 2.0;
  e = auv::faults::make_ad_hoc_event(i);
  CHECK(e.kind == FaultKind::kIntermittent);
  CHECK(e.period_s == 2.0);

  AdHocOptions b;
  b.thruster = "4";
  b.bias = -15.0;
  CHECK(auv::faults::make_ad_hoc_event(b).kind == FaultKind::kBias);
  AdHocOptions s;
  s.thruster = "2";
  s.stuck = 40.0;
  CHECK(auv::faults::make_ad_hoc_event(s).kind == FaultKind::kStuck);
}

// The option named when change is applied to a valid ad hoc fault (thruster 3 at E = 0.5).
template <class Change>
std::string option_refusing(Change&& change) {
  auto o = effectiveness("3", 0.5);
  change(o);
  return input_error_option([&] { auv::faults::make_ad_hoc_event(o); });
}

TEST_CASE("ad hoc errors name the option to fix", "[faults][adhoc]") {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  CHECK(option_refusing([](AdHocOptions&) {}).empty());  // the base is valid
  for (const char* bad : {"9", "3x", "", "0", "-1"})
    CHECK(option_refusing([&](AdHocOptions& o) { o.thruster = bad; }) == "--thruster");
  CHECK(option_refusing([](AdHocOptions& o) { o.effectiveness = 1.5; }) == "--effectiveness");
  CHECK(option_refusing([](AdHocOptions& o) { o.effectiveness = kNaN; }) == "--effectiveness");
  // Two kinds: the first is named, the message says which one conflicts.
  CHECK(option_refusing([](AdHocOptions& o) { o.dead = true; }) == "--effectiveness");
  CHECK(option_refusing([](AdHocOptions& o) { o.thruster.reset(); }) == "--effectiveness");  // no --thruster
  CHECK(option_refusing([](AdHocOptions& o) { o.effectiveness.reset(); }) == "--thruster");  // no kind
  CHECK(option_refusing([](AdHocOptions& o) { o.period_s = 2.0; }) == "--period");            // not intermittent
  CHECK(option_refusing([](AdHocOptions& o) {
          o.effectiveness.reset();
          o.intermittent = 0.5;
        }) == "--intermittent");  // needs --period
  CHECK(option_refusing([](AdHocOptions& o) { o.at_s = -1.0; }) == "--at");
  CHECK(option_refusing([](AdHocOptions& o) { o.at_s = kInf; }) == "--at");
  CHECK(option_refusing([](AdHocOptions& o) { o.ramp_s = -1.0; }) == "--ramp");
  CHECK(option_refusing([](AdHocOptions& o) { o.for_s = -1.0; }) == "--for");
}

TEST_CASE("any() sees every ad hoc option", "[faults][adhoc]") {
  CHECK_FALSE(AdHocOptions{}.any());
  AdHocOptions o;
  o.silent = true;
  CHECK(o.any());
  AdHocOptions p;
  p.for_s = 0.0;  // given as 0 is still given
  CHECK(p.any());
}

TEST_CASE("append keeps order and sources, and refuses more than one timeline holds", "[faults][timeline]") {
  auv::faults::Timeline t = auv::faults::load_scenario_timeline("fault1");
  auv::faults::Timeline more;
  more.events.push_back(auv::faults::make_ad_hoc_event(effectiveness("5", 0.1)));
  more.sources.emplace_back("command line");
  more.stack = auv::io::StackParams{};
  more.stack->vehicle_id = 9;
  auv::faults::append(t, more);
  REQUIRE(t.events.size() == 3);
  CHECK(t.events[2].thruster == 5);  // appended after the scenario's, not re-sorted (start 0 < 20)
  CHECK(t.sources.back() == "command line");
  CHECK(t.stack->vehicle_id == auv::io::StackParams{}.vehicle_id);  // the first source's vehicle stays

  auv::faults::Timeline full;
  full.events.resize(static_cast<std::size_t>(auv::kMaxFaultEvents) - 2);
  CHECK(input_error_option([&] { auv::faults::append(full, t); }) == "--timeline");
  full.events.resize(static_cast<std::size_t>(auv::kMaxFaultEvents) - 3);
  CHECK_NOTHROW(auv::faults::append(full, t));
  CHECK(full.events.size() == static_cast<std::size_t>(auv::kMaxFaultEvents));
}

TEST_CASE("event ids: above what other injectors hold unless one is asked for", "[faults][ids]") {
  using auv::faults::choose_event_ids;
  auto ids = choose_event_ids(std::nullopt, 2, {});
  CHECK(ids.first == 1);
  CHECK(ids.collisions.empty());
  // A running scenario holds 1 and 2: an ad hoc event takes 3 and overwrites nothing.
  ids = choose_event_ids(std::nullopt, 1, {1, 2});
  CHECK(ids.first == 3);
  CHECK(ids.collisions.empty());
  ids = choose_event_ids(std::nullopt, 3, {2, 9});
  CHECK(ids.first == 10);
  // An explicit id wins and reports exactly the ids it replaces.
  ids = choose_event_ids(1, 1, {1, 2});
  CHECK(ids.first == 1);
  CHECK(ids.collisions == std::vector<std::int32_t>{1});
  ids = choose_event_ids(2, 3, {1, 2, 4, 5});
  CHECK(ids.collisions == std::vector<std::int32_t>{2, 4});
  ids = choose_event_ids(10, 2, {1, 2});
  CHECK(ids.collisions.empty());
  // Ids must fit an int32.
  static constexpr std::int32_t kMax = std::numeric_limits<std::int32_t>::max();
  CHECK(choose_event_ids(kMax, 1, {}).first == kMax);
  CHECK(input_error_option([] { choose_event_ids(kMax, 2, {}); }) == "--first-event-id");
  CHECK(input_error_option([] { choose_event_ids(std::nullopt, 1, {kMax}); }) == "--first-event-id");
  CHECK(input_error_option([] { choose_event_ids(0, 1, {}); }) == "--first-event-id");
}

TEST_CASE("describe says kind, thruster, value and timing", "[faults][timeline]") {
  auto o = effectiveness("3", 0.83);
  o.at_s = 20.0;
  CHECK(auv::faults::describe(auv::faults::make_ad_hoc_event(o)) ==
        "effectiveness thruster=3 value=0.83 start=20 s ramp=0 s duration=permanent announced");
  AdHocOptions i;
  i.thruster = "all";
  i.intermittent = 0.2;
  i.period_s = 2.0;
  i.for_s = 40.0;
  i.silent = true;
  CHECK(auv::faults::describe(auv::faults::make_ad_hoc_event(i)) ==
        "intermittent thruster=all value=0.2 start=0 s ramp=0 s duration=40 s period=2 s silent");
}
