// The run folder (auv_io) and the offline runner (auv_sim_lib): CSV round trip, metrics.json keys,
// run_offline, and the open-loop replay against PlantSimulator.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include "auv/core/plant.hpp"
#include "auv/io/config.hpp"
#include "auv/io/run_folder.hpp"
#include "offline_run.hpp"

using namespace auv;
namespace fs = std::filesystem;

namespace {

fs::path tmp_dir(const std::string& name) {
  const fs::path d = fs::path(AUV_TEST_TMP_DIR) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> v;
  std::string l;
  while (std::getline(in, l)) v.push_back(l);
  return v;
}

std::vector<double> split_numbers(const std::string& line) {
  std::vector<double> v;
  const char* p = line.c_str();
  while (*p) {
    char* end = nullptr;
    v.push_back(std::strtod(p, &end));
    p = end;
    if (*p == ',') ++p;
  }
  return v;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

template <typename V>
bool same_bits(const V& a, const V& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

}  // namespace

TEST_CASE("TimeseriesWriter -> read_timeseries round-trips bit-exactly", "[io]") {
  const fs::path d = tmp_dir("csv");
  const std::string path = (d / "timeseries.csv").string();
  std::mt19937_64 g(123);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> ex(-300, 300);
  auto awkward = [&] { return u(g) * std::pow(10.0, ex(g)); };
  std::vector<io::TimeseriesRow> rows;
  for (int k = 0; k < 3000; ++k) {  // more than one 64 KiB buffer
    io::TimeseriesRow r;
    r.t = k * 0.01;
    for (Vec6* v : {&r.eta, &r.eta_d, &r.eta_err, &r.nu, &r.nu_err})
      for (int i = 0; i < 6; ++i) (*v)(i) = k % 3 == 0 ? awkward() : u(g);
    for (Vec8* v : {&r.cmd, &r.applied, &r.effectiveness})
      for (int i = 0; i < 8; ++i) (*v)(i) = u(g) * 150.0;
    r.beta_hat = u(g);
    rows.push_back(r);
  }
  // Edge values.
  rows[1].eta(0) = 1.0 / 3.0;
  rows[1].eta(1) = std::numeric_limits<double>::denorm_min();
  rows[1].eta(2) = std::numeric_limits<double>::max();
  rows[1].eta(3) = -std::numeric_limits<double>::min();
  rows[1].eta(4) = -0.0;
  rows[1].eta(5) = 0.1 + 0.2;
  {
    io::TimeseriesWriter w(path);
    for (const auto& r : rows) w.write(r);
    w.close();
  }
  const auto lines = lines_of(path);
  REQUIRE(lines.size() == rows.size() + 1);
  CHECK(lines[0] == io::timeseries_header());
  CHECK(lines[0].rfind("t,x,y,z,phi,theta,psi,", 0) == 0);
  const auto back = io::read_timeseries(path);
  REQUIRE(back.size() == rows.size());
  std::size_t bad = 0;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const auto& a = rows[k];
    const auto& b = back[k];
    if (!(same_bits(a.t, b.t) && same_bits(a.eta, b.eta) && same_bits(a.eta_d, b.eta_d) &&
          same_bits(a.eta_err, b.eta_err) && same_bits(a.nu, b.nu) && same_bits(a.nu_err, b.nu_err) &&
          same_bits(a.cmd, b.cmd) && same_bits(a.applied, b.applied) && same_bits(a.effectiveness, b.effectiveness) &&
          same_bits(a.beta_hat, b.beta_hat)))
      ++bad;
  }
  CHECK(bad == 0);
  CHECK(std::signbit(back[1].eta(4)));

  // Damaged files are refused with the line.
  {
    std::ofstream(d / "broken.csv") << io::timeseries_header() << "\n1,2,3\n";
  }
  try {
    io::read_timeseries((d / "broken.csv").string());
    FAIL("no error for a short row");
  } catch (const std::runtime_error& e) {
    CHECK(std::string(e.what()).find(":2:") != std::string::npos);
  }
  {
    std::ofstream(d / "noheader.csv") << "a,b\n";
  }
  CHECK_THROWS_AS(io::read_timeseries((d / "noheader.csv").string()), std::runtime_error);
  CHECK_THROWS_AS(io::TimeseriesWriter((d / "no" / "such" / "dir.csv").string()), std::runtime_error);
}

TEST_CASE("append_csv_number writes the shortest round-trip form", "[io]") {
  std::string b;
  io::append_csv_number(b, 0.1, false);
  io::append_csv_number(b, 150.0);
  io::append_csv_number(b, -2.5e-300);
  CHECK(b == "0.1,150,-2.5e-300");
}

TEST_CASE("to_json holds every required key, with nulls for empty optionals", "[io]") {
  const char* required[] = {"scenario", "controller", "settle_time_s", "hold_until_s", "recovery_time_s",
                            "max_abs_eta_error_after_recovery", "max_abs_nu_error_after_recovery",
                            "rms_position_error_m", "rms_attitude_error_rad", "saturation_fraction",
                            "chatter_sign_changes_per_s", "beta_hat_end"};
  io::RunSummary s;
  s.scenario = "fault\"1";
  s.controller = "apism";
  s.allocation = "pseudo_inverse";
  s.duration_s = 150;
  s.metrics.rms_position_error_m = 0.25;
  s.metrics.beta_hat_end = 0.125;
  const std::string j = io::to_json(s);
  for (const char* k : required) {
    INFO("key " << k);
    CHECK(j.find(std::string("\"") + k + "\":") != std::string::npos);
  }
  CHECK(j.find("\"settle_time_s\": null") != std::string::npos);
  CHECK(j.find("\"hold_until_s\": null") != std::string::npos);
  CHECK(j.find("\"recovery_time_s\": null") != std::string::npos);
  CHECK(j.find("\"max_abs_eta_error_after_recovery\": null") != std::string::npos);
  CHECK(j.find("\"max_abs_nu_error_after_recovery\": null") != std::string::npos);
  CHECK(j.find("\"rms_position_error_m\": 0.25") != std::string::npos);
  CHECK(j.find("\"beta_hat_end\": 0.125") != std::string::npos);
  CHECK(j.find("\"scenario\": \"fault\\\"1\"") != std::string::npos);  // escaped
  CHECK(j.front() == '{');
  CHECK(j.find_last_of('}') != std::string::npos);

  s.metrics.settle_time_s = 10.5;
  s.metrics.recovery_time_s = 0.0;
  s.metrics.max_abs_eta_error_after_recovery = std::array<double, 6>{1, 2, 3, 4, 5, 6};
  s.metrics.saturation_fraction = std::numeric_limits<double>::quiet_NaN();  // not valid JSON: null
  const std::string k = io::to_json(s);
  CHECK(k.find("\"settle_time_s\": 10.5") != std::string::npos);
  CHECK(k.find("\"recovery_time_s\": 0") != std::string::npos);
  CHECK(k.find("\"max_abs_eta_error_after_recovery\": [1, 2, 3, 4, 5, 6]") != std::string::npos);
  CHECK(k.find("\"saturation_fraction\": null") != std::string::npos);
  CHECK(k.find("nan") == std::string::npos);
}

TEST_CASE("summarize_run computes the metrics of recorded rows", "[io][metrics]") {
  io::RunConfig rc = io::load_run_config("fault1");
  std::vector<io::TimeseriesRow> rows;
  for (int k = 0; k <= 400; ++k) {
    io::TimeseriesRow r;
    r.t = k * 0.1;
    r.eta_err(0) = (r.t >= 20.0 && r.t < 25.0) ? 0.05 : 0.001;
    r.cmd.setConstant(10.0);
    r.beta_hat = 0.5;
    rows.push_back(r);
  }
  const io::RunSummary s = io::summarize_run(rows, rc.scenario);
  CHECK(s.scenario == "fault1");
  CHECK(s.controller == "apism");
  REQUIRE(s.fault_onset_s);
  CHECK(*s.fault_onset_s == 20.0);
  CHECK(s.duration_s == Approx(40.0));
  REQUIRE(s.metrics.settle_time_s);
  CHECK(*s.metrics.settle_time_s == 0.0);
  REQUIRE(s.metrics.hold_until_s);
  CHECK(*s.metrics.hold_until_s == Approx(19.9));
  REQUIRE(s.metrics.recovery_time_s);
  CHECK(*s.metrics.recovery_time_s == Approx(5.0));
  CHECK(s.metrics.beta_hat_end == 0.5);
  CHECK_FALSE(s.limit_pseudo_inverse_s);  // no limit within 40 s
}

TEST_CASE("run_offline writes config.yaml, timeseries.csv and metrics.json", "[io]") {
  const fs::path d = tmp_dir("run") / "out";  // created by run_offline
  io::RunConfig rc = io::load_run_config("fault1");
  rc.scenario.duration_s = 5.0;
  const io::RunSummary s = sim::run_offline(rc, d.string(), false);
  REQUIRE(fs::exists(d / "config.yaml"));
  REQUIRE(fs::exists(d / "timeseries.csv"));
  REQUIRE(fs::exists(d / "metrics.json"));
  const io::RunConfig back = io::load_run_config((d / "config.yaml").string());
  CHECK(back.scenario.name == "fault1");
  CHECK(back.scenario.duration_s == 5.0);
  const auto rows = io::read_timeseries((d / "timeseries.csv").string());
  CHECK(rows.size() == 501);
  CHECK(rows.front().t == 0.0);
  CHECK(rows.back().t == Approx(5.0));
  CHECK(slurp(d / "metrics.json") == io::to_json(s));
  // The summary equals one recomputed from the CSV (the CSV holds the same doubles).
  CHECK(io::to_json(io::summarize_run(rows, rc.scenario)) == io::to_json(s));
}

TEST_CASE("replay_open_loop: header, one row per plant step, matches PlantSimulator", "[io]") {
  const fs::path d = tmp_dir("replay");
  const io::RunConfig rc = io::load_run_config("healthy");
  SECTION("a 0.5 s table gives 501 rows from t = 0") {
    {
      std::ofstream f(d / "thrust.csv");
      f << "t,u1,u2,u3,u4,u5,u6,u7,u8\n0,10,0,0,0,20,20,20,20\n0.25,0,0,0,0,-5,-5,-5,-5\n0.5,0,0,0,0,0,0,0,0\n";
    }
    const long n = sim::replay_open_loop(rc, (d / "thrust.csv").string(), (d / "out.csv").string());
    CHECK(n == 501);
    const auto lines = lines_of(d / "out.csv");
    REQUIRE(lines.size() == 502);
    CHECK(lines[0] == "t,x,y,z,phi,theta,psi,u,v,w,p,q,r");
    CHECK(split_numbers(lines[1])[0] == 0.0);
    CHECK(split_numbers(lines[501])[0] == Approx(0.5));
    CHECK(split_numbers(lines[250])[0] == Approx(0.249));
    for (std::size_t i = 1; i < lines.size(); ++i) REQUIRE(split_numbers(lines[i]).size() == 13);
    // The same command table through PlantSimulator directly.
    PlantSimulator plant(true_plant_model(rc.scenario), rc.scenario.plant.initial, FaultSchedule{});
    Vec8 a, b;
    a << 10, 0, 0, 0, 20, 20, 20, 20;
    b << 0, 0, 0, 0, -5, -5, -5, -5;
    for (int k = 0; k < 500; ++k) {
      plant.set_command(k < 250 ? a : b);
      plant.step(1e-3);
    }
    const auto last = split_numbers(lines[501]);
    const VehicleState x = plant.state();
    for (int i = 0; i < 6; ++i) {
      CHECK(last[static_cast<std::size_t>(1 + i)] == x.eta(i));
      CHECK(last[static_cast<std::size_t>(7 + i)] == x.nu(i));
    }
  }
  SECTION("zero thrust from the initial state matches PlantSimulator bit for bit") {
    {
      std::ofstream f(d / "zero.csv");
      f << "t,u1,u2,u3,u4,u5,u6,u7,u8\n0,0,0,0,0,0,0,0,0\n2,0,0,0,0,0,0,0,0\n";
    }
    REQUIRE(sim::replay_open_loop(rc, (d / "zero.csv").string(), (d / "zero_out.csv").string()) == 2001);
    const auto lines = lines_of(d / "zero_out.csv");
    REQUIRE(lines.size() == 2002);
    PlantSimulator plant(true_plant_model(rc.scenario), rc.scenario.plant.initial, FaultSchedule{});
    std::size_t mismatches = 0;
    for (std::size_t k = 0; k <= 2000; ++k) {
      const auto v = split_numbers(lines[k + 1]);
      const VehicleState x = plant.state();
      for (int i = 0; i < 6; ++i)
        if (v[static_cast<std::size_t>(1 + i)] != x.eta(i) || v[static_cast<std::size_t>(7 + i)] != x.nu(i))
          ++mismatches;
      if (k < 2000) plant.step(1e-3);
    }
    CHECK(mismatches == 0);
    // The initial row is the configured initial state (spec §4).
    const auto first = split_numbers(lines[1]);
    CHECK(first[1] == 0.5);
    CHECK(first[2] == -1.0);
    CHECK(first[6] == 0.2);
  }
  SECTION("bad tables are refused naming the file and line") {
    {
      std::ofstream(d / "bad.csv") << "t,u1,u2,u3,u4,u5,u6,u7,u8\n0,1,2\n";
    }
    try {
      sim::replay_open_loop(rc, (d / "bad.csv").string(), (d / "bad_out.csv").string());
      FAIL("no error");
    } catch (const std::runtime_error& e) {
      CHECK(std::string(e.what()).find("bad.csv:2") != std::string::npos);
    }
    {
      std::ofstream(d / "hdr.csv") << "time,u1\n0,1\n";
    }
    CHECK_THROWS_AS(sim::replay_open_loop(rc, (d / "hdr.csv").string(), (d / "o.csv").string()), std::runtime_error);
  }
}

namespace {

/// The message replay_open_loop refuses `table` with (empty: accepted).
std::string replay_refusal(const std::string& table, double max_duration_s = sim::kReplayDefaultMaxDurationS) {
  const fs::path d = tmp_dir("replay_refusal");
  std::ofstream(d / "in.csv") << table;
  try {
    sim::replay_open_loop(io::load_run_config("healthy"), (d / "in.csv").string(), (d / "out.csv").string(),
                          max_duration_s);
  } catch (const sim::ReplayInputError& e) {
    CHECK_FALSE(fs::exists(d / "out.csv"));  // nothing is written for refused input
    return e.what();
  }
  return {};
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("replay refuses each bad table with the line and the reason", "[io]") {
  const std::string hdr = "t,u1,u2,u3,u4,u5,u6,u7,u8\n";
  // Old code: "got 10" for 12 columns.
  std::string e = replay_refusal(hdr + "0,0,0,0,0,0,0,0,0\n0.1,1,2,3,4,5,6,7,8,9,10,11\n");
  CHECK(contains(e, "in.csv:3: expected 9 columns (as the header), got 12"));
  // Old code: accepted.
  e = replay_refusal(hdr + "0,0,0,0,0,0,0,0,0,\n");
  CHECK(contains(e, "in.csv:2: column 10 is empty"));
  e = replay_refusal(hdr + "0,0,,0,0,0,0,0,0\n");
  CHECK(contains(e, "in.csv:2: column 3 is empty"));
  e = replay_refusal(hdr + "-0.5,0,0,0,0,0,0,0,0\n1,0,0,0,0,0,0,0,0\n");
  CHECK(contains(e, "in.csv:2: the first time must be >= 0 s, got -0.5"));
  // Old code: 1e9 s wrote a 1e12-row file; 1e300 logged a negative step count and exited 0.
  e = replay_refusal(hdr + "0,0,0,0,0,0,0,0,0\n1e9,0,0,0,0,0,0,0,0\n");
  CHECK(contains(e, "in.csv:3: time 1000000000 s is beyond the replay limit of 3600 s"));
  e = replay_refusal(hdr + "0,0,0,0,0,0,0,0,0\n1e300,0,0,0,0,0,0,0,0\n");
  CHECK(contains(e, "in.csv:3: time 1e+300 s is beyond the replay limit"));
  e = replay_refusal(hdr + "0,0,0,0,0,0,0,0,0\n2,0,0,0,0,0,0,0,0\n", 1.0);
  CHECK(contains(e, "in.csv:3: time 2 s is beyond the replay limit of 1 s"));
  e = replay_refusal(hdr + "0,0,0,0,0,0,0,0,0x\n");
  CHECK(contains(e, "in.csv:2: column 9 (u8): not a number: '0x'"));
  e = replay_refusal(hdr + "0,0,0,0,0,0,0,0,nan\n");
  CHECK(contains(e, "in.csv:2: column 9 (u8): non-finite value"));
  e = replay_refusal("t,v1,v2\n0,0,0\n");
  CHECK(contains(e, "in.csv:1: the header must name t and u1..u8"));
  CHECK(replay_refusal(hdr + "0,0,0,0,0,0,0,0,0\n0.01,0,0,0,0,0,0,0,0\n").empty());
}

TEST_CASE("replay takes a run folder's timeseries.csv, its t and cmd1..cmd8 by header name", "[io]") {
  const fs::path d = tmp_dir("replay_run") / "run";
  io::RunConfig rc = io::load_run_config("fault1");
  rc.scenario.duration_s = 0.5;
  sim::run_offline(rc, d.string(), false);
  const fs::path out = d.parent_path() / "states.csv";
  REQUIRE(sim::replay_open_loop(io::load_run_config("healthy"), (d / "timeseries.csv").string(), out.string()) == 501);
  // The same commands as a plain thrust table give the same file.
  const auto rows = io::read_timeseries((d / "timeseries.csv").string());
  {
    std::ofstream f(d.parent_path() / "table.csv");
    f << "t,u1,u2,u3,u4,u5,u6,u7,u8\n";
    for (const auto& r : rows) {
      std::string line;
      io::append_csv_number(line, r.t, false);
      for (int i = 0; i < 8; ++i) io::append_csv_number(line, r.cmd(i));
      f << line << '\n';
    }
  }
  const fs::path out2 = d.parent_path() / "states2.csv";
  sim::replay_open_loop(io::load_run_config("healthy"), (d.parent_path() / "table.csv").string(), out2.string());
  CHECK(slurp(out) == slurp(out2));
}

TEST_CASE("a run that blows up writes valid: false, the failure and null metrics", "[io]") {
  const fs::path d = tmp_dir("blowup") / "out";
  io::RunConfig rc = io::load_run_config("healthy");
  rc.scenario.plant.disturbance.amplitude(0) = 1e12;  // old code: "settled 0.01 s, rms 0 m"
  const io::RunSummary s = sim::run_offline(rc, d.string(), false);
  REQUIRE(s.failure);
  CHECK(s.failure->time_s == 0.01);
  CHECK(s.duration_s == 0.01);
  const std::string j = slurp(d / "metrics.json");
  CHECK(j == io::to_json(s));
  CHECK(contains(j, "\"valid\": false,"));
  CHECK(contains(j, "\"failure\": {\"time_s\": 0.01, \"reason\": \"state not finite at t = 0.01 s: eta[0] (x) = "));
  for (const char* key : {"settle_time_s", "hold_until_s", "recovery_time_s", "rms_position_error_m",
                          "rms_attitude_error_rad", "saturation_fraction", "chatter_sign_changes_per_s", "beta_hat_end"})
    CHECK(contains(j, std::string("\"") + key + "\": null"));
  // timeseries.csv ends with the failing row; the monitor's path (summarize_run) says the same.
  const auto rows = io::read_timeseries((d / "timeseries.csv").string());
  REQUIRE(rows.size() == 2);
  CHECK_FALSE(std::isfinite(rows.back().eta(0)));
  CHECK(io::to_json(io::summarize_run(rows, rc.scenario)) == j);
  // A healthy run has none of the new keys (its metrics.json is unchanged).
  rc.scenario.plant.disturbance.amplitude(0) = 5.0;
  rc.scenario.duration_s = 1.0;
  const std::string ok = io::to_json(sim::run_offline(rc, d.string(), false));
  CHECK_FALSE(contains(ok, "valid"));
  CHECK_FALSE(contains(ok, "failure"));
}

TEST_CASE("a fault after the end of the run: null recovery and the reason in metrics.json", "[io]") {
  io::RunConfig rc = io::load_run_config("fault1");  // onset 20 s
  rc.scenario.duration_s = 10.0;
  const io::RunSummary s = sim::run_offline(rc, (tmp_dir("late_fault") / "out").string(), false);
  CHECK_FALSE(s.metrics.recovery_time_s);  // old code: 0
  const std::string j = io::to_json(s);
  CHECK(contains(j, "\"recovery_time_s\": null,\n  \"recovery_note\": \"fault at 20 s is after the end of the run (10 s)\",\n"));
  rc.scenario.duration_s = 25.0;
  CHECK_FALSE(contains(io::to_json(sim::run_offline(rc, (tmp_dir("late_fault") / "out").string(), false)), "recovery_note"));
}

TEST_CASE("auv-sim run's memory does not grow with the run (3000 s in under 40 MB)", "[io][memory]") {
#if defined(__SANITIZE_ADDRESS__)
  SUCCEED("skipped: AddressSanitizer's shadow memory dominates the figure");
#else
  // Old code: rows preallocated for the whole run and copied once more for the metrics, 334 MB.
  const std::string out = (tmp_dir("memory") / "out").string();
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    const int null_fd = open("/dev/null", O_WRONLY);
    dup2(null_fd, 1);
    execl(AUV_SIM_EXE, AUV_SIM_EXE, "run", "--scenario", "fault1", "--duration", "3000", "--out", out.c_str(),
          "--quiet", static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  struct rusage ru {};
  REQUIRE(wait4(pid, &status, 0, &ru) == pid);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
  const double peak_mb = static_cast<double>(ru.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
  INFO("peak RSS of a 3000 s run: " << peak_mb << " MB");
  CHECK(peak_mb < 40.0);
  CHECK(io::read_timeseries(out + "/timeseries.csv").size() == 300001);
#endif
}

TEST_CASE("parse_thrust_table reads replay's table from a stream, naming the given file in errors", "[io]") {
  std::istringstream ok("t,u1,u2,u3,u4,u5,u6,u7,u8\r\n0,1,2,3,4,5,6,7,8\r\n\r\n0.5,-1,0,0,0,0,0,0,0x1p3\n");
  const sim::ThrustTable table = sim::parse_thrust_table(ok, "mem.csv");
  REQUIRE(table.times == std::vector<double>{0.0, 0.5});
  REQUIRE(table.thrust.size() == 2);
  CHECK(table.thrust[0](7) == 8.0);
  CHECK(table.thrust[1](0) == -1.0);
  CHECK(table.thrust[1](7) == 8.0);
  std::istringstream backwards("t,u1,u2,u3,u4,u5,u6,u7,u8\n1,0,0,0,0,0,0,0,0\n0.5,0,0,0,0,0,0,0,0\n");
  try {
    sim::parse_thrust_table(backwards, "mem.csv");
    FAIL("accepted a time going backwards");
  } catch (const sim::ReplayInputError& e) {
    CHECK(std::string(e.what()) == "mem.csv:3: time goes backwards");
  }
  std::istringstream empty("");
  CHECK_THROWS_AS(sim::parse_thrust_table(empty, "mem.csv"), sim::ReplayInputError);
}
