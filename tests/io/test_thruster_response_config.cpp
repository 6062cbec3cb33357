// plant.thruster_response (issue 11, item 5): off by default, the calibration file loaded and
// validated at config load (relative to the config file; errors name both files, the key and the
// reason), the ranges, the round trip through to_yaml, and the run folder's copy of the calibration.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <sys/wait.h>

#include <catch2/catch.hpp>

#include "auv/io/calibration.hpp"
#include "auv/io/config.hpp"

using namespace auv;
using io::ConfigError;
namespace fs = std::filesystem;

namespace {

const std::string kOdin = std::string(AUV_TEST_SCENARIO_DIR) + "/../../bridge/config/odin-thruster.yaml";

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(AUV_TEST_TMP_DIR) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream out(p);
  out << text;
}

std::string response(const std::string& keys) { return "plant:\n  thruster_response:\n" + keys; }

/// Loads `yaml` (as file `file`) expecting a ConfigError at `key` whose message contains `text`.
void expect_error(const std::string& yaml, const std::string& key, const std::string& text,
                  const std::string& file = "bad.yaml") {
  try {
    io::load_run_config_from_string(yaml, file);
  } catch (const ConfigError& e) {
    INFO("message: " << e.what());
    CHECK(e.file() == file);
    CHECK(e.key() == key);
    CHECK(std::string(e.what()).find(text) != std::string::npos);
    return;
  }
  FAIL("no ConfigError for:\n" << yaml);
}

}  // namespace

TEST_CASE("thruster response: off by default, the shipped scenarios unchanged", "[config][thruster_response]") {
  for (const char* name : {"healthy", "fault1", "fault2"}) {
    const io::RunConfig rc = io::load_run_config(name);
    const ThrusterResponseParams& r = rc.scenario.plant.thruster_response;
    CHECK_FALSE(r.enabled);
    CHECK_FALSE(r.calibration);
    CHECK(r.lag_s == 0.0);
    CHECK(r.dead_band_n == 0.0);
    CHECK(r.slew_n_per_s == 0.0);
  }
}

TEST_CASE("thruster response: fault1-lag loads ODIN's calibration relative to the scenario file",
          "[config][thruster_response]") {
  const io::RunConfig rc = io::load_run_config("fault1-lag");
  const ThrusterResponseParams& r = rc.scenario.plant.thruster_response;
  CHECK(rc.scenario.name == "fault1-lag");
  CHECK(rc.scenario.faults.size() == 2);
  CHECK(r.enabled);
  CHECK(r.lag_s == 0.15);
  CHECK(r.dead_band_n == 5.0);
  REQUIRE(r.calibration);
  CHECK(fs::path(r.calibration->source).is_absolute());
  CHECK(fs::equivalent(r.calibration->source, kOdin));
  // The very table the bridge's loader reads from that file.
  const Calibration direct = io::load_calibration(kOdin);
  for (std::size_t i = 0; i < kThrusters; ++i) {
    const ThrusterCalibration &a = r.calibration->thrusters[i], &b = direct.thrusters[i];
    REQUIRE(a.forward.size == b.forward.size);
    REQUIRE(a.reverse.size == b.reverse.size);
    for (std::size_t k = 0; k < a.forward.size; ++k) CHECK(a.forward.points[k].thrust_n == b.forward.points[k].thrust_n);
    for (std::size_t k = 0; k < a.reverse.size; ++k) CHECK(a.reverse.points[k].pwm_us == b.reverse.points[k].pwm_us);
  }
  const ThrustLimits lim = thrust_limits(r.calibration->thrusters[0]);
  CHECK(lim.forward_n == 150.0);  // scaled to ODIN's saturation …
  CHECK(lim.reverse_n == -117.16);  // … keeping the T200's asymmetry
}

TEST_CASE("thruster response: a lag or dead band the controller is not told of is noted when something uses it",
          "[config][thruster_response]") {
  io::RunConfig rc = io::load_run_config("fault1-lag");  // 0.15 s and 5 N emulated, nothing told
  CHECK(io::thruster_knowledge_notes(rc.scenario).empty());  // no estimator, no lag compensation: nothing uses them
  rc.scenario.fdi.enabled = true;
  std::vector<std::string> notes = io::thruster_knowledge_notes(rc.scenario);
  REQUIRE(notes.size() == 2);
  CHECK(notes[0] ==
        "plant.thruster_response.lag_s is 0.15 s but thrusters.lag_s, what the controller is told, is 0 s: the wrong "
        "value reaches the motion estimator (fdi.enabled) (set thrusters.lag_s to the thrusters' calibrated one)");
  CHECK(notes[1].find("plant.thruster_response.dead_band_n is 5 N but thrusters.dead_band_n") == 0);
  rc.scenario.thrusters.lag_s = 0.15;
  rc.scenario.controller.lag_compensation.enabled = true;
  notes = io::thruster_knowledge_notes(rc.scenario);
  REQUIRE(notes.size() == 1);  // the lag told: only the dead band is left
  CHECK(notes[0].find("thrusters.dead_band_n, what the controller is told, is 0 N") != std::string::npos);
  rc.scenario.thrusters.dead_band_n = 4.0;  // told, but not what the thrusters have
  notes = io::thruster_knowledge_notes(rc.scenario);
  REQUIRE(notes.size() == 1);
  CHECK(notes[0].find("is 4 N: the wrong value reaches the motion estimator") != std::string::npos);
  rc.scenario.thrusters.dead_band_n = 5.0;
  CHECK(io::thruster_knowledge_notes(rc.scenario).empty());
  rc.scenario.fdi.enabled = false;  // the lag compensation alone uses the lag
  rc.scenario.thrusters.lag_s = 0.3;
  notes = io::thruster_knowledge_notes(rc.scenario);
  REQUIRE(notes.size() == 1);
  CHECK(notes[0].find("reaches the lag compensation (controller.lag_compensation)") != std::string::npos);
  // Without emulation the told values may describe real thrusters: nothing to compare them with.
  rc.scenario.plant.thruster_response.enabled = false;
  CHECK(io::thruster_knowledge_notes(rc.scenario).empty());
  // fault1-robust tells its thrusters as they are.
  io::RunConfig robust = io::load_run_config("fault1-robust");
  robust.scenario.fdi.enabled = true;
  CHECK(io::thruster_knowledge_notes(robust.scenario).empty());
}

TEST_CASE("thruster response: a relative calibration path is the config file's, not the working directory's",
          "[config][thruster_response]") {
  const fs::path d = fresh_dir("response_relative");
  fs::create_directories(d / "cal");
  fs::copy_file(kOdin, d / "cal" / "mine.yaml");
  write(d / "run.yaml", response("    enabled: true\n    calibration: cal/mine.yaml\n"));
  const io::RunConfig rc = io::load_run_config((d / "run.yaml").string());
  REQUIRE(rc.scenario.plant.thruster_response.calibration);
  CHECK(fs::equivalent(rc.scenario.plant.thruster_response.calibration->source, d / "cal" / "mine.yaml"));
  // Written and loaded again from elsewhere: the same configuration (the path is absolute now).
  const fs::path other = fresh_dir("response_relative_other");
  write(other / "again.yaml", io::to_yaml(rc));
  const io::RunConfig again = io::load_run_config((other / "again.yaml").string());
  CHECK(io::first_difference(rc, again) == "");
  // A config that says none has no table, and writes none.
  const io::RunConfig none = io::load_run_config_from_string(response("    calibration: none\n"), "n.yaml");
  CHECK_FALSE(none.scenario.plant.thruster_response.calibration);
  CHECK(io::to_yaml(none).find("calibration: none") != std::string::npos);
  CHECK_FALSE(io::equal(rc, none));
}

TEST_CASE("thruster response: bad values and files are refused with file, key and reason",
          "[config][thruster_response]") {
  const std::string k = "plant.thruster_response.";
  expect_error(response("    lag_s: -0.1\n"), k + "lag_s", "must be within [0, 10] s");
  expect_error(response("    lag_s: 11\n"), k + "lag_s", "got 11");
  expect_error(response("    lag_s: .nan\n"), k + "lag_s", "finite");
  expect_error(response("    dead_band_n: -1\n"), k + "dead_band_n", ">= 0 N");
  expect_error(response("    dead_band_n: 150\n"), k + "dead_band_n", "below thrusters.umax_n = 150 N");
  expect_error(response("    slew_n_per_s: -5\n"), k + "slew_n_per_s", ">= 0 N/s");
  expect_error(response("    enabled: maybe\n"), k + "enabled", "expected true or false");
  expect_error(response("    lag: 0.1\n"), k + "lag", "unknown key");
  expect_error(response("    calibration: [a, b]\n"), k + "calibration", "expected a calibration file's path or none");
  expect_error(response("    calibration: ''\n"), k + "calibration", "expected a calibration file's path or none");

  const fs::path d = fresh_dir("response_bad");
  const std::string cfg = (d / "bad.yaml").string();
  // A file that is not there: the config's key, and the path that was looked for.
  expect_error(response("    calibration: nowhere.yaml\n"), k + "calibration",
               "calibration " + (d / "nowhere.yaml").string() + ": (file): cannot open file", cfg);
  // A file that does not validate: both files and both keys.
  write(d / "broken.yaml", "thruster:\n  min_us: 1600\n  forward: [[1, 1600]]\n  reverse: [[-1, 1400]]\n");
  expect_error(response("    calibration: broken.yaml\n"), k + "calibration",
               (d / "broken.yaml").string() + ": thruster.min_us: must be below neutral_us", cfg);
  expect_error(response("    calibration: /dev/zero\n"), k + "calibration", "/dev/zero: not a regular file", cfg);
  expect_error(response("    calibration: .\n"), k + "calibration", "is a directory", cfg);
  write(d / "typo.yaml", "thruster:\n  forwards: [[1, 1600]]\n");
  expect_error(response("    calibration: typo.yaml\n"), k + "calibration", "thruster.forwards: unknown key", cfg);
}

TEST_CASE("thruster response: a bad calibration stops auv-sim check with status 2", "[config][thruster_response]") {
  const fs::path d = fresh_dir("response_cli");
  write(d / "bad.yaml", response("    enabled: true\n    calibration: missing.yaml\n"));
  const std::string cmd = std::string(AUV_SIM_EXE) + " check --scenario " + (d / "bad.yaml").string() + " 2> " +
                          (d / "err.txt").string() + " > /dev/null";
  const int status = std::system(cmd.c_str());
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 2);
  std::ifstream in(d / "err.txt");
  const std::string err((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(err.find("plant.thruster_response.calibration") != std::string::npos);
  CHECK(err.find("missing.yaml") != std::string::npos);
}

TEST_CASE("thruster response: the run folder records the calibration beside config.yaml", "[config][thruster_response]") {
  const io::RunConfig rc = io::load_run_config("fault1-lag");
  const fs::path a = fresh_dir("response_folder_a");
  io::write_run_config(a.string(), rc);
  REQUIRE(fs::exists(a / "config.yaml"));
  REQUIRE(fs::exists(a / io::kRunCalibrationFile));
  // Moved elsewhere, the folder still re-runs with the same table.
  const fs::path b = fs::path(AUV_TEST_TMP_DIR) / "response_folder_b";
  fs::remove_all(b);
  fs::rename(a, b);
  const io::RunConfig back = io::load_run_config((b / "config.yaml").string());
  REQUIRE(back.scenario.plant.thruster_response.calibration);
  CHECK(fs::equivalent(back.scenario.plant.thruster_response.calibration->source, b / io::kRunCalibrationFile));
  CHECK(back.scenario.plant.thruster_response.calibration->thrusters[3].reverse.points[8].thrust_n == -117.16);
  CHECK(back.scenario.plant.thruster_response.lag_s == rc.scenario.plant.thruster_response.lag_s);
  // Written again over itself (a folder re-run in place keeps its copy).
  REQUIRE_NOTHROW(io::write_run_config(b.string(), back));
  CHECK(fs::file_size(b / io::kRunCalibrationFile) == fs::file_size(kOdin));
  // Without a calibration nothing is copied.
  const fs::path c = fresh_dir("response_folder_c");
  io::write_run_config(c.string(), io::load_run_config("fault1"));
  CHECK(fs::exists(c / "config.yaml"));
  CHECK_FALSE(fs::exists(c / io::kRunCalibrationFile));
}
