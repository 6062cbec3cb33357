// The thruster board's codec and device allocate nothing per frame: encode, decode, parse and the
// sequence check, and the device's send() and poll() over an in-memory link (its own binary: the
// counting operator new of tests/support/allocation_counter.hpp is one per binary).
#include <array>
#include <cstring>

#include <catch2/catch.hpp>

#include "../support/allocation_counter.hpp"
#include "auv/bridge/board_device.hpp"
#include "auv/bridge/board_protocol.hpp"

namespace board = auv::bridge::board;

namespace {

/// A link that answers each SETPOINT written with a TELEMETRY echoing its seq, from memory.
class MemoryLink final : public auv::bridge::ByteLink {
 public:
  long read(std::uint8_t* buf, std::size_t cap, std::int64_t) override {
    const std::size_t n = std::min(cap, fill_);
    std::memcpy(buf, in_.data(), n);
    std::memmove(in_.data(), in_.data() + n, fill_ - n);
    fill_ -= n;
    return static_cast<long>(n);
  }
  bool write(const std::uint8_t* data, std::size_t n) override {
    parser_.feed(data, n, [&](const board::Frame& f) {
      board::Telemetry t;
      t.alive_mask = 0xFF;
      t.rpm[0] = static_cast<std::int16_t>(f.seq);
      const board::EncodedFrame e = board::encode(t, f.board_id, f.seq);
      if (fill_ + e.size <= in_.size()) {
        std::memcpy(in_.data() + fill_, e.data(), e.size);
        fill_ += e.size;
      }
    });
    return true;
  }
  bool datagrams() const override { return false; }
  bool up() const override { return true; }
  const auv::bridge::LinkCounters& counters() const override { return counters_; }
  std::string describe() const override { return "memory"; }

 private:
  std::array<std::uint8_t, 1024> in_{};
  std::size_t fill_ = 0;
  board::Parser parser_;
  auv::bridge::LinkCounters counters_;
};

}  // namespace

TEST_CASE("Board codec, parser and device allocate nothing per frame", "[bridge][board]") {
  const std::size_t probe = g_allocations.load();
  void* volatile p = ::operator new(8);  // a call, not a new-expression: it cannot be elided
  ::operator delete(p);
  if (AUV_COUNT_ALLOCATIONS) REQUIRE(g_allocations.load() == probe + 1);  // the hook sees allocations

  const std::unique_ptr<auv::bridge::ThrusterDevice> d =
      auv::bridge::make_board_device(auv::bridge::BoardDeviceConfig{}, std::make_unique<MemoryLink>());
  board::Parser parser;
  board::SequenceCheck seq;
  std::size_t seen = 0;
  const std::array<double, auv::kThrusters> widths = {1500, 1600, 1400, 1500, 1700, 1300, 1500, 1500};
  const std::size_t before = g_allocations.load();
  for (int i = 0; i < 300; ++i) {
    board::Setpoint sp;
    sp.pulse_us.fill(static_cast<std::uint16_t>(1500 + i));
    const board::EncodedFrame e = board::encode(sp, 1, static_cast<std::uint8_t>(i));
    parser.feed(e.data(), e.size, [&](const board::Frame& f) {
      if (board::decode<board::Setpoint>(f) && seq.observe(f.seq).accepted()) ++seen;
    });
    d->send(widths, i * 10'000'000LL);
    d->poll(i * 10'000'000LL, 0);
  }
  if (AUV_COUNT_ALLOCATIONS) CHECK(g_allocations.load() == before);
  CHECK(seen == 300);
  CHECK(d->counters().frames_received == 300);
  CHECK(*d->feedback().thrusters[0].rpm == 299 % 256);
  CHECK(d->alive(2'990'000'000LL));
  CHECK_FALSE(d->alive(2'990'000'000LL + 200'000'000LL));  // 0.1 s timeout
}
