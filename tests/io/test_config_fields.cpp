// The field lists (auv/io/config_fields.hpp): every field round-trips through to_yaml by
// construction, equal() sees every field, enum names parse back, and docs/configuration.md is
// what the lists generate.
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include <catch2/catch.hpp>

#include "auv/io/calibration.hpp"
#include "auv/io/config.hpp"
#include "auv/io/config_fields.hpp"

using namespace auv;
using io::Field;

namespace {

/// Walks a field list, counting every number (list elements one by one) and changing the
/// `target`-th one to its `attempt`-th candidate value. Records every key it walks.
class Perturb {
 public:
  Perturb(int target, int attempt) : target_(target), attempt_(attempt) {}

  template <class T>
  void field(const Field& f, T& x) {
    const std::string k = at(f.key);
    keys.insert(k);
    if constexpr (std::is_same_v<T, std::array<double, 5>>) {
      for (std::size_t i = 0; i < x.size(); ++i) hit(x[i], k + "[" + std::to_string(i) + "]");
    } else if constexpr (std::is_base_of_v<Eigen::MatrixBase<T>, T>) {
      for (Eigen::Index i = 0; i < x.size(); ++i) hit(x(i), k + "[" + std::to_string(i) + "]");
    } else {
      hit(x, k);
    }
  }

  template <class Body>
  void section(const char* key, const char*, Body&& body) {
    const std::string saved = path_;
    path_ = at(key);
    body();
    path_ = saved;
  }

  void events(const Field& f, FaultSchedule& schedule) {
    std::vector<FaultEvent> list;
    for (int i = 0; i < schedule.size(); ++i) list.push_back(schedule.event(i));
    const std::string saved = path_, base = at(f.key);
    for (std::size_t i = 0; i < list.size(); ++i) {
      path_ = base + "[" + std::to_string(i) + "]";
      io::visit_fields(*this, list[i]);
    }
    path_ = saved;
    schedule.clear();
    for (const FaultEvent& e : list) valid = schedule.add(e) && valid;
  }

  int count = 0;              ///< numbers walked
  bool changed = false;       ///< the target got a new value
  bool valid = true;          ///< false when a changed event no longer fits its schedule
  std::string key;            ///< the target's key
  std::set<std::string> keys; ///< every leaf key walked

 private:
  std::string at(const char* k) const { return path_.empty() ? k : path_ + "." + k; }

  template <class T>
  void hit(T& x, const std::string& k) {
    if (count++ != target_) return;
    key = k;
    const std::optional<T> v = candidate(x);
    bool same = false;  // 2·0 is no new value
    if constexpr (std::is_arithmetic_v<T>) same = v && *v == x;
    if (v && !same) {
      x = *v;
      changed = true;
    }
  }

  template <class T>
  std::optional<T> candidate(const T& x) const {
    if constexpr (std::is_same_v<T, double>) {
      const double d = (std::abs(x) + 1.0) / 64.0;
      const double c[] = {x + d, x - d, 2.0 * x, 0.5 * x, x + 1.0, 3.0 * x};
      if (attempt_ < 6) return c[attempt_];
    } else if constexpr (std::is_same_v<T, int>) {
      if (attempt_ < 2) return attempt_ == 0 ? x + 1 : x - 1;
    } else if constexpr (std::is_same_v<T, std::uint64_t>) {
      if (attempt_ == 0) return x + 1;
    } else if constexpr (std::is_same_v<T, bool>) {
      if (attempt_ == 0) return !x;
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (attempt_ == 0) return x + "_changed";
    } else if constexpr (std::is_same_v<T, std::optional<Calibration>>) {
      // The other of "none" and a file (the shipped ODIN calibration).
      if (attempt_ == 0)
        return x ? std::optional<Calibration>()
                 : io::load_calibration((std::filesystem::absolute(AUV_TEST_SCENARIO_DIR "/../../bridge/config") /
                                         "odin-thruster.yaml").lexically_normal().string());  // as a config names it
    } else if constexpr (std::is_enum_v<T>) {
      const auto& names = enum_names(x);
      std::size_t at = 0;
      while (names[at].value != x) ++at;
      if (static_cast<std::size_t>(attempt_) + 1 < names.size())
        return names[(at + 1 + static_cast<std::size_t>(attempt_)) % names.size()].value;
    }
    return std::nullopt;
  }

  int target_;
  int attempt_;
  std::string path_;
};

/// A configuration with something in every part: two fault events, one on every thruster.
io::RunConfig rich_config() {
  io::RunConfig rc = io::load_run_config("intermittent");
  const FaultEvent e = io::parse_fault_event(
      YAML::Load("{thruster: all, kind: bias, value: 2.5, start_s: 50, ramp_s: 1.5, duration_s: 5, announced: false}"),
      "rich", "faults[1]");
  REQUIRE(rc.scenario.faults.add(e));
  REQUIRE(rc.scenario.faults.size() == 2);
  rc.scenario.thrusters.lag_s = 0.1;  // a calibrated lag, so controller.lag_compensation.enabled may be switched on
  rc.scenario.fdi.dither.felt_yaw_moment_nm = 0.5;  // so fdi.estimator.common_rate may walk
  io::validate(rc, "rich");
  return rc;
}

}  // namespace

TEST_CASE("every field of the list round-trips through to_yaml, and equal() sees it", "[config]") {
  const io::RunConfig base = rich_config();
  Perturb counter(-1, 0);
  io::RunConfig walked = base;
  io::visit_fields(counter, walked);
  INFO("numbers in the list: " << counter.count);
  REQUIRE(counter.count > 100);  // 6-vectors, 2 events × 8 keys, the stack…
  REQUIRE(io::equal(walked, base));
  int covered = 0;
  for (int target = 0; target < counter.count; ++target) {
    bool done = false;
    std::string key;
    for (int attempt = 0; attempt < 6 && !done; ++attempt) {
      io::RunConfig c = base;
      Perturb p(target, attempt);
      io::visit_fields(p, c);
      key = p.key;
      if (!p.changed || !p.valid) continue;
      try {
        io::validate(c, "perturbed");
      } catch (const io::ConfigError&) {
        continue;  // outside its range or a cross-field rule: try the next candidate
      }
      INFO("field " << key);
      CHECK_FALSE(io::equal(c, base));
      const io::RunConfig back = io::load_run_config_from_string(io::to_yaml(c), "perturbed.yaml");
      CHECK(io::first_difference(back, c) == "");
      done = true;
    }
    INFO("no valid distinct value found for " << key);
    CHECK(done);
    covered += done ? 1 : 0;
  }
  CHECK(covered == counter.count);
}

TEST_CASE("first_difference names the key that differs", "[config]") {
  const io::RunConfig a = rich_config();
  io::RunConfig b = a;
  CHECK(io::first_difference(a, b).empty());
  b.scenario.controller.k1(2) += 0.5;
  CHECK(io::first_difference(a, b) == "controller.k1[2]");
  b = a;
  b.stack.health_rate_hz = 20.0;
  CHECK(io::first_difference(a, b) == "stack.health_rate_hz");
  b = a;
  b.scenario.faults.clear();
  CHECK(io::first_difference(a, b) == "faults.size");
  b = a;
  b.source = "elsewhere";  // not a key
  CHECK(io::equal(a, b));
}

TEST_CASE("enum names are written once and parse back", "[config]") {
  for (const auto& n : kFaultKindNames) {
    CHECK(io::parse_fault_kind(n.name, "f", "k") == n.value);
    CHECK(std::string(to_string(n.value)) == n.name);
  }
  for (const auto& n : kControllerModeNames) {
    const io::RunConfig rc =
        io::load_run_config_from_string(std::string("controller:\n  mode: ") + n.name + "\n", "m.yaml");
    CHECK(rc.scenario.controller.mode == n.value);
    CHECK(std::string(to_string(n.value)) == n.name);
  }
  for (const auto& n : kAllocationNames) {
    const io::RunConfig rc =
        io::load_run_config_from_string(std::string("controller:\n  allocation: ") + n.name + "\n", "a.yaml");
    CHECK(rc.scenario.allocation == n.value);
  }
  for (const auto& n : kReferenceKindNames) {
    const io::RunConfig rc =
        io::load_run_config_from_string(std::string("reference:\n  kind: ") + n.name + "\n", "r.yaml");
    CHECK(rc.scenario.reference.kind == n.value);
    CHECK(std::string(to_string(n.value)) == n.name);
  }
  CHECK_THROWS_AS(io::parse_fault_kind("stuk", "f", "k"), io::ConfigError);
  CHECK(enum_value<AllocationStrategy>("minmax") == AllocationStrategy::kMinMax);
  CHECK_FALSE(enum_value<ControllerMode>("lqr").has_value());
  CHECK(enum_name_list<ControllerMode>() ==
        std::vector<std::string>{"apism", "apism-paper", "apism-no-rbf", "smc", "pid"});
}

TEST_CASE("docs/configuration.md is generated from the field lists", "[config]") {
  const std::string doc = io::configuration_reference_markdown();
  std::ifstream in(AUV_TEST_DOCS_DIR "/configuration.md");
  REQUIRE(in);
  std::stringstream committed;
  committed << in.rdbuf();
  INFO("regenerate: cmake --build build --target config_reference && "
       "build/tests/io/config_reference > docs/configuration.md");
  CHECK(committed.str() == doc);
  // Every key of the list is in it, with its unit and range.
  Perturb keys(-1, 0);
  io::RunConfig rc = rich_config();
  io::visit_fields(keys, rc);
  for (const std::string& k : keys.keys) {
    const std::string shown = k.rfind("faults[", 0) == 0 ? k.substr(k.find('.') + 1) : k;
    INFO("key " << shown);
    CHECK(doc.find("`" + shown + "`") != std::string::npos);
  }
  CHECK(doc.find("| `duration_s` | s | 150 | (0, 86400] |") != std::string::npos);
  CHECK(doc.find("| `rates.plant_hz` | Hz | 1000 | (0, 100000] |") != std::string::npos);
}
