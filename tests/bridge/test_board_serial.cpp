// The serial link and the board device against fake_thruster_board over a real pseudo-terminal:
// every frame checked by the board (its summary says 0 errors), telemetry decoded, a thruster
// fault, a silent board, corrupted / wrong-id / replayed replies counted and ignored, and an
// unplugged pty survived and reported. Every wait is on an event (a frame, a file, a counter)
// with a deadline, never a fixed sleep.
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>

#include "auv/bridge/board_device.hpp"
#include "auv/bridge/board_protocol.hpp"
#include "auv/bridge/serial_link.hpp"
#include "auv/core/thruster_curve.hpp"
#include "auv/io/calibration.hpp"
#include "auv/io/config.hpp"

extern char** environ;

namespace {

namespace bridge = auv::bridge;
const std::string kT200 = std::string(AUV_TEST_BRIDGE_CONFIG_DIR) + "/t200.yaml";
constexpr std::int64_t kPeriodNs = 10'000'000;  // the host's control period: 100 Hz

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

/// A fresh folder for one test's pty link and summary.
std::string temp_dir() {
  std::string t = "/tmp/auv_board_XXXXXX";
  REQUIRE(::mkdtemp(t.data()) != nullptr);
  return t;
}

/// fake_thruster_board as a child process.
class FakeBoard {
 public:
  explicit FakeBoard(std::vector<std::string> extra) : dir_(temp_dir()) {
    link_ = dir_ + "/board";
    summary_ = dir_ + "/summary.json";
    std::vector<std::string> args = {AUV_TEST_FAKE_BOARD, "--link", link_, "--calibration", kT200, "--summary",
                                     summary_, "--duration", "60"};
    args.insert(args.end(), extra.begin(), extra.end());
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    REQUIRE(::posix_spawn(&pid_, argv[0], nullptr, nullptr, argv.data(), environ) == 0);
    // The board is ready when its link exists.
    const std::int64_t deadline = now_ns() + 10'000'000'000;
    struct stat st {};
    while (::lstat(link_.c_str(), &st) != 0 && now_ns() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    REQUIRE(::lstat(link_.c_str(), &st) == 0);
  }
  ~FakeBoard() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    std::remove(summary_.c_str());
    ::rmdir(dir_.c_str());
  }
  const std::string& link() const { return link_; }

  /// Stops the board (SIGTERM), waits for it and returns its summary JSON; status is its exit code.
  std::string stop(int& status) {
    ::kill(pid_, SIGTERM);
    int ws = 0;
    ::waitpid(pid_, &ws, 0);
    pid_ = -1;
    status = WIFEXITED(ws) ? WEXITSTATUS(ws) : -1;
    std::ifstream in(summary_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

 private:
  std::string dir_, link_, summary_;
  pid_t pid_ = -1;
};

/// A number of the summary JSON ("key": N); -1 when absent.
long long json_number(const std::string& json, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(json, m, std::regex("\"" + key + "\": (-?[0-9]+)"))) return -1;
  return std::stoll(m[1]);
}

/// The widths the host sends: a different one per thruster, within the T200's limits.
std::array<double, auv::kThrusters> widths() {
  return {1600, 1700, 1400, 1300, 1850, 1150, 1500, 1540};
}

/// Runs the host loop at 100 Hz (send, then poll until the next period) until done() or the deadline.
bool run_until(bridge::ThrusterDevice& d, const std::function<bool()>& done, double deadline_s,
               const std::array<double, auv::kThrusters>& w = widths()) {
  const std::int64_t end = now_ns() + static_cast<std::int64_t>(deadline_s * 1e9);
  std::int64_t next = now_ns();
  while (now_ns() < end) {
    if (done()) return true;
    const std::int64_t t = now_ns();
    if (t >= next) {
      d.send(w, t);
      next += kPeriodNs;
      if (next < t) next = t + kPeriodNs;  // a stall: no burst of catch-up frames
    }
    d.poll(now_ns(), std::max<std::int64_t>(0, next - now_ns()));
  }
  return done();
}

struct Host {
  std::unique_ptr<bridge::ThrusterDevice> device;
  const bridge::ByteLink* link = nullptr;  ///< the device's link (owned by it), for its counters
  explicit Host(const std::string& port, double timeout_s = 0.1) {
    bridge::BoardDeviceConfig c;
    c.board_id = 1;
    c.timeout_s = timeout_s;
    std::unique_ptr<bridge::ByteLink> l = bridge::make_serial_link({port, 115200});
    link = l.get();
    device = bridge::make_board_device(c, std::move(l));
  }
  bridge::ThrusterDevice& operator*() { return *device; }
  bridge::ThrusterDevice* operator->() { return device.get(); }
};

/// A visitor collecting a field list's keys.
struct Keys {
  std::vector<std::string> keys;
  template <class T>
  void field(const auv::io::Field& f, T&) { keys.push_back(f.key); }
};

}  // namespace

TEST_CASE("Board over a pty: every frame checked by the board, telemetry decoded", "[bridge][board][serial]") {
  FakeBoard fb({});
  Host h(fb.link());
  CHECK_THAT(h->describe(), Catch::Matchers::Contains("serial " + fb.link() + " @ 115200"));
  REQUIRE(run_until(*h, [&] { return h->counters().frames_received >= 100; }, 15.0));
  CHECK(h->alive(now_ns()));
  const bridge::DeviceCounters& c = h->counters();
  CHECK(c.bad_crc == 0);
  CHECK(c.wrong_source == 0);
  CHECK(c.replayed == 0);
  CHECK(c.malformed == 0);
  CHECK(c.link_down == 0);
  CHECK(c.frames_sent >= c.frames_received);
  const auv::ThrusterCalibration cal = auv::io::load_calibration(kT200).thrusters[0];
  for (std::size_t i = 0; i < auv::kThrusters; ++i) {
    const bridge::ThrusterMeasurement& m = h->feedback().thrusters[i];
    INFO("thruster " << i + 1);
    REQUIRE(m.rpm);
    CHECK(*m.rpm == std::round(*auv::pwm_to_rpm(cal, widths()[i])));
    REQUIRE(m.current_a);
    CHECK(*m.current_a > 0.0);
    CHECK(*m.alive);
    CHECK(m.fault_code == 0);
    CHECK_FALSE(m.output_us);  // a board does not echo widths
  }
  // Thrust estimated from RPM through the calibration comes back close to the commanded thrust.
  CHECK(*auv::rpm_to_thrust(cal, *h->feedback().thrusters[0].rpm) == Approx(auv::pwm_to_thrust(cal, 1600)).margin(0.05));
  int status = -1;
  const std::string json = fb.stop(status);
  INFO(json);
  CHECK(status == 0);
  CHECK(json_number(json, "errors") == 0);
  CHECK(json_number(json, "frames_checked") >= 100);
  CHECK(json_number(json, "frames_checked") == static_cast<long long>(h->counters().frames_sent));
  CHECK(json.find("\"last_widths\": [1600, 1700, 1400, 1300, 1850, 1150, 1500, 1540]") != std::string::npos);
  CHECK(json_number(json, "last_flags") == bridge::board::kFlagArmed);
}

TEST_CASE("Board over a pty: a thruster fault is reported", "[bridge][board][serial]") {
  FakeBoard fb({"--fault-thruster", "3", "--fault-code", "2"});
  Host h(fb.link());
  REQUIRE(run_until(*h, [&] { return h->counters().frames_received >= 20; }, 15.0));
  for (std::size_t i = 0; i < auv::kThrusters; ++i) {
    const bridge::ThrusterMeasurement& m = h->feedback().thrusters[i];
    INFO("thruster " << i + 1);
    CHECK(*m.alive == (i != 2));
    CHECK(m.fault_code == (i == 2 ? std::uint32_t{bridge::board::kFaultOvercurrent} : 0u));
  }
  CHECK(*h->feedback().thrusters[2].rpm == 0.0);
  CHECK(h->alive(now_ns()));  // the board answers; one of its thrusters does not
  int status = -1;
  CHECK(json_number(fb.stop(status), "errors") == 0);
}

TEST_CASE("Board over a pty: a silent board is not alive within its timeout", "[bridge][board][serial]") {
  FakeBoard fb({"--silent-after", "0.3"});
  Host h(fb.link(), 0.1);
  REQUIRE(run_until(*h, [&] { return h->counters().frames_received >= 10; }, 15.0));
  REQUIRE(run_until(*h, [&] { return !h->alive(now_ns()); }, 10.0));
  const std::int64_t silent_for = now_ns() - *h->feedback().last_heard_ns;
  CHECK(silent_for >= 100'000'000);                // not before its timeout…
  CHECK(silent_for <= 100'000'000 + 5 * kPeriodNs);  // …and within a period or so after it
  const std::uint64_t received = h->counters().frames_received;
  CHECK_FALSE(run_until(*h, [&] { return h->counters().frames_received > received; }, 0.3));
  CHECK_FALSE(h->alive(now_ns()));
  int status = -1;
  CHECK(json_number(fb.stop(status), "errors") == 0);  // it still checked every frame it got
}

TEST_CASE("Board over a pty: corrupted, wrong-id and replayed replies are counted and ignored", "[bridge][board][serial]") {
  FakeBoard fb({"--corrupt-every", "5", "--wrong-id-every", "7", "--replay-every", "4"});
  Host h(fb.link());
  REQUIRE(run_until(*h, [&] { return h->counters().frames_received >= 100; }, 15.0));
  const bridge::DeviceCounters& c = h->counters();
  CHECK(c.bad_crc >= 10);
  CHECK(c.wrong_source >= 10);
  CHECK(c.replayed >= 10);
  for (const bridge::ThrusterMeasurement& m : h->feedback().thrusters) CHECK(m.fault_code != 0xEE);  // the impostor's
  CHECK(h->alive(now_ns()));
  int status = -1;
  const std::string json = fb.stop(status);
  INFO(json);
  CHECK(json_number(json, "errors") == 0);
  // Each one the board sent was counted (but the last reply or two, still in flight when the host
  // stopped); a corrupted frame may count more than once (a false start inside it is checked too).
  const long long corrupted = json_number(json, "corrupted_sent"), wrong = json_number(json, "wrong_id_sent"),
                  replayed = json_number(json, "replayed_sent");
  CHECK(static_cast<long long>(c.bad_crc) + 2 >= corrupted);
  CHECK(static_cast<long long>(c.wrong_source) <= wrong);
  CHECK(static_cast<long long>(c.wrong_source) + 2 >= wrong);
  CHECK(static_cast<long long>(c.replayed) <= replayed);
  CHECK(static_cast<long long>(c.replayed) + 2 >= replayed);
  // Each refused reply left its set-point unanswered: a gap in the sequence.
  CHECK(static_cast<long long>(c.lost) <= corrupted + wrong);
  CHECK(static_cast<long long>(c.lost) + 2 >= corrupted + wrong);
}

TEST_CASE("Board over a pty: an unplugged pty is survived and reported", "[bridge][board][serial]") {
  FakeBoard fb({"--unplug-at", "0.5", "--unplug-for", "0.6"});
  Host h(fb.link());
  REQUIRE(run_until(*h, [&] { return h->counters().frames_received >= 20; }, 15.0));
  REQUIRE(run_until(*h, [&] { return h->counters().link_down >= 1; }, 10.0));
  CHECK_FALSE(h->alive(now_ns()));
  const std::uint64_t before = h->counters().frames_received;
  REQUIRE(run_until(*h, [&] { return h->alive(now_ns()) && h->counters().frames_received >= before + 20; }, 10.0));
  CHECK(h->counters().link_down == 1);
  CHECK(h.link->counters().reopens == 1);  // tried every 0.2 s while the link was gone, opened once
  CHECK(h.link->counters().write_errors >= 1);  // set-points while it was down: refused, counted
  int status = -1;
  const std::string json = fb.stop(status);
  INFO(json);
  CHECK(json_number(json, "errors") == 0);
  CHECK(json_number(json, "unplugs") == 1);
  CHECK(json_number(json, "resyncs") == 1);
}

TEST_CASE("Serial link: baud rates, a missing port, and its reopening", "[bridge][board][serial]") {
  CHECK_THROWS_WITH(bridge::make_serial_link({"/dev/null", 12345}),
                    Catch::Matchers::Contains("baud: 12345 is not supported (one of 9600, 19200"));
  CHECK_THROWS_AS(bridge::make_serial_link({"", 115200}), std::invalid_argument);
  try {
    bridge::validate(bridge::SerialLinkConfig{"/dev/ttyUSB0", 100000}, "bridge.yaml", "device.serial");
    FAIL("accepted baud 100000");
  } catch (const auv::io::ConfigError& e) {
    CHECK(e.key() == "device.serial.baud");
    CHECK_THAT(e.reason(), Catch::Matchers::Contains("must be one of 9600"));
  }
  for (const int b : bridge::kSerialBauds) CHECK(bridge::serial_config_problem({"/dev/ttyUSB0", b}).empty());
  // A port that is not there: down, reads say so, writes fail (counted), and no reopen is claimed.
  const std::unique_ptr<bridge::ByteLink> l = bridge::make_serial_link({"/nonexistent/tty", 9600});
  std::uint8_t buf[8];
  CHECK_FALSE(l->up());
  CHECK(l->read(buf, sizeof buf, 0) == -1);
  CHECK_FALSE(l->write(buf, 1));
  CHECK(l->counters().write_errors == 1);
  CHECK(l->counters().reopens == 0);
  CHECK_FALSE(l->datagrams());
}

TEST_CASE("Board device and serial link field lists name their keys", "[bridge][board]") {
  Keys k;
  bridge::SerialLinkConfig s;
  bridge::BoardDeviceConfig b;
  bridge::visit_fields(k, s);
  bridge::visit_fields(k, b);
  CHECK(k.keys == std::vector<std::string>{"port", "baud", "board_id", "timeout_s"});
  CHECK_THROWS_AS(bridge::make_board_device(b, nullptr), std::invalid_argument);
  b.board_id = 256;
  CHECK_THROWS_AS(bridge::make_board_device(b, bridge::make_serial_link({"/nonexistent/tty", 9600})),
                  std::invalid_argument);
}

TEST_CASE("Board over a pty: the fake board's own checks catch a bad host", "[bridge][board][serial]") {
  // Written through the bare serial link, so the frames can be wrong on purpose.
  FakeBoard fb({});
  const std::unique_ptr<bridge::ByteLink> link = bridge::make_serial_link({fb.link(), 921600});
  REQUIRE(link->up());
  namespace board = bridge::board;
  board::Setpoint sp;
  sp.pulse_us.fill(1500);
  sp.flags = board::kFlagArmed;
  board::Setpoint wide = sp;
  wide.pulse_us[4] = 2000;  // beyond max_us 1900
  std::vector<board::EncodedFrame> frames = {board::encode(sp, 1, 0), board::encode(sp, 1, 1),
                                             board::encode(sp, 1, 5),        // a gap: seq 2 expected
                                             board::encode(sp, 2, 6),        // another board's id
                                             board::encode(wide, 1, 7)};     // a width out of range
  board::EncodedFrame corrupt = board::encode(sp, 1, 8);
  corrupt.bytes[7] ^= 0x01;
  frames.push_back(corrupt);
  frames.push_back(board::encode(sp, 1, 9));
  for (const board::EncodedFrame& f : frames) REQUIRE(link->write(f.data(), f.size));
  // The replies: one per valid SETPOINT (the corrupted one is not answered), read back raw.
  board::Parser parser;
  std::vector<board::Frame> replies;
  std::uint8_t buf[256];
  const std::int64_t deadline = now_ns() + 10'000'000'000;
  while (replies.size() < 6 && now_ns() < deadline) {
    const long n = link->read(buf, sizeof buf, 10'000'000);
    REQUIRE(n >= 0);
    parser.feed(buf, static_cast<std::size_t>(n), [&](const board::Frame& f) { replies.push_back(f); });
  }
  REQUIRE(replies.size() == 6);
  CHECK(replies[2].seq == 5);
  const std::optional<board::Telemetry> t = board::decode<board::Telemetry>(replies[4]);
  REQUIRE(t);
  CHECK(t->fault[4] == board::kFaultWidthRefused);
  CHECK(t->rpm[4] == 0);  // held at neutral
  CHECK(link->counters().bytes_out == 7 * 24);
  CHECK(link->counters().bytes_in == 6 * 49);
  int status = -1;
  const std::string json = fb.stop(status);
  INFO(json);
  CHECK(status == 1);
  CHECK(json_number(json, "errors") >= 4);
  CHECK(json_number(json, "seq") == 2);  // 5 after 1, and 9 after 7 (8 never arrived whole)
  CHECK(json_number(json, "wrong_board_id") == 1);
  CHECK(json_number(json, "width_range") == 1);
  CHECK(json_number(json, "bad_crc") >= 1);
}
