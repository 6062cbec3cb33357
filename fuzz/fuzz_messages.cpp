// libFuzzer target: every message validator (auv::dds::from_msg, idl/include/auv/dds/conversion.hpp).
// The first byte picks the IDL type; the rest fills its generated C struct field by field through the
// type's one description (msg_fields.hpp), as a DDS reader would hand it over: numbers, enums and
// string bytes exactly as given (an enum may be out of range, a string unterminated), booleans 0 or 1
// (Cyclone's deserializer normalizes them). Properties:
//  - from_msg never crashes; it validates or refuses with a reason;
//  - a sample that validates converts back (to_msg) to a message that validates again and carries
//    every field's value unchanged (the conversion is lossless for valid data);
//  - a valid fault event is accepted by a FaultSchedule, whose state stays finite.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>

#include "auv/core/faults.hpp"
#include "auv/dds/conversion.hpp"
#include "fuzz_support.hpp"

namespace {

using auv::fuzz::fail;

/// The fuzzer's bytes, consumed front to back; zeros once they run out.
class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  void take(void* out, std::size_t n) {
    const std::size_t k = n < size_ ? n : size_;
    std::memcpy(out, data_, k);
    std::memset(static_cast<unsigned char*>(out) + k, 0, n - k);
    data_ += k;
    size_ -= k;
  }
  bool boolean() {
    unsigned char b = 0;
    take(&b, 1);
    return (b & 1u) != 0;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
};

template <class W>
void fill_value(W& w, Bytes& in) {
  if constexpr (std::is_same_v<W, bool>) {
    w = in.boolean();
  } else if constexpr (std::is_array_v<W> && std::is_same_v<std::remove_all_extents_t<W>, bool>) {
    for (auto& b : w) b = in.boolean();
  } else {  // numbers, arrays of numbers, enums (their 32 bits), char arrays: the raw bytes
    static_assert(std::is_trivially_copyable_v<W>, "a member the fuzzer cannot fill with bytes");
    in.take(&w, sizeof w);
  }
}

/// A message of type Msg filled from the bytes, field by field in IDL order.
template <class Msg>
Msg fill(Bytes& in) {
  Msg m;
  std::memset(&m, 0, sizeof m);
  auv::dds::for_each_field<Msg>([&](const auto& f) {
    if (f.present) m.*(f.present) = in.boolean();
    fill_value(m.*(f.member), in);
  });
  return m;
}

/// to_msg of a sample that validated (FaultCommand's may refuse: that is a bug here).
auv_msgs_FaultCommand wire_of(const auv::dds::FaultSample& s) {
  std::string reason;
  const auto m = auv::dds::to_msg(s, &reason);
  if (!m) fail("to_msg refuses a FaultSample from_msg accepted: " + reason);
  return *m;
}
template <class S>
auto wire_of(const S& s) {
  return auv::dds::to_msg(s);
}

/// True when field f carries the same value in a and b.
template <class Msg, class F>
bool same_value(const Msg& a, const Msg& b, const F& f) {
  using W = typename F::Wire;
  if (f.present) {
    if (a.*(f.present) != b.*(f.present)) return false;
    if (!(a.*(f.present))) return true;  // absent: its bytes mean nothing
  }
  const W& x = a.*(f.member);
  const W& y = b.*(f.member);
  if constexpr (std::is_array_v<W> && std::is_same_v<std::remove_all_extents_t<W>, char>) {
    return std::strncmp(x, y, sizeof x) == 0;  // up to the terminator
  } else if constexpr (std::is_array_v<W> && std::is_same_v<std::remove_all_extents_t<W>, bool>) {
    for (std::size_t i = 0; i < std::extent_v<W>; ++i)
      if (x[i] != y[i]) return false;
    return true;
  } else if constexpr (std::is_same_v<W, bool>) {
    return x == y;
  } else {
    return std::memcmp(&x, &y, sizeof x) == 0;  // bit for bit (numbers, enums)
  }
}

void check_sample(const auv::dds::FaultSample& s) {
  auv::FaultSchedule schedule;
  if (!schedule.add(s.event)) fail("a FaultSchedule refuses a valid fault event");
  const auv::FaultEvent& e = s.event;
  for (const double t : {e.start_s, e.start_s + 0.5 * e.ramp_s, e.start_s + e.ramp_s, e.start_s + e.duration_s,
                         e.start_s + 0.75 * e.period_s}) {
    const auv::ThrusterFaultState st = schedule.evaluate(t);
    if (!st.effectiveness.allFinite() || !st.bias_n.allFinite() || !st.stuck_n.allFinite() ||
        (st.effectiveness.array() < 0.0).any() || (st.effectiveness.array() > 1.0).any())
      fail("a valid fault event gives a non-finite or out-of-range thruster state");
    if (!auv::applied_thrust(st, auv::Vec8::Constant(100.0), 150.0).allFinite())
      fail("a valid fault event gives non-finite applied thrust");
  }
}
void check_sample(const auv::dds::HealthSample& s) {
  const std::string names = auv::dds::alarm_names(s.alarms);
  if (s.alarms != 0 && (s.alarms & 0xffu) != 0 && names.empty()) fail("alarm bits without names");
}
template <class S>
void check_sample(const S&) {}

template <class Msg>
void check(Bytes& in) {
  const Msg m = fill<Msg>(in);
  const char* type = auv::dds::MsgDesc<Msg>::kName;
  std::string reason;
  const auto s = auv::dds::from_msg(m, &reason);
  if (!s) {
    if (reason.rfind(std::string(type) + ": ", 0) != 0) fail(std::string(type) + " refused with reason '" + reason + "'");
    return;
  }
  check_sample(*s);
  const Msg back = wire_of(*s);
  std::string again;
  if (!auv::dds::from_msg(back, &again)) fail(std::string(type) + ": to_msg of a valid sample does not validate: " + again);
  auv::dds::for_each_field<Msg>([&](const auto& f) {
    if (!same_value(m, back, f)) fail(std::string(type) + "." + f.name + " changes in the round trip");
  });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  Bytes in(data + 1, size - 1);
  switch (data[0] % 6) {
    case 0: check<auv_msgs_VehicleState>(in); break;
    case 1: check<auv_msgs_ThrusterCommand>(in); break;
    case 2: check<auv_msgs_ThrusterStatus>(in); break;
    case 3: check<auv_msgs_FaultCommand>(in); break;
    case 4: check<auv_msgs_ControllerStatus>(in); break;
    case 5: check<auv_msgs_HealthStatus>(in); break;
  }
  return 0;
}
