// YAML configuration (auv_io): shipped scenarios, to_yaml round trip, and every rejection naming
// the file, the key and a reason.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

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

void check_same(const ScenarioConfig& a, const ScenarioConfig& b) {
  CHECK(a.name == b.name);
  CHECK(a.duration_s == b.duration_s);
  CHECK(a.controller_rate_hz == b.controller_rate_hz);
  CHECK(a.plant_rate_hz == b.plant_rate_hz);
  CHECK(a.vehicle.mass_kg == b.vehicle.mass_kg);
  CHECK(a.vehicle.radius_m == b.vehicle.radius_m);
  CHECK(a.vehicle.cg_below_centre_m == b.vehicle.cg_below_centre_m);
  CHECK(a.vehicle.ang_damping == b.vehicle.ang_damping);
  CHECK(a.thrusters.umax_n == b.thrusters.umax_n);
  CHECK(a.thrusters.vertical_radius_m == b.thrusters.vertical_radius_m);
  CHECK(a.plant.scaling.mass == b.plant.scaling.mass);
  CHECK(a.plant.scaling.damping == b.plant.scaling.damping);
  CHECK((a.plant.disturbance.amplitude - b.plant.disturbance.amplitude).norm() == 0.0);
  CHECK((a.plant.disturbance.phase - b.plant.disturbance.phase).norm() == 0.0);
  CHECK((a.plant.initial.eta - b.plant.initial.eta).norm() == 0.0);
  CHECK(a.controller.mode == b.controller.mode);
  CHECK(a.allocation == b.allocation);
  CHECK((a.controller.k1 - b.controller.k1).norm() == 0.0);
  CHECK((a.controller.k2 - b.controller.k2).norm() == 0.0);
  CHECK((a.controller.k3 - b.controller.k3).norm() == 0.0);
  CHECK((a.controller.ks - b.controller.ks).norm() == 0.0);
  CHECK(a.controller.alpha == b.controller.alpha);
  CHECK(a.controller.seed == b.controller.seed);
  CHECK(a.controller.boundary_layer == b.controller.boundary_layer);
  CHECK(a.controller.leakage == b.controller.leakage);
  CHECK(a.reference.kind == b.reference.kind);
  CHECK(a.reference.helix.pitch_rad == b.reference.helix.pitch_rad);
  CHECK(a.reference.helix.omega_radps == b.reference.helix.omega_radps);
  CHECK(a.metrics.epsilon == b.metrics.epsilon);
  CHECK(a.metrics.yaw_rate_band == b.metrics.yaw_rate_band);
  REQUIRE(a.faults.size() == b.faults.size());
  for (int i = 0; i < a.faults.size(); ++i) {
    const FaultEvent& x = a.faults.event(i);
    const FaultEvent& y = b.faults.event(i);
    CHECK(x.thruster == y.thruster);
    CHECK(x.kind == y.kind);
    CHECK(x.value == y.value);
    CHECK(x.start_s == y.start_s);
    CHECK(x.ramp_s == y.ramp_s);
    CHECK(x.duration_s == y.duration_s);
    CHECK(x.period_s == y.period_s);
    CHECK(x.announced == y.announced);
  }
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
    check_same(a.scenario, b.scenario);
    CHECK(a.stack.vehicle_id == b.stack.vehicle_id);
    CHECK(a.stack.command_timeout_s == b.stack.command_timeout_s);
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
  check_same(c.scenario, d.scenario);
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
  SECTION("effectiveness 1.5") {
    const ConfigError e =
        expect_error("faults:\n  - {thruster: 1, kind: effectiveness, value: 1.5, start_s: 20}\n", "faults[0].value");
    CHECK(e.reason().find("effectiveness") != std::string::npos);
  }
  SECTION("thruster 9") {
    expect_error("faults:\n  - {thruster: 1, kind: dead, start_s: 5}\n  - {thruster: 9, kind: dead, start_s: 20}\n",
                 "faults[1].thruster");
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
    expect_error("controller:\n  mode: pid\n", "controller.mode");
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
