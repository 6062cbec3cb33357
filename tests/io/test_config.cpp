// YAML configuration (auv_io): shipped scenarios, to_yaml round trip, and every rejection naming
// the file, the key and a reason. The field-list tests (every field round-trips, the reference
// is generated) are in test_config_fields.cpp.
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <Eigen/Eigenvalues>

#include "auv/core/rigid_body.hpp"
#include "auv/io/config.hpp"

using namespace auv;
using io::ConfigError;

namespace {

const char* const kScenarios[] = {"healthy", "fault1", "fault2", "stuck", "dead", "bias", "intermittent"};

/// Loads `yaml` expecting a ConfigError whose key contains `key`; returns it.
ConfigError expect_error(const std::string& yaml, const std::string& key) {
  try {
    io::load_run_config_from_string(yaml, "bad.yaml");
  } catch (const ConfigError& e) {
    INFO("message: " << e.what());
    CHECK(e.file() == "bad.yaml");
    CHECK(e.key().find(key) != std::string::npos);
    CHECK_FALSE(e.reason().empty());
    const std::string what = e.what();
    CHECK(what.find("bad.yaml") != std::string::npos);
    CHECK(what.find(key) != std::string::npos);
    return e;
  }
  FAIL("no ConfigError for:\n" << yaml);
  return ConfigError("", "", "");
}

}  // namespace

TEST_CASE("every shipped scenario loads and validates", "[config]") {
  CHECK(std::filesystem::path(io::scenario_directory()) == std::filesystem::path(AUV_TEST_SCENARIO_DIR));
  for (const char* name : kScenarios) {
    INFO("scenario " << name);
    io::RunConfig rc;
    REQUIRE_NOTHROW(rc = io::load_run_config(name));
    CHECK(rc.scenario.name == name);
    CHECK(rc.scenario.duration_s > 0.0);
    if (std::string(name) == "fault1" || std::string(name) == "fault2" || std::string(name) == "healthy")
      CHECK(rc.scenario.duration_s == 150.0);  // the paper's 150 s
    CHECK(rc.source.find(name) != std::string::npos);
    CHECK(rc.scenario.controller.mode == ControllerMode::kApism);
    if (std::string(name) == "healthy") CHECK(rc.scenario.faults.size() == 0);
    else CHECK(rc.scenario.faults.size() >= 1);
  }
  // The paper's faults.
  const io::RunConfig f1 = io::load_run_config("fault1");
  REQUIRE(f1.scenario.faults.size() == 2);
  Vec8 e;
  e << 0.83, 1, 0.83, 1, 1, 1, 1, 1;
  CHECK((f1.scenario.faults.evaluate(30.0).effectiveness - e).cwiseAbs().maxCoeff() < 1e-15);
  CHECK((f1.scenario.faults.evaluate(19.9).effectiveness - Vec8::Ones()).cwiseAbs().maxCoeff() == 0.0);
  const io::RunConfig f2 = io::load_run_config("fault2");
  CHECK((f2.scenario.faults.evaluate(320.0).effectiveness - Vec8::Constant(0.5)).cwiseAbs().maxCoeff() < 1e-12);
  // Defaults are the paper's Table 1.
  const ApismParams& p = f1.scenario.controller;
  CHECK(p.k1(3) == 3.0);
  CHECK(p.k2(0) == 0.01);
  CHECK(p.k3(5) == 0.25);
  CHECK(p.alpha[4] == 0.001);
  // A path works too.
  CHECK(io::load_run_config(std::string(AUV_TEST_SCENARIO_DIR) + "/fault1.yaml").scenario.name == "fault1");
}

TEST_CASE("to_yaml -> load round-trips to the same configuration", "[config]") {
  for (const char* name : kScenarios) {
    INFO("scenario " << name);
    const io::RunConfig a = io::load_run_config(name);
    const std::string y = io::to_yaml(a);
    const io::RunConfig b = io::load_run_config_from_string(y, std::string(name) + " (round trip)");
    CHECK(io::first_difference(a, b).empty());
    CHECK(io::equal(a, b));
    CHECK(io::to_yaml(b) == y);  // a fixed point
  }
  // Non-default values survive too (awkward doubles, every switch, a setpoint).
  io::RunConfig c = io::load_run_config("intermittent");
  c.scenario.controller.mode = ControllerMode::kApismPaper;
  c.scenario.allocation = AllocationStrategy::kMinMax;
  c.scenario.controller.k1(2) = 1.0 / 3.0;
  c.scenario.controller.seed = 12345678901234ULL;
  c.scenario.controller.boundary_layer = 0.1;
  c.scenario.controller.leakage = 1e-7;
  c.scenario.reference.kind = ReferenceKind::kSetpoint;
  c.scenario.reference.setpoint << 1, 2, 3, 0.1, 0.2, 0.3;
  c.scenario.plant.initial.eta(0) = 0.1 + 0.2;
  const io::RunConfig d = io::load_run_config_from_string(io::to_yaml(c), "rt.yaml");
  CHECK(io::first_difference(c, d).empty());
  CHECK((c.scenario.reference.setpoint - d.scenario.reference.setpoint).norm() == 0.0);
  CHECK(d.scenario.plant.initial.eta(0) == 0.1 + 0.2);
}

TEST_CASE("partial files overlay the defaults", "[config]") {
  const io::RunConfig rc = io::load_run_config_from_string(
      "scenario: custom\nduration_s: 12.5\ncontroller:\n  mode: apism-paper\n  k1: [2, 2, 2, 3, 3, 3]\n", "c.yaml");
  CHECK(rc.scenario.name == "custom");
  CHECK(rc.scenario.duration_s == 12.5);
  CHECK(rc.scenario.controller.mode == ControllerMode::kApismPaper);
  CHECK(rc.scenario.controller.k1(0) == 2.0);
  CHECK(rc.scenario.controller.k2(3) == 0.5);  // untouched default
  CHECK(rc.scenario.vehicle.mass_kg == 125.0);
  CHECK(rc.scenario.faults.size() == 0);
}

TEST_CASE("rejections name the file, the key and a reason", "[config]") {
  SECTION("unknown keys (typos)") {
    expect_error("duraton_s: 10\n", "duraton_s");
    const ConfigError e = expect_error("controller:\n  k11: [1, 1, 1, 3, 3, 3]\n", "controller.k11");
    CHECK(e.reason().find("unknown") != std::string::npos);
    expect_error("plant:\n  disturbance:\n    amplitudes: [1, 1, 1, 1, 1, 1]\n", "plant.disturbance.amplitudes");
    expect_error("faults:\n  - {thruster: 1, kind: bias, value: 3, start_s: 1, ramp: 2}\n", "faults[0].ramp");
  }
  SECTION("negative mass") { expect_error("vehicle:\n  mass_kg: -5\n", "vehicle.mass_kg"); }
  SECTION("non-finite numbers") {
    const ConfigError e = expect_error("controller:\n  k1: [.nan, 1, 1, 3, 3, 3]\n", "controller.k1[0]");
    CHECK(e.reason().find("finite") != std::string::npos);
    expect_error("duration_s: .inf\n", "duration_s");
    expect_error("vehicle:\n  radius_m: -.inf\n", "vehicle.radius_m");
    expect_error("faults:\n  - {thruster: 2, kind: effectiveness, value: .nan, start_s: 20}\n", "faults[0].value");
  }
  SECTION("nominal mass matrix not SPD") {
    OdinHull h;
    h.cg_below_centre_m = 1.0;
    const double min_eig = Eigen::SelfAdjointEigenSolver<Mat6>(mass_matrix(nominal_params(h))).eigenvalues().minCoeff();
    REQUIRE(min_eig < 0.0);  // the test's premise: zd = 1 m makes M̄ indefinite
    const ConfigError e = expect_error("vehicle:\n  cg_below_centre_m: 1.0\n", "vehicle");
    CHECK(e.reason().find("positive definite") != std::string::npos);
  }
  SECTION("true plant mass matrix not SPD") {
    const ConfigError e = expect_error("plant:\n  inertia_scale: 0.01\n", "plant");
    CHECK(e.reason().find("positive definite") != std::string::npos);
  }
  SECTION("k1^2 - 4 k2 < 0") {
    const ConfigError e =
        expect_error("controller:\n  k2: [0.01, 0.01, 0.01, 5, 0.5, 0.5]\n", "controller.k2[3]");
    CHECK(e.reason().find("k1") != std::string::npos);
  }
  SECTION("alpha <= 0") {
    expect_error("controller:\n  alpha: [1, 1, 0.5, 0.5, 0]\n", "controller.alpha[4]");
    expect_error("controller:\n  alpha: [-1, 1, 0.5, 0.5, 0.001]\n", "controller.alpha[0]");
  }
  SECTION("Ks <= 0") { expect_error("controller:\n  ks: [1, 1, 1, 1, 1, -1]\n", "controller.ks[5]"); }
  SECTION("active allocation only with the project's mode, estimator time constant > 0") {
    const ConfigError e =
        expect_error("controller:\n  mode: apism-paper\n  active_allocation: true\n", "controller.active_allocation");
    CHECK(e.reason().find("passive") != std::string::npos);
    expect_error("controller:\n  estimator_time_constant_s: 0\n", "controller.estimator_time_constant_s");
    expect_error("controller:\n  active_allocation: maybe\n", "controller.active_allocation");
  }
  SECTION("fdi: the dither at most 10 N per thruster, the sensor noise non-negative") {
    const ConfigError e = expect_error("fdi:\n  dither:\n    amplitude_n: 11\n", "fdi.dither.amplitude_n");
    CHECK(e.reason().find("10") != std::string::npos);
    expect_error("fdi:\n  enabled: perhaps\n", "fdi.enabled");
    expect_error("fdi:\n  estimator:\n    learn_window_s: 0\n", "fdi.estimator.learn_window_s");
    expect_error("plant:\n  sensor_noise:\n    stddev: -0.001\n", "plant.sensor_noise.stddev");
  }
  SECTION("fdi: the common factor walks only with the felt yaw moment, whose thrust leaves the null-space tones room") {
    const ConfigError e = expect_error("fdi:\n  estimator:\n    common_rate: 0.001\n", "fdi.estimator.common_rate");
    CHECK(e.reason().find("felt_yaw_moment_nm") != std::string::npos);
    // 3 N·m asks 1.48 N of one thruster: more than a 1 N dither.
    const ConfigError big = expect_error("fdi:\n  dither:\n    amplitude_n: 1\n    felt_yaw_moment_nm: 3\n",
                                         "fdi.dither.felt_yaw_moment_nm");
    CHECK(big.reason().find("amplitude_n = 1 N") != std::string::npos);
    expect_error("fdi:\n  dither:\n    felt_yaw_moment_nm: -1\n", "fdi.dither.felt_yaw_moment_nm");
    const io::RunConfig rc = io::load_run_config("fault2-felt");
    CHECK(rc.scenario.fdi.enabled);
    CHECK(rc.scenario.fdi.dither.felt_yaw_moment_nm == 1.0);
    CHECK(rc.scenario.fdi.estimator.common_rate == 0.001);
    CHECK(rc.scenario.fdi.estimator.freeze_damping);
    CHECK_FALSE(io::load_run_config("fault2").scenario.fdi.estimator.freeze_damping);
    CHECK(io::load_run_config("fault2").scenario.fdi.estimator.common_rate == 0.0);  // off by default
  }
  SECTION("lag compensation: needs the thrusters' calibrated lag, its lead ratio in (0, 1)") {
    const ConfigError e =
        expect_error("controller:\n  lag_compensation:\n    enabled: true\n", "controller.lag_compensation.enabled");
    CHECK(e.reason().find("thrusters.lag_s") != std::string::npos);
    expect_error("controller:\n  lag_compensation:\n    lead_ratio: 1\n", "controller.lag_compensation.lead_ratio");
    expect_error("controller:\n  lag_compensation:\n    lead_ratio: 0\n", "controller.lag_compensation.lead_ratio");
    expect_error("thrusters:\n  lag_s: -0.1\n", "thrusters.lag_s");
    expect_error("fdi:\n  estimator:\n    thrust_lag_s: 0.2\n", "fdi.estimator.thrust_lag_s");  // now thrusters.lag_s
  }
  SECTION("the thrusters' told dead band: non-negative and below the saturation") {
    expect_error("thrusters:\n  dead_band_n: -1\n", "thrusters.dead_band_n");
    const ConfigError e = expect_error("thrusters:\n  dead_band_n: 150\n", "thrusters.dead_band_n");
    CHECK(e.reason().find("below thrusters.umax_n = 150 N") != std::string::npos);
    const io::RunConfig rc = io::load_run_config("fault1-robust");
    CHECK(rc.scenario.thrusters.dead_band_n == 5.0);  // the calibrated dead band, told
    CHECK(motion_fdi_params(rc.scenario).thrust_dead_band_n == 5.0);
  }
  SECTION("effectiveness 1.5") {
    const ConfigError e =
        expect_error("faults:\n  - {thruster: 1, kind: effectiveness, value: 1.5, start_s: 20}\n", "faults[0].value");
    CHECK(e.reason().find("effectiveness") != std::string::npos);
  }
  SECTION("thruster 9") {
    expect_error("faults:\n  - {thruster: 1, kind: dead, start_s: 5}\n  - {thruster: 9, kind: dead, start_s: 20}\n",
                 "faults[1].thruster");
    // 0 means every thruster inside the program, but a file says "all".
    const ConfigError e = expect_error("faults:\n  - {thruster: 0, kind: dead, start_s: 5}\n", "faults[0].thruster");
    CHECK(e.reason().find("all") != std::string::npos);
    CHECK(io::load_run_config_from_string("faults:\n  - {thruster: all, kind: dead, start_s: 5}\n", "all.yaml")
              .scenario.faults.event(0)
              .thruster == kAllThrusters);
  }
  SECTION("unknown fault kind") {
    const ConfigError e = expect_error("faults:\n  - {thruster: 1, kind: stuk, value: 3, start_s: 20}\n", "faults[0].kind");
    CHECK(e.reason().find("stuk") != std::string::npos);
  }
  SECTION("wrong list length") {
    const ConfigError e = expect_error("controller:\n  k1: [1, 1, 1]\n", "controller.k1");
    CHECK(e.reason().find("6") != std::string::npos);
    expect_error("controller:\n  alpha: [1, 1, 0.5, 0.5, 0.001, 1]\n", "controller.alpha");
  }
  SECTION("plant rate not a multiple of the controller rate") {
    expect_error("rates:\n  controller_hz: 300\n  plant_hz: 1000\n", "rates.plant_hz");
  }
  SECTION("YAML syntax error") {
    const ConfigError e = expect_error("controller: [1, 2\nduration_s: 3\n", "line");
    CHECK(e.reason().find("YAML") != std::string::npos);
  }
  SECTION("wrong types") {
    expect_error("duration_s: ten\n", "duration_s");
    expect_error("controller:\n  mode: lqr\n", "controller.mode");
    expect_error("controller: 3\n", "controller");
  }
}

TEST_CASE("missing files and unknown scenario names", "[config]") {
  try {
    io::load_run_config("/nonexistent/dir/x.yaml");
    FAIL("no error for a missing file");
  } catch (const ConfigError& e) {
    CHECK(e.file() == "/nonexistent/dir/x.yaml");
    CHECK_FALSE(e.reason().empty());
  }
  try {
    io::load_run_config("no_such_scenario");
    FAIL("no error for an unknown scenario");
  } catch (const ConfigError& e) {
    const std::string w = e.what();
    CHECK(w.find("no_such_scenario") != std::string::npos);
    CHECK(e.reason().find("no such scenario") != std::string::npos);
  }
}

TEST_CASE("AUV_SCENARIO_DIR overrides the scenario directory", "[config]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(AUV_TEST_TMP_DIR) / "scenario_dir";
  fs::create_directories(dir);
  {
    std::ofstream(dir / "mine.yaml") << "scenario: mine\nduration_s: 7\n";
  }
  REQUIRE(setenv("AUV_SCENARIO_DIR", dir.string().c_str(), 1) == 0);
  CHECK(io::scenario_directory() == dir.string());
  CHECK(io::resolve_scenario_path("mine") == (dir / "mine.yaml").string());
  io::RunConfig rc;
  bool loaded = false;
  try {
    rc = io::load_run_config("mine");
    loaded = true;
  } catch (...) {
  }
  unsetenv("AUV_SCENARIO_DIR");
  REQUIRE(loaded);
  CHECK(rc.scenario.name == "mine");
  CHECK(rc.scenario.duration_s == 7.0);
  CHECK(io::scenario_directory() == std::string(AUV_TEST_SCENARIO_DIR));
}

TEST_CASE("YAML that is not a scenario is refused (issue 8)", "[config]") {
  SECTION("an empty file, or one with only comments") {
    expect_error("", "(file)");
    const ConfigError e = expect_error("# a scenario\n\n# nothing else\n", "(file)");
    CHECK(e.reason().find("empty") != std::string::npos);
    expect_error("---\n", "(file)");
  }
  SECTION("a path that is a directory") {
    const std::filesystem::path dir = std::filesystem::path(AUV_TEST_TMP_DIR) / "a_directory.yaml";
    std::filesystem::create_directories(dir);
    try {
      io::load_run_config(dir.string());
      FAIL("a directory loaded as a scenario");
    } catch (const ConfigError& e) {
      CHECK(e.file() == dir.string());
      CHECK(e.reason().find("directory") != std::string::npos);
    }
  }
  SECTION("a truncated mapping: a key present with no value") {
    ConfigError e = expect_error("scenario: cut\nstack:\n", "stack");
    CHECK(e.reason().find("no value") != std::string::npos);
    e = expect_error("plant:\n  mass_scale:", "plant.mass_scale");
    CHECK(e.reason().find("no value") != std::string::npos);
    expect_error("controller:\n  mode: apism\n  k1:\n", "controller.k1");
    expect_error("faults:\n", "faults");
    expect_error("faults:\n  - {thruster: 1, kind: bias, value: 3, start_s: 1, ramp_s: }\n", "faults[0].ramp_s");
    expect_error("scenario:\n", "scenario");
  }
  SECTION("a duplicate key at any level names the key and both lines") {
    ConfigError e = expect_error("duration_s: 10\nduration_s: 20\n", "duration_s");
    CHECK(e.reason().find("duplicate") != std::string::npos);
    CHECK(e.reason().find("lines 1 and 2") != std::string::npos);
    e = expect_error("controller:\n  leakage: 0\n  mode: apism\n  leakage: 1\n", "controller.leakage");
    CHECK(e.reason().find("lines 2 and 4") != std::string::npos);
    expect_error("faults:\n  - {thruster: 1, kind: bias, value: 3, start_s: 1, value: 4}\n", "faults[0].value");
    expect_error("plant:\n  disturbance:\n    phase_rad: [0, 0, 0, 0, 0, 0]\n    phase_rad: [0, 0, 0, 0, 0, 0]\n",
                 "plant.disturbance.phase_rad");
  }
  SECTION("an alias inside its own anchor (a cycle) is an error, never a stack overflow") {
    // The fuzzer's find: the duplicate-key walk followed the alias round and round.
    expect_error("plant: &x {mass_scale: 1, y: *x}\n", "plant.y");
    expect_error("faults: &x [*x]\n", "faults[0]");
    expect_error("x: &x [0, {b: *x}]\n", "x");
  }
  SECTION("aliases of aliases are walked once each, not once per path (a billion laughs)") {
    std::string yaml = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
    for (int i = 1; i < 10; ++i) {  // 10^10 paths to the last list's leaves
      yaml += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
      for (int j = 0; j < 10; ++j) yaml += (j ? ", *a" : "*a") + std::to_string(i - 1);
      yaml += "]\n";
    }
    const auto t0 = std::chrono::steady_clock::now();
    expect_error(yaml, "a0");
    CHECK(std::chrono::steady_clock::now() - t0 < std::chrono::seconds(5));
  }
  SECTION("a second YAML document") {
    const ConfigError e = expect_error("duration_s: 10\n---\nduration_s: 20\n", "document 2");
    CHECK(e.reason().find("line 3") != std::string::npos);
    expect_error("---\nscenario: a\n---\nscenario: b\n", "document 2");
  }
  SECTION("an unknown key inside a fault event is reported as unknown, before any missing key") {
    ConfigError e = expect_error("faults:\n  - {thruster: 1, kind: bias, value: 3, startt: 1}\n", "faults[0].startt");
    CHECK(e.reason() == "unknown key");
    e = expect_error("faults:\n  - {thruster: 1, knd: bias}\n", "faults[0].knd");
    CHECK(e.reason() == "unknown key");
    // With every key known, a missing one is still reported as missing.
    e = expect_error("faults:\n  - {thruster: 1, kind: bias, value: 3}\n", "faults[0].start_s");
    CHECK(e.reason().find("missing") != std::string::npos);
  }
  SECTION("durations, rates and time-outs are bounded to their documented ranges") {
    ConfigError e = expect_error("duration_s: 1e308\n", "duration_s");
    CHECK(e.reason().find("86400") != std::string::npos);
    expect_error("duration_s: 86400.5\n", "duration_s");
    expect_error("rates:\n  controller_hz: 1000\n  plant_hz: 1e6\n", "rates.plant_hz");
    expect_error("stack:\n  health_rate_hz: 1e300\n", "stack.health_rate_hz");
    expect_error("stack:\n  command_timeout_s: 1e300\n", "stack.command_timeout_s");
    expect_error("stack:\n  state_max_age_s: 4000\n", "stack.state_max_age_s");
    expect_error("stack:\n  liveliness_lease_s: 1e9\n", "stack.liveliness_lease_s");
    expect_error("stack:\n  lockstep_timeout_s: 1e9\n", "stack.lockstep_timeout_s");
    expect_error("stack:\n  deadline_periods: 1e300\n", "stack.deadline_periods");
    expect_error("stack:\n  missing_state_periods: 2000000000\n", "stack.missing_state_periods");
    expect_error("controller:\n  estimator_time_constant_s: 1e300\n", "controller.estimator_time_constant_s");
    expect_error("metrics:\n  settle_hold_s: 1e300\n", "metrics.settle_hold_s");
    expect_error("faults:\n  - {thruster: 1, kind: dead, start_s: 1e300}\n", "faults[0].start_s");
    expect_error("faults:\n  - {thruster: 1, kind: dead, start_s: 1, duration_s: 1e300}\n", "faults[0].duration_s");
    // The bounds themselves are accepted.
    CHECK(io::load_run_config_from_string("duration_s: 86400\n", "ok.yaml").scenario.duration_s == 86400.0);
    // validate() applies the same ranges to values set after loading (a command-line override).
    io::RunConfig rc = io::load_run_config("fault1");
    rc.scenario.duration_s = 1e308;
    CHECK_THROWS_AS(io::validate(rc, "override"), ConfigError);
    rc.scenario.duration_s = std::nan("");
    CHECK_THROWS_AS(io::validate(rc, "override"), ConfigError);
  }
}

namespace {

/// True when load_run_config_from_string(yaml) ends within `seconds` with a ConfigError (run in a
/// child process, so a loader that never returns fails the test instead of hanging it).
bool refused_in_time(const std::string& yaml, int seconds) {
  const pid_t child = fork();
  if (child == 0) {
    alarm(static_cast<unsigned>(seconds));  // SIGALRM ends a child that hangs
    try {
      io::load_run_config_from_string(yaml, "bad.yaml");
    } catch (const ConfigError&) {
      _exit(0);
    } catch (...) {
    }
    _exit(1);
  }
  int status = 0;
  waitpid(child, &status, 0);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

}  // namespace

TEST_CASE("text yaml-cpp 0.7 parses into endless empty documents is refused, not looped on (fuzz)", "[config]") {
  // Old code: YAML::LoadAll never returned on these and grew by ~100 MB/s (fuzz_config found it;
  // the inputs are in fuzz/corpus/fuzz_config/regress_*).
  REQUIRE(refused_in_time(",", 5));
  REQUIRE(refused_in_time(",\n", 5));
  REQUIRE(refused_in_time(", rampi\n", 5));
  REQUIRE(refused_in_time("scenario: a\n,\n", 5));
  const ConfigError e = expect_error(",", "(file)");
  CHECK(e.reason().find("empty") != std::string::npos);
  // Documents are still counted as before.
  expect_error("duration_s: 10\n---\n---\n", "document 2");
  expect_error("---\n---\n", "(file)");
  CHECK(io::load_run_config_from_string("scenario: a\n...\n", "ok.yaml").scenario.name == "a");
}

TEST_CASE("text that is not UTF-8 is refused, since config.yaml could not carry it (fuzz)", "[config]") {
  // Old code: accepted; to_yaml wrote U+FFFD for each bad byte, so the run folder's config.yaml named
  // another scenario (fuzz_config found it: fuzz/corpus/fuzz_config/regress_name_not_utf8.yaml).
  ConfigError e = expect_error("scenario: ab\xff\n", "scenario");
  CHECK(e.reason() == "must be UTF-8 text (byte 3 is not)");
  expect_error("scenario: a\xe9" "b\n", "scenario");          // Latin-1 é: a lone lead byte
  expect_error("scenario: a\xc0\xaf\n", "scenario");       // overlong '/'
  expect_error("scenario: a\xed\xa0\x80\n", "scenario");   // a surrogate
  expect_error("scenario: a\xe2\x82\n", "scenario");       // cut short
  // UTF-8 names load, and survive to_yaml.
  const io::RunConfig rc = io::load_run_config_from_string("scenario: \"é ∑ \U0001F30A\"\n", "ok.yaml");
  CHECK(rc.scenario.name == "é ∑ \U0001F30A");
  CHECK(io::load_run_config_from_string(io::to_yaml(rc), "again.yaml").scenario.name == rc.scenario.name);
}

TEST_CASE("text with control characters is refused, since config.yaml could not carry it (fuzz)", "[config]") {
  // Old code: "scenario: a:b\r" at the end of a file loaded with the carriage return in the name;
  // to_yaml wrote it bare and the next load read "a:b" (fuzz/corpus/fuzz_config/regress_name_cr.yaml).
  ConfigError e = expect_error("scenario: a:b\r", "scenario");
  CHECK(e.reason() == "must hold no control characters (byte 4 is U+000D)");
  e = expect_error("scenario: \"a\\tb\"\n", "scenario");
  CHECK(e.reason() == "must hold no control characters (byte 2 is U+0009)");
  e = expect_error("scenario: \"ab\\x85\"\n", "scenario");  // NEL, a C1 control
  CHECK(e.reason() == "must hold no control characters (byte 3 is U+0085)");
  expect_error("scenario: \"a\\x7f\"\n", "scenario");
  expect_error("scenario: \"a\\0\"\n", "scenario");
  // Their neighbours are text: U+00A0 (no-break space) and U+2028 (line separator) survive to_yaml.
  const io::RunConfig rc = io::load_run_config_from_string("scenario: \"a\\u00a0b\\u2028c\"\n", "ok.yaml");
  CHECK(rc.scenario.name == "a\u00a0b\u2028c");
  CHECK(io::load_run_config_from_string(io::to_yaml(rc), "again.yaml").scenario.name == rc.scenario.name);
}

TEST_CASE("stack.control_qos: sensor_data by default, reliable on request, other names refused (issue 13)", "[config]") {
  CHECK(io::StackParams{}.control_qos == io::ControlQos::kSensorData);
  CHECK(io::load_run_config("fault1").stack.control_qos == io::ControlQos::kSensorData);
  const io::RunConfig rel = io::load_run_config_from_string("stack:\n  control_qos: reliable\n", "q.yaml");
  CHECK(rel.stack.control_qos == io::ControlQos::kReliable);
  // The resolved config.yaml carries it, so a run folder re-runs with the same QoS.
  CHECK(io::to_yaml(rel).find("\n  control_qos: reliable\n") != std::string::npos);
  CHECK(io::to_yaml(io::load_run_config("fault1")).find("\n  control_qos: sensor_data\n") != std::string::npos);
  CHECK_FALSE(io::equal(rel, io::load_run_config_from_string("stack:\n  control_qos: sensor_data\n", "q.yaml")));
  const ConfigError e = expect_error("stack:\n  control_qos: best_effort\n", "stack.control_qos");
  CHECK(e.reason().find("best_effort") != std::string::npos);
  CHECK(e.reason().find("sensor_data or reliable") != std::string::npos);
  expect_error("stack:\n  control_qos: 1\n", "stack.control_qos");
  expect_error("stack:\n  control_qos:\n", "stack.control_qos");
}
