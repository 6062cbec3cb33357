#include "auv/bridge/board_device.hpp"

#include <cmath>
#include <stdexcept>

#include "auv/bridge/board_protocol.hpp"

namespace auv::bridge {
namespace {

static_assert(board::kChannels == kThrusters, "a board drives the vehicle's eight thrusters");

class BoardDevice final : public ThrusterDevice {
 public:
  BoardDevice(const BoardDeviceConfig& c, std::unique_ptr<ByteLink> link)
      : id_(static_cast<std::uint8_t>(c.board_id)),
        timeout_ns_(static_cast<std::int64_t>(std::llround(c.timeout_s * 1e9))),
        link_(std::move(link)) {
    describe_ = "thruster board " + std::to_string(c.board_id) + " over " + link_->describe();
    was_up_ = link_->up();
  }

  bool send(const std::array<double, kThrusters>& pwm_us, std::int64_t) override {
    check_link();
    board::Setpoint sp;
    sp.flags = board::kFlagArmed;
    for (std::size_t i = 0; i < kThrusters; ++i) {
      const double w = pwm_us[i];
      if (!std::isfinite(w) || w < 0.0 || w > 65535.0) return false;  // no width to send: nothing sent
      sp.pulse_us[i] = static_cast<std::uint16_t>(std::lround(w));
    }
    const auto seq = static_cast<std::uint8_t>(sent_ ? last_sent_ + 1 : 0);
    const board::EncodedFrame f = board::encode(sp, id_, seq);
    const bool ok = link_->write(f.data(), f.size);
    check_link();
    if (!ok) return false;
    last_sent_ = seq;  // a set-point that never left does not use up a number
    sent_ = true;
    ++counters_.frames_sent;
    return true;
  }

  void poll(std::int64_t now_ns, std::int64_t timeout_ns) override {
    std::int64_t wait = timeout_ns;
    for (int i = 0; i < kMaxReadsPerPoll; ++i) {
      const long n = link_->read(buf_.data(), buf_.size(), wait);
      check_link();
      if (n <= 0) break;
      parser_.feed(buf_.data(), static_cast<std::size_t>(n), [&](const board::Frame& f) { accept(f, now_ns); });
      wait = 0;  // drain what else has arrived, without waiting again
    }
    const board::ParserStats& p = parser_.stats();
    counters_.bad_crc = p.bad_crc;
    counters_.malformed = p.bad_length + p.unknown_type + wrong_type_;
  }

  const DeviceFeedback& feedback() const override { return feedback_; }
  const DeviceCounters& counters() const override { return counters_; }
  bool alive(std::int64_t now_ns) const override {
    return link_->up() && feedback_.last_heard_ns && now_ns - *feedback_.last_heard_ns <= timeout_ns_;
  }
  std::string describe() const override { return describe_; }

 private:
  static constexpr int kMaxReadsPerPoll = 16;  ///< bounded work per poll (a flooding board cannot hold it)

  /// Counts the link going down once per loss, and forgets a frame it cut in half.
  void check_link() {
    const bool up = link_->up();
    if (was_up_ && !up) {
      ++counters_.link_down;
      parser_.reset();
    }
    was_up_ = up;
  }

  void accept(const board::Frame& f, std::int64_t now_ns) {
    if (f.board_id != id_) {
      ++counters_.wrong_source;
      return;
    }
    const std::optional<board::Telemetry> t = board::decode<board::Telemetry>(f);
    if (!t) {  // a well-formed frame a board does not send (a SETPOINT echoed back)
      ++wrong_type_;
      return;
    }
    const std::optional<std::uint8_t> newest = sent_ ? std::optional<std::uint8_t>(last_sent_) : std::nullopt;
    if (!sent_) {  // nothing asked yet: an answer is a stale one from before
      ++counters_.replayed;
      return;
    }
    const board::SeqResult r = seq_.observe(f.seq, newest);
    counters_.lost = seq_.stats().lost;
    if (!r.accepted()) {
      ++counters_.replayed;
      return;
    }
    for (std::size_t i = 0; i < kThrusters; ++i) {
      ThrusterMeasurement& m = feedback_.thrusters[i];
      m.rpm = static_cast<double>(t->rpm[i]);
      m.current_a = t->current_ca[i] / 100.0;
      m.alive = ((t->alive_mask >> i) & 1u) != 0;
      m.fault_code = t->fault[i];
    }
    feedback_.last_heard_ns = now_ns;
    ++counters_.frames_received;
  }

  std::uint8_t id_;
  std::int64_t timeout_ns_;
  std::unique_ptr<ByteLink> link_;
  std::string describe_;
  bool was_up_ = false;
  bool sent_ = false;
  std::uint8_t last_sent_ = 0;
  std::uint64_t wrong_type_ = 0;
  std::array<std::uint8_t, 256> buf_{};
  board::Parser parser_;
  board::SequenceCheck seq_;
  DeviceFeedback feedback_;
  DeviceCounters counters_;
};

}  // namespace

std::unique_ptr<ThrusterDevice> make_board_device(const BoardDeviceConfig& c, std::unique_ptr<ByteLink> link) {
  if (!link) throw std::invalid_argument("board device: no link");
  if (c.board_id < 0 || c.board_id > 255)
    throw std::invalid_argument("board device: board_id must be within [0, 255], got " + std::to_string(c.board_id));
  if (!std::isfinite(c.timeout_s) || !(c.timeout_s > 0.0))
    throw std::invalid_argument("board device: timeout_s must be a finite number > 0");
  return std::make_unique<BoardDevice>(c, std::move(link));
}

}  // namespace auv::bridge
