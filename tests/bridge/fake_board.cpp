// fake_thruster_board: a thruster board on a pseudo-terminal, for the bridge's tests. It opens a
// pty pair, links the slave to a stable path, checks EVERY frame the host sends (CRC, length,
// board id, type, seq + 1, flags, widths within the calibration's [min_us, max_us]) and answers
// each SETPOINT like a board: RPM from the width through the calibration's curve, a plausible
// current, alive flags and fault codes. Misbehaviour on request (a faulty thruster, silence,
// corrupted / wrong-id / replayed replies, an unplug). At the end it writes a summary JSON and
// exits 1 when any received frame failed a check (0 otherwise; 2 for a usage or calibration error).
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <deque>
#include <map>
#include <optional>
#include <string>

#include <spdlog/spdlog.h>

#include "auv/bridge/board_protocol.hpp"
#include "auv/core/thruster_curve.hpp"
#include "auv/io/calibration.hpp"
#include "auv/io/cli.hpp"
#include "auv/io/config.hpp"

namespace board = auv::bridge::board;

namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop = true; }

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Options {
  std::string link;                   ///< path of the symlink to the pty's slave
  std::string calibration;            ///< calibration file (widths' limits, the curve)
  std::string summary;                ///< summary JSON path ("" : none)
  int board_id = 1;
  int fault_thruster = 0;             ///< 1..8: reports not alive with fault_code
  int fault_code = board::kFaultNoEsc;
  double silent_after_s = -1;         ///< stop answering this long after the first set-point
  int corrupt_every = 0;              ///< every K-th reply has a byte flipped (bad CRC)
  int wrong_id_every = 0;             ///< every K-th reply comes from board id + 1
  int replay_every = 0;               ///< every K-th reply is preceded by a replay of an old one
  double unplug_at_s = -1;            ///< close the pty this long after the first set-point…
  double unplug_for_s = 0.5;          ///< …and make a new one after this long
  double duration_s = 0;              ///< exit after this long (0: on SIGTERM/SIGINT only)
  double watchdog_ms = 200;           ///< outputs to neutral without a set-point for this long
};

/// One pty pair with its slave linked at a stable path.
class Pty {
 public:
  /// Opens a raw pty pair and points `link` at its slave (atomically: a tmp link renamed over it).
  bool open(const std::string& link) {
    termios raw{};
    ::cfmakeraw(&raw);
    if (::openpty(&master_, &slave_, nullptr, &raw, nullptr) != 0) return fail("openpty");
    ::fcntl(master_, F_SETFL, ::fcntl(master_, F_GETFL) | O_NONBLOCK);
    char name[128] = {0};
    if (::ttyname_r(slave_, name, sizeof name) != 0) return fail("ttyname_r");
    name_ = name;
    const std::string tmp = link + ".tmp";
    ::unlink(tmp.c_str());
    if (::symlink(name, tmp.c_str()) != 0 || ::rename(tmp.c_str(), link.c_str()) != 0) return fail("symlink " + link);
    link_ = link;
    return true;
  }
  /// The unplug: closes both ends (the host's fd hangs up) and removes the link.
  void close() {
    if (!link_.empty()) ::unlink(link_.c_str());
    link_.clear();
    if (master_ >= 0) ::close(master_);
    if (slave_ >= 0) ::close(slave_);
    master_ = slave_ = -1;
  }
  ~Pty() { close(); }
  int master() const { return master_; }
  const std::string& name() const { return name_; }

 private:
  bool fail(const std::string& what) {
    spdlog::error("fake_thruster_board: {} failed: {}", what, std::strerror(errno));
    close();
    return false;
  }
  int master_ = -1, slave_ = -1;  // the slave stays open here too, so the master never sees a hang-up
  std::string name_, link_;
};

/// What the board checked and did, for the summary.
struct Summary {
  std::uint64_t frames_checked = 0, resyncs = 0, replies = 0, corrupted_sent = 0, wrong_id_sent = 0,
                replayed_sent = 0, unplugs = 0, watchdog_trips = 0, reply_write_failures = 0;
  std::map<std::string, std::uint64_t> errors;  ///< kind → count
  std::array<std::uint16_t, board::kChannels> last_widths{};
  int last_flags = -1;
  int last_seq = -1;
  std::uint64_t error_total() const {
    std::uint64_t n = 0;
    for (const auto& kv : errors) n += kv.second;
    return n;
  }
};

void write_summary(const std::string& path, const Summary& s) {
  if (path.empty()) return;
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) {
    spdlog::error("fake_thruster_board: cannot write {}", tmp);
    return;
  }
  std::fprintf(f, "{\n  \"frames_checked\": %llu,\n  \"errors\": %llu,\n  \"error_kinds\": {",
               static_cast<unsigned long long>(s.frames_checked), static_cast<unsigned long long>(s.error_total()));
  bool first = true;
  for (const auto& kv : s.errors) {
    std::fprintf(f, "%s\"%s\": %llu", first ? "" : ", ", kv.first.c_str(), static_cast<unsigned long long>(kv.second));
    first = false;
  }
  std::fprintf(f,
               "},\n  \"resyncs\": %llu,\n  \"replies\": %llu,\n  \"corrupted_sent\": %llu,\n"
               "  \"wrong_id_sent\": %llu,\n  \"replayed_sent\": %llu,\n  \"unplugs\": %llu,\n"
               "  \"watchdog_trips\": %llu,\n  \"reply_write_failures\": %llu,\n  \"last_seq\": %d,\n"
               "  \"last_flags\": %d,\n  \"last_widths\": [",
               static_cast<unsigned long long>(s.resyncs), static_cast<unsigned long long>(s.replies),
               static_cast<unsigned long long>(s.corrupted_sent), static_cast<unsigned long long>(s.wrong_id_sent),
               static_cast<unsigned long long>(s.replayed_sent), static_cast<unsigned long long>(s.unplugs),
               static_cast<unsigned long long>(s.watchdog_trips),
               static_cast<unsigned long long>(s.reply_write_failures), s.last_seq, s.last_flags);
  for (std::size_t i = 0; i < s.last_widths.size(); ++i) std::fprintf(f, "%s%u", i ? ", " : "", s.last_widths[i]);
  std::fprintf(f, "]\n}\n");
  std::fclose(f);
  std::rename(tmp.c_str(), path.c_str());
}

/// The board: checks each frame and answers.
class Board {
 public:
  Board(const Options& o, const auv::Calibration& cal) : o_(o), cal_(cal) {
    for (std::size_t i = 0; i < board::kChannels; ++i) outputs_[i] = neutral(i);
  }

  /// The bytes that arrived on the (new) pty; replies go to fd.
  void bytes(const std::uint8_t* data, std::size_t n, int fd, double t) {
    const board::ParserStats before = parser_.stats();
    parser_.feed(data, n, [&](const board::Frame& f) { frame(f, fd, t); });
    const board::ParserStats& after = parser_.stats();
    add("bad_crc", after.bad_crc - before.bad_crc);
    add("bad_length", after.bad_length - before.bad_length);
    add("unknown_type", after.unknown_type - before.unknown_type);
    add("garbage_bytes", after.garbage_bytes - before.garbage_bytes);
  }

  /// A new pty: a partial frame is gone and the next seq starts a new run.
  void reconnected() {
    parser_ = board::Parser{};
    fresh_ = true;
  }

  /// Outputs to neutral when set-points stopped (what a real board does on its own).
  void watchdog(double t) {
    if (!first_t_ || tripped_ || t - last_setpoint_t_ < o_.watchdog_ms / 1000.0) return;
    for (std::size_t i = 0; i < board::kChannels; ++i) outputs_[i] = neutral(i);
    armed_ = false;
    tripped_ = true;
    ++summary_.watchdog_trips;
  }

  std::optional<double> first_setpoint_t() const { return first_t_; }
  const Summary& summary() const { return summary_; }
  void count_unplug() { ++summary_.unplugs; }

 private:
  double neutral(std::size_t i) const { return cal_.thrusters[i].neutral_us; }
  void add(const std::string& kind, std::uint64_t n) {
    if (n) summary_.errors[kind] += n;
  }

  void frame(const board::Frame& f, int fd, double t) {
    ++summary_.frames_checked;
    if (f.board_id != o_.board_id) add("wrong_board_id", 1);
    const std::optional<board::Setpoint> sp = board::decode<board::Setpoint>(f);
    if (!sp) {
      add("wrong_type", 1);
      return;
    }
    if (fresh_) {
      if (summary_.last_seq >= 0) ++summary_.resyncs;  // the first frame of a new pty may start anywhere
    } else if (f.seq != static_cast<std::uint8_t>(summary_.last_seq + 1)) {
      add("seq", 1);
    }
    fresh_ = false;
    summary_.last_seq = f.seq;
    summary_.last_flags = sp->flags;
    summary_.last_widths = sp->pulse_us;
    if (sp->flags & ~board::kFlagArmed) add("flags", 1);
    std::array<bool, board::kChannels> refused{};
    for (std::size_t i = 0; i < board::kChannels; ++i) {
      const auv::ThrusterCalibration& c = cal_.thrusters[i];
      refused[i] = sp->pulse_us[i] < c.min_us || sp->pulse_us[i] > c.max_us;
      if (refused[i]) add("width_range", 1);
    }
    armed_ = (sp->flags & board::kFlagArmed) != 0;
    for (std::size_t i = 0; i < board::kChannels; ++i)
      outputs_[i] = armed_ && !refused[i] ? sp->pulse_us[i] : neutral(i);
    if (!first_t_) first_t_ = t;
    last_setpoint_t_ = t;
    if (o_.silent_after_s >= 0 && t - *first_t_ >= o_.silent_after_s) {
      tripped_ = false;
      return;
    }
    reply(f.seq, refused, fd);
    tripped_ = false;
  }

  void reply(std::uint8_t seq, const std::array<bool, board::kChannels>& refused, int fd) {
    board::Telemetry tm;
    tm.status = static_cast<std::uint8_t>((armed_ ? board::kStatusArmed : 0) | (tripped_ ? board::kStatusWatchdog : 0));
    for (std::size_t i = 0; i < board::kChannels; ++i) {
      const auv::ThrusterCalibration& c = cal_.thrusters[i];
      if (static_cast<int>(i) + 1 == o_.fault_thruster) {
        tm.fault[i] = static_cast<std::uint8_t>(o_.fault_code);
        continue;  // not alive, not turning
      }
      tm.alive_mask = static_cast<std::uint8_t>(tm.alive_mask | (1u << i));
      if (refused[i]) tm.fault[i] = board::kFaultWidthRefused;
      const double w = outputs_[i];
      tm.rpm[i] = static_cast<std::int16_t>(std::lround(auv::pwm_to_rpm(c, w).value_or(0.0)));
      // Electrical power grows about as thrust^1.5: ≈ 20 A at the curve's end, 0.1 A idle.
      const double thrust = std::abs(auv::pwm_to_thrust(c, w));
      const auv::ThrustLimits lim = auv::thrust_limits(c);
      const double end = w >= c.neutral_us ? lim.forward_n : -lim.reverse_n;
      tm.current_ca[i] = static_cast<std::uint16_t>(std::lround(100.0 * (0.1 + 20.0 * std::pow(thrust / end, 1.5))));
    }
    ++replies_;
    const auto id = static_cast<std::uint8_t>(o_.board_id);
    board::EncodedFrame e = board::encode(tm, id, seq);
    if (o_.replay_every > 0 && replies_ % o_.replay_every == 0 && history_.size() >= 3) {
      send(history_.front(), fd);  // an old answer again, before the right one
      ++summary_.replayed_sent;
    }
    history_.push_back(e);
    if (history_.size() > 3) history_.pop_front();
    if (o_.corrupt_every > 0 && replies_ % o_.corrupt_every == 0) {
      e.bytes[board::kHeaderBytes + 2] ^= 0x5A;  // a payload byte flipped after the CRC was computed
      ++summary_.corrupted_sent;
    } else if (o_.wrong_id_every > 0 && replies_ % o_.wrong_id_every == 0) {
      board::Telemetry impostor;  // from the board next door: data the host must never show
      impostor.fault.fill(0xEE);
      e = board::encode(impostor, static_cast<std::uint8_t>(id + 1), seq);
      ++summary_.wrong_id_sent;
    }
    send(e, fd);
    ++summary_.replies;
  }

  void send(const board::EncodedFrame& e, int fd) {
    if (::write(fd, e.data(), e.size) != static_cast<ssize_t>(e.size)) ++summary_.reply_write_failures;
  }

  const Options& o_;
  const auv::Calibration& cal_;
  board::Parser parser_;
  bool fresh_ = true;
  bool armed_ = false;
  bool tripped_ = false;
  std::optional<double> first_t_;
  double last_setpoint_t_ = 0;
  std::uint64_t replies_ = 0;
  std::array<double, board::kChannels> outputs_{};
  std::deque<board::EncodedFrame> history_;
  Summary summary_;
};

}  // namespace

int main(int argc, char** argv) {
  namespace cli = auv::io::cli;
  Options o;
  CLI::App app{
      "fake_thruster_board: a thruster board on a pseudo-terminal (tests). Checks every frame the host sends\n"
      "and answers each SETPOINT with TELEMETRY (docs/thruster-board-protocol.md). Writes --summary at the\n"
      "end; exit 0, or 1 when a received frame failed a check, 2 on a usage or calibration error.\n"
      "Times of --silent-after and --unplug-at count from the first set-point received."};
  app.add_option("--link", o.link, "path to link to the pty's slave (the device config's port)")->required();
  app.add_option("--calibration", o.calibration, "calibration file (limits and curve)")->required();
  app.add_option("--summary", o.summary, "write the summary JSON here at the end");
  app.add_option("--board-id", o.board_id, "this board's id")->check(cli::range(0, 255));
  app.add_option("--fault-thruster", o.fault_thruster, "thruster 1..8 that reports not alive")->check(cli::range(1, 8));
  app.add_option("--fault-code", o.fault_code, "its fault code (1..255)")->check(cli::range(1, 255));
  app.add_option("--silent-after", o.silent_after_s, "stop answering after S s")->check(cli::non_negative());
  app.add_option("--corrupt-every", o.corrupt_every, "every K-th reply corrupted")->check(cli::range(1, 1e9));
  app.add_option("--wrong-id-every", o.wrong_id_every, "every K-th reply from board id + 1")->check(cli::range(1, 1e9));
  app.add_option("--replay-every", o.replay_every, "every K-th reply preceded by an old one")->check(cli::range(1, 1e9));
  app.add_option("--unplug-at", o.unplug_at_s, "close the pty and remove the link after S s")->check(cli::non_negative());
  app.add_option("--unplug-for", o.unplug_for_s, "then make a new pty and link after S s")->check(cli::positive());
  app.add_option("--duration", o.duration_s, "exit after S s (default: at SIGTERM/SIGINT)")->check(cli::positive());
  app.add_option("--watchdog-ms", o.watchdog_ms, "outputs to neutral without a set-point for MS")->check(cli::positive());
  if (const std::optional<int> exit = cli::parse(app, argc, argv)) return *exit;

  auv::Calibration cal;
  try {
    cal = auv::io::load_calibration(o.calibration);
  } catch (const auv::io::ConfigError& e) {
    std::fprintf(stderr, "fake_thruster_board: %s\n", e.what());
    return cli::kExitUsage;
  }
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  std::signal(SIGPIPE, SIG_IGN);

  Pty pty;
  if (!pty.open(o.link)) return cli::kExitUsage;
  spdlog::info("fake_thruster_board: board {} on {} -> {}", o.board_id, o.link, pty.name());
  Board b(o, cal);
  const double start = now_s();
  bool unplugged = false, unplug_done = false;
  double replug_at = 0;
  std::array<std::uint8_t, 512> buf{};
  while (!g_stop) {
    const double t = now_s();
    if (o.duration_s > 0 && t - start >= o.duration_s) break;
    const std::optional<double> first = b.first_setpoint_t();
    if (!unplug_done && o.unplug_at_s >= 0 && first && t - *first >= o.unplug_at_s) {
      pty.close();
      unplugged = unplug_done = true;
      replug_at = t + o.unplug_for_s;
      b.count_unplug();
      spdlog::info("fake_thruster_board: unplugged for {} s", o.unplug_for_s);
    }
    if (unplugged) {
      if (t >= replug_at) {
        if (!pty.open(o.link)) return 1;
        unplugged = false;
        b.reconnected();
        spdlog::info("fake_thruster_board: plugged in again: {} -> {}", o.link, pty.name());
      } else {
        ::usleep(2000);
      }
      continue;
    }
    pollfd p{pty.master(), POLLIN, 0};
    const int ready = ::poll(&p, 1, 2);
    b.watchdog(now_s());
    if (ready <= 0 || !(p.revents & POLLIN)) continue;
    const ssize_t n = ::read(pty.master(), buf.data(), buf.size());
    if (n > 0) b.bytes(buf.data(), static_cast<std::size_t>(n), pty.master(), now_s());
  }
  // Every frame the host wrote before the stop is checked too (read what is still queued).
  for (ssize_t n = 1; !unplugged && n > 0;) {
    n = ::read(pty.master(), buf.data(), buf.size());
    if (n > 0) b.bytes(buf.data(), static_cast<std::size_t>(n), pty.master(), now_s());
  }
  pty.close();
  const Summary& s = b.summary();
  write_summary(o.summary, s);
  spdlog::info("fake_thruster_board: {} frames checked, {} errors, {} replies", s.frames_checked, s.error_total(),
               s.replies);
  return s.error_total() == 0 ? 0 : 1;
}
