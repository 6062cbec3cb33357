// The recorder: topics/*.csv columns (from the message descriptions), one row's values, the counts,
// the streaming to disk at each flush, the join of the timeseries rows, and the choice of a segment.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "auv/dds/conversion.hpp"
#include "recorder.hpp"
#include "fdi_tracker.hpp"
#include "run_results.hpp"
#include "segment.hpp"

using namespace auv;
using auv::monitor::Recorder;
using auv::monitor::RowJoiner;

namespace {

std::vector<std::string> lines(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::filesystem::path temp_dir(const char* name) {
  auto d = std::filesystem::temp_directory_path() / (std::string("auv_recorder_") + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  return d;
}

dds::StateSample state(double t, std::uint64_t seq) {
  dds::StateSample s;
  s.vehicle_id = 1;
  s.seq = seq;
  s.stamp_ns = 1000 + static_cast<std::int64_t>(seq);
  s.state.t = t;
  s.state.eta << 1, 2, 3, 0.1, 0.2, 0.3;
  s.state.nu << 0.5, 0, 0, 0, 0, -0.25;
  return s;
}

// A sample of vehicle 1 with a counter and a simulated time.
template <class S>
S stamped(std::uint64_t seq, double t) {
  S s;
  s.vehicle_id = 1;
  s.seq = seq;
  s.sim_time = t;
  return s;
}

dds::ControllerStatusSample controller(double t) {
  auto s = stamped<dds::ControllerStatusSample>(4, t);
  s.eta_err << 0.01, 0, 0, 0, 0, 0;
  s.beta_hat = 0.125;
  s.timing.compute_time_ns = 700;
  s.timing.deadline_misses = 2;
  s.timing.loop_overruns = 7;
  return s;
}

dds::ThrusterStatusSample thrusters(double t) {
  auto s = stamped<dds::ThrusterStatusSample>(5, t);
  s.commanded.setConstant(10.0);
  s.thrust = Vec8::Constant(8.3);
  s.applied = Vec8::Constant(8.3);
  s.effectiveness = Vec8::Constant(0.83);
  return s;
}

/// Event `id` of a timeline of `size`: thruster 3's effectiveness to `value` from `start_s`.
dds::FaultSample fault(int id, int size, double value, double start_s) {
  dds::FaultSample f;
  f.vehicle_id = 1;
  f.event_id = id;
  f.timeline_size = size;
  f.event.thruster = 3;
  f.event.value = value;
  f.event.start_s = start_s;
  return f;
}

}  // namespace

TEST_CASE("Recorder writes every topic with the described columns and values", "[monitor][recorder]") {
  Recorder r;
  r.add(state(0.01, 1));
  r.add(state(0.02, 2));
  dds::CommandSample c;
  c.vehicle_id = 1;
  c.seq = 3;
  c.state_seq = 2;
  c.u.setConstant(-1.5);
  c.saturated[7] = true;
  c.status = ControlStatus::kNoFreshState;
  r.add(c);
  r.add(thrusters(0.01));
  r.add(controller(0.01));
  dds::FaultSample f = fault(2, 2, 0.83, 20);
  r.add(f);
  dds::HealthSample h;
  h.vehicle_id = 1;
  h.seq = 9;
  h.alarms = dds::kAlarmTracking;
  h.message = "position error 0.2 m, rising\nfast";
  r.add(h);
  h.effectiveness_estimate = Vec8::Constant(0.5);
  h.motion_effectiveness = Vec8::Constant(0.25);
  h.motion_effectiveness_sigma = Vec8::Constant(0.125);
  r.add(h);

  CHECK(r.summary() == "2 states, 1 commands, 1 thruster status, 1 controller status, 1 fault events, 2 health");

  const auto dir = temp_dir("topics");
  r.stream_topics(dir.string());

  const auto st = lines(dir / "vehicle_state.csv");
  REQUIRE(st.size() == 3);  // header + 2 samples
  CHECK(st[0] == "vehicle_id,seq,stamp_ns,t,x,y,z,phi,theta,psi,u,v,w,p,q,r,source_id");
  CHECK(st[1] == "1,1,1001,0.01,1,2,3,0.1,0.2,0.3,0.5,0,0,0,0,-0.25,0");

  const auto cmd = lines(dir / "thruster_command.csv");
  REQUIRE(cmd.size() == 2);
  CHECK(cmd[0] ==
        "vehicle_id,seq,state_seq,u1,u2,u3,u4,u5,u6,u7,u8,saturated1,saturated2,saturated3,saturated4,saturated5,"
        "saturated6,saturated7,saturated8,mode,status,stamp_ns");
  CHECK(cmd[1] == "1,3,2,-1.5,-1.5,-1.5,-1.5,-1.5,-1.5,-1.5,-1.5,0,0,0,0,0,0,0,1,apism,no-fresh-state,0");

  const auto ts = lines(dir / "thruster_status.csv");
  REQUIRE(ts.size() == 2);
  CHECK(ts[0].rfind("vehicle_id,seq,t,commanded1,", 0) == 0);
  CHECK(ts[0].find(",e1,e2,") != std::string::npos);
  CHECK(ts[1].rfind("1,5,0.01,10,", 0) == 0);
  CHECK(ts[1].find(",8.3,") != std::string::npos);
  // Measurements the emulator does not make are empty cells, never zeros.
  CHECK(ts[0].find(",rpm1,") != std::string::npos);
  CHECK(ts[0].find(",device_state,") != std::string::npos);
  CHECK(ts[1].find(",running,") != std::string::npos);

  // The new loop_overruns column comes from the description, beside the other timing columns.
  const auto cs = lines(dir / "controller_status.csv");
  REQUIRE(cs.size() == 2);
  CHECK(cs[0].rfind("vehicle_id,seq,t,eta_err1,", 0) == 0);
  const std::string tail = ",compute_time_ns,period_mean_ns,period_max_ns,period_jitter_ns,deadline_misses,"
                           "stale_rejected,nonfinite_rejected,zero_thrust_failsafe,loop_overruns,source_rejected,"
                           "state_clock_offset_s,clock_skew,unreachable_axes,short_axes,given_up_axes";
  CHECK(cs[0].substr(cs[0].size() - tail.size()) == tail);
  REQUIRE(cs[1].size() > 31);
  CHECK(cs[1].substr(cs[1].size() - 31) == ",700,0,0,0,2,0,0,0,7,0,,0,0,0,0");  // no clock estimate: an empty cell

  const auto fc = lines(dir / "fault_command.csv");
  REQUIRE(fc.size() == 2);
  CHECK(fc[0] == "vehicle_id,event_id,thruster,kind,value,start_s,ramp_s,duration_s,period_s,announced,timeline_size");
  CHECK(fc[1] == "1,2,3,effectiveness,0.83,20,0,0,1,1,2");

  const auto hs = lines(dir / "health_status.csv");
  REQUIRE(hs.size() == 3);
  CHECK(hs[0] == "vehicle_id,seq,stamp_ns,controller_alive,plant_alive,faults_alive,deadline_misses,alarms,message,"
                 "e_hat1,e_hat2,e_hat3,e_hat4,e_hat5,e_hat6,e_hat7,e_hat8,"
                 "e_motion1,e_motion2,e_motion3,e_motion4,e_motion5,e_motion6,e_motion7,e_motion8,"
                 "e_motion_sigma1,e_motion_sigma2,e_motion_sigma3,e_motion_sigma4,e_motion_sigma5,e_motion_sigma6,"
                 "e_motion_sigma7,e_motion_sigma8");
  // Commas and newlines in the message stay inside one cell; no Ê yet is empty, never a made-up 1.
  CHECK(hs[1] == "1,9,0,0,0,0,0,16,position error 0.2 m; rising;fast,,,,,,,,,,,,,,,,,,,,,,,,");
  CHECK(hs[2] == "1,9,0,0,0,0,0,16,position error 0.2 m; rising;fast,0.5,0.5,0.5,0.5,0.5,0.5,0.5,0.5,"
                 "0.25,0.25,0.25,0.25,0.25,0.25,0.25,0.25,0.125,0.125,0.125,0.125,0.125,0.125,0.125,0.125");
  std::filesystem::remove_all(dir);

  const FaultSchedule sched = r.fault_schedule();
  CHECK(sched.size() == 1);
}

TEST_CASE("RowJoiner joins state, thruster status and controller status by simulated time", "[monitor][recorder]") {
  RowJoiner j{ReferenceParams{}};
  std::vector<io::TimeseriesRow> rows;
  const auto keep = [&](const io::TimeseriesRow& r) { rows.push_back(r); };
  j.add(state(0.01, 1), keep);
  j.add(state(0.02, 2), keep);
  j.add(thrusters(0.01), keep);
  j.add(controller(0.01), keep);
  j.add(controller(0.02), keep);  // no thruster status at 0.02: incomplete
  auto failsafe = controller(0.03);
  failsafe.timing.zero_thrust_failsafe = true;  // failsafe steps are not control steps of the run
  j.add(failsafe, keep);
  CHECK(rows.empty());  // the thruster status has not moved past 0.01 yet
  j.finish(keep);
  REQUIRE(rows.size() == 1);
  CHECK(j.incomplete() == 1);
  CHECK(rows[0].t == 0.01);
  CHECK(rows[0].eta(2) == 3.0);
  CHECK(rows[0].eta_err(0) == 0.01);
  CHECK(rows[0].applied(0) == 8.3);
  CHECK(rows[0].effectiveness(7) == 0.83);
  CHECK(rows[0].beta_hat == 0.125);
}

TEST_CASE("Every described field has its CSV columns", "[monitor][recorder]") {
  // By construction: a field added to the IDL and its description shows up in the recorder's file.
  Recorder r;
  r.add(controller(0.01));
  const auto dir = temp_dir("fields");
  r.stream_topics(dir.string());
  const auto cs = lines(dir / "controller_status.csv");
  REQUIRE(!cs.empty());
  std::size_t columns = 0;
  dds::for_each_field<auv_msgs_ControllerStatus>([&](const auto& f) {
    using W = typename std::decay_t<decltype(f)>::Wire;
    columns += std::is_array_v<W> ? std::extent_v<W> : 1;
    CHECK(cs[0].find(f.column()) != std::string::npos);
  });
  CHECK(static_cast<std::size_t>(std::count(cs[0].begin(), cs[0].end(), ',')) + 1 == columns);
  CHECK(static_cast<std::size_t>(std::count(cs[1].begin(), cs[1].end(), ',')) + 1 == columns);
  std::filesystem::remove_all(dir);
}

TEST_CASE("Recorder streams each flush to disk, before any stop", "[monitor][recorder]") {
  Recorder r;
  r.add(state(0.01, 1));
  const auto dir = temp_dir("stream");
  r.stream_topics(dir.string());
  // Headers at once, and what was there already.
  CHECK(lines(dir / "vehicle_state.csv").size() == 2);
  CHECK(lines(dir / "thruster_command.csv").size() == 1);
  CHECK(lines(dir / "fault_command.csv").size() == 1);

  r.add(state(0.02, 2));
  r.add(state(0.03, 3));
  r.add(controller(0.01));
  CHECK(lines(dir / "vehicle_state.csv").size() == 2);  // nothing before the flush
  r.flush();
  auto st = lines(dir / "vehicle_state.csv");
  REQUIRE(st.size() == 4);
  CHECK(st[3] == "1,3,1003,0.03,1,2,3,0.1,0.2,0.3,0.5,0,0,0,0,-0.25,0");
  CHECK(lines(dir / "controller_status.csv").size() == 2);
  r.flush();  // nothing new: nothing appended
  CHECK(lines(dir / "vehicle_state.csv").size() == 4);

  // A fault event once when first seen, again only when its content changes.
  dds::FaultSample f = fault(2, 2, 0.83, 20);
  r.add(f);
  r.flush();
  r.add(f);  // the same event again (a re-announcement)
  r.flush();
  CHECK(lines(dir / "fault_command.csv").size() == 2);
  f.event.value = 0.5;
  r.add(f);
  f.event_id = 1;
  r.add(f);
  r.flush();
  const auto fc = lines(dir / "fault_command.csv");
  REQUIRE(fc.size() == 4);
  CHECK(fc[1] == "1,2,3,effectiveness,0.83,20,0,0,1,1,2");
  CHECK(fc[2] == "1,1,3,effectiveness,0.5,20,0,0,1,1,2");
  CHECK(fc[3] == "1,2,3,effectiveness,0.5,20,0,0,1,1,2");
  CHECK(r.fault_schedule().size() == 2);  // the schedule holds each event once, its latest content

  // The streamed file is what one write of everything gives (a recorder that never flushed holds it all).
  CHECK(r.held() == 0);  // flushed samples are let go
  Recorder once;
  for (const auto& [t, seq] : {std::pair{0.01, 1}, {0.02, 2}, {0.03, 3}}) once.add(state(t, seq));
  once.add(controller(0.01));
  const auto whole = temp_dir("stream_whole");
  once.stream_topics(whole.string());
  CHECK(lines(whole / "vehicle_state.csv") == lines(dir / "vehicle_state.csv"));
  CHECK(lines(whole / "controller_status.csv") == lines(dir / "controller_status.csv"));
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(whole);
}

TEST_CASE("A recorder whose folder cannot be written says which file", "[monitor][recorder]") {
  Recorder r;
  const auto dir = temp_dir("unwritable");
  std::filesystem::create_directories(dir / "vehicle_state.csv");  // a folder where the file should go
  CHECK_THROWS_WITH(r.stream_topics(dir.string()), Catch::Contains("vehicle_state.csv: cannot create"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("choose_segment_dir records beside an earlier recording, never over it", "[monitor][segment]") {
  namespace fs = std::filesystem;
  const auto dir = temp_dir("segments");
  // What launch.sh leaves before the monitor starts is no recording.
  fs::create_directories(dir / "logs");
  std::ofstream(dir / "stack.pids") << "launch 1 2\n";
  const auto first = monitor::choose_segment_dir(dir.string());
  CHECK(first.number == 1);
  CHECK(fs::path(first.dir) == dir);
  CHECK(fs::is_regular_file(dir / "run.mcap"));  // claimed
  const auto second = monitor::choose_segment_dir(dir.string());
  CHECK(second.number == 2);
  CHECK(fs::path(second.dir) == dir / "segment-2");
  CHECK(fs::is_regular_file(dir / "segment-2" / "run.mcap"));
  const auto third = monitor::choose_segment_dir(dir.string());
  CHECK(third.number == 3);
  CHECK(fs::path(third.dir) == dir / "segment-3");
  // A folder that does not exist yet is the first segment.
  const auto fresh = monitor::choose_segment_dir((dir / "new" / "run").string());
  CHECK(fresh.number == 1);
  CHECK(fs::is_regular_file(dir / "new" / "run" / "run.mcap"));
  // A topics/ folder alone (CSV files from an export) is no recording.
  fs::create_directories(dir / "csv-only" / "topics");
  CHECK(monitor::choose_segment_dir((dir / "csv-only").string()).number == 1);
  fs::remove_all(dir);
}

TEST_CASE("Recorder records run.mcap as it flushes: each sample once, at its simulated time", "[monitor][recorder][mcap]") {
  namespace fs = std::filesystem;
  const auto dir = temp_dir("mcap");
  fs::create_directories(dir);
  const std::string path = (dir / "run.mcap").string();
  Recorder r;
  r.add(state(0.01, 1));
  r.record(path, {{"config.yaml", "application/yaml", "scenario: x\n"}});  // what came before is recorded too
  r.add(state(0.02, 2));
  dds::CommandSample c;
  c.vehicle_id = 1;
  c.seq = 3;
  c.state_seq = 1;  // answers the state at 0.01 s
  r.add(c);
  r.add(thrusters(0.01));
  dds::FaultSample f = fault(1, 1, 0.83, 0);
  r.add(f);
  r.flush();
  r.flush();  // nothing new: nothing written twice
  f.event.value = 0.5;  // the same event, changed: recorded again
  r.add(f);
  dds::HealthSample h;
  h.vehicle_id = 1;
  r.add(h);
  r.finish();
  const record::RunContents got = record::read_run_recording(path);
  CHECK(got.report.complete);
  CHECK(got.refused == 0);
  CHECK(got.source == "auv-monitor");
  REQUIRE(got.states.size() == 2);
  CHECK(got.states[1].state.t == 0.02);
  CHECK(got.commands.size() == 1);
  CHECK(got.thruster.size() == 1);
  REQUIRE(got.faults.size() == 2);
  CHECK(got.faults[1].event.value == 0.5);
  CHECK(got.health.size() == 1);
  REQUIRE(got.attachment("config.yaml"));
  CHECK(got.attachment("config.yaml")->data == "scenario: x\n");
  // Log times: a command at its state's simulated time, health at the newest state's.
  const record::McapFile file = record::read_mcap(path);
  std::map<std::string, std::vector<std::uint64_t>> times;
  for (const auto& m : file.messages) times[file.channels.at(m.channel_id).topic].push_back(m.log_time);
  CHECK(times["auv_ThrusterCommand"] == std::vector<std::uint64_t>{10'000'000});
  CHECK(times["auv_HealthStatus"] == std::vector<std::uint64_t>{20'000'000});
  CHECK(times["auv_VehicleState"] == std::vector<std::uint64_t>{10'000'000, 20'000'000});
  fs::remove_all(dir);
}

TEST_CASE("RowJoiner writes a step once every topic has moved past it and keeps nothing after", "[monitor][recorder]") {
  RowJoiner j{ReferenceParams{}};
  std::vector<double> times;
  const auto keep = [&](const io::TimeseriesRow& r) { times.push_back(r.t); };
  for (int k = 1; k <= 3; ++k) {
    const double t = 0.01 * k;
    j.add(state(t, static_cast<std::uint64_t>(k)), keep);
    j.add(thrusters(t), keep);
    auto c = controller(t);
    j.add(c, keep);
    if (k == 2) {  // the same state answered twice (realtime): the later answer counts, as it came before 0.03
      c.beta_hat = 0.5;
      j.add(c, keep);
    }
  }
  CHECK(times == std::vector<double>{0.01, 0.02});  // 0.03 waits: nothing has come after it
  CHECK(j.pending() == 1);
  j.add(thrusters(0.01), keep);  // a sample of a step already written
  CHECK(j.late() == 1);
  std::vector<io::TimeseriesRow> last;
  j.finish([&](const io::TimeseriesRow& r) { last.push_back(r); });
  REQUIRE(last.size() == 1);
  CHECK(last[0].t == 0.03);
  CHECK(j.pending() == 0);

  // A topic that never comes (no controller status): at most kMaxPendingSteps steps wait, the oldest go.
  RowJoiner no_status{ReferenceParams{}};
  std::size_t rows = 0;
  for (int k = 1; k <= 10'000; ++k) {
    no_status.add(state(0.01 * k, static_cast<std::uint64_t>(k)), [&](const io::TimeseriesRow&) { ++rows; });
    REQUIRE(no_status.pending() <= RowJoiner::kMaxPendingSteps);
  }
  CHECK(rows == 0);
  CHECK(no_status.incomplete() == 0);  // no control step at all: nothing incomplete
}

TEST_CASE("Recorder lets go of what every open sink has, and holds everything while none is open",
          "[monitor][recorder]") {
  Recorder none;
  for (int k = 1; k <= 100; ++k) none.add(state(0.01 * k, static_cast<std::uint64_t>(k)));
  none.flush();
  CHECK(none.held() == 100);  // a later record() or stream_topics() still gets them

  const auto dir = temp_dir("compact");
  Recorder r;
  r.stream_topics(dir.string());
  for (int round = 0; round < 50; ++round) {
    for (int k = 1; k <= 100; ++k) r.add(state(0.01 * (round * 100 + k), static_cast<std::uint64_t>(round * 100 + k)));
    r.add(controller(0.01 * round));
    r.flush();
    REQUIRE(r.held() == 0);
  }
  CHECK(lines(dir / "vehicle_state.csv").size() == 5001);  // every sample written once, in order
  CHECK(lines(dir / "vehicle_state.csv")[5000].rfind("1,5000,", 0) == 0);
  CHECK(r.summary().rfind("5000 states, 0 commands, 0 thruster status, 50 controller status", 0) == 0);
  std::filesystem::remove_all(dir);
}

TEST_CASE("RunResults streams the rows and writes the run folder at the end: a killed monitor leaves no timeseries.csv",
          "[monitor][recorder]") {
  namespace fs = std::filesystem;
  const auto dir = temp_dir("results");
  io::RunConfig rc;
  rc.scenario.duration_s = 1.0;
  {
    auv::monitor::RunResults killed(rc, dir.string());
    for (int k = 0; k <= 20; ++k) {
      const double t = 0.01 * k;
      killed.add(state(t, static_cast<std::uint64_t>(k + 1)));
      killed.add(thrusters(t));
      killed.add(controller(t));
    }
    CHECK(killed.rows() == 20);  // written as they came (the last waits for what follows it)
  }  // never finished: as a SIGKILL leaves it
  CHECK(fs::exists(dir / "timeseries.csv.partial"));
  CHECK_FALSE(fs::exists(dir / "timeseries.csv"));
  CHECK_FALSE(fs::exists(dir / "metrics.json"));

  auv::monitor::RunResults r(rc, dir.string());
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.01 * k;
    r.add(state(t, static_cast<std::uint64_t>(k + 1)));
    r.add(thrusters(t));
    r.add(controller(t));
  }
  dds::FaultSample f = fault(1, 1, 0.5, 0.4);
  r.add(f);  // an injection during the run: the metrics count from its onset
  REQUIRE(r.finish() == 0);
  CHECK_FALSE(fs::exists(dir / "timeseries.csv.partial"));
  const auto rows = io::read_timeseries((dir / "timeseries.csv").string());
  REQUIRE(rows.size() == 101);
  CHECK(rows.back().t == 1.0);
  std::ifstream m(dir / "metrics.json");
  const std::string metrics((std::istreambuf_iterator<char>(m)), std::istreambuf_iterator<char>());
  CHECK(metrics.find("\"fault_onset_s\": 0.4") != std::string::npos);
  const auto config = lines(dir / "config.yaml");
  CHECK(std::find(config.begin(), config.end(), "duration_s: 1") != config.end());
  fs::remove_all(dir);
}

TEST_CASE("RunResults scores an estimator update whose command comes after its row as if it had come before",
          "[monitor][recorder]") {
  namespace fs = std::filesystem;
  io::RunConfig rc;
  rc.scenario.duration_s = 3.0;
  rc.scenario.fdi.enabled = true;
  dds::FaultSample f = fault(1, 1, 0.5, 1.0);
  const auto command = [](std::uint64_t state_seq) {
    dds::CommandSample c;
    c.vehicle_id = 1;
    c.seq = state_seq;
    c.state_seq = state_seq;
    c.u.setConstant(5.0);
    return c;
  };
  std::string metrics[4];
  // 0: commands with their step; 1: five steps after their rows; 2: as 0, and a bogus update handed to a
  // results that scores its own estimator (ignored); 3: as 0, the updates of the caller's estimator handed on.
  for (const int variant : {0, 1, 2, 3}) {
    const int delay = variant == 1 ? 5 : 0;
    using Estimates = auv::monitor::RunResults::Estimates;
    const auto dir = temp_dir(("commands_" + std::to_string(variant)).c_str());
    auv::monitor::RunResults r(rc, dir.string(), variant == 3 ? Estimates::kGiven : Estimates::kOwn);
    auv::monitor::FdiTracker caller(rc.scenario);
    r.add(f);
    for (int k = 0; k <= 300; ++k) {
      const double t = 0.01 * k;
      auto s = state(t, static_cast<std::uint64_t>(k + 1));
      s.state.eta(0) = 0.001 * k;  // some motion for the estimator
      r.add(s);
      if (variant == 3) {
        (void)caller.observe(s);
        if (const auto u = caller.observe(command(static_cast<std::uint64_t>(k + 1)))) r.add(*u);
      }
      if (!delay) r.add(command(static_cast<std::uint64_t>(k + 1)));
      auto th = thrusters(t);
      th.effectiveness = Vec8::Ones();  // the truth the estimate (1 while nothing is learnt) is scored against
      r.add(th);
      r.add(controller(t));
      if (variant == 2) {
        FdiEstimate bogus;
        bogus.effectiveness = Vec8::Zero();
        r.add(auv::monitor::FdiUpdate{t, bogus});  // after its row: scored at once
      }
      if (delay && k >= delay) r.add(command(static_cast<std::uint64_t>(k + 1 - delay)));
    }
    for (int k = 301 - delay; k <= 300 && delay; ++k) r.add(command(static_cast<std::uint64_t>(k + 1)));
    REQUIRE(r.finish() == 0);
    std::ifstream m(dir / "metrics.json");
    metrics[variant].assign((std::istreambuf_iterator<char>(m)), std::istreambuf_iterator<char>());
    fs::remove_all(dir);
  }
  // Scored: within ±0.05 of the truth from the onset on (unscored, the isolation time would be null).
  INFO(metrics[0]);
  CHECK(metrics[0].find("\"fdi\"") != std::string::npos);
  CHECK(metrics[0].find("\"isolation_time_s\": null") == std::string::npos);
  CHECK(metrics[1] == metrics[0]);
  CHECK(metrics[2] == metrics[0]);
  CHECK(metrics[3] == metrics[0]);
}
