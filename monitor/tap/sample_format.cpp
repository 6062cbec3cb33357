#include "sample_format.hpp"

#include <cstring>

#include <spdlog/fmt/fmt.h>

#include "auv/dds/conversion.hpp"
#include "auv/node/runtime.hpp"

namespace auv::tap {
namespace {

// Wall-clock age of a stamp (same host, or hosts with synchronised clocks).
std::string age(std::int64_t stamp_ns) {
  if (stamp_ns <= 0) return "n/a";  // writer left it unset
  return fmt::format("{:.2f}ms", static_cast<double>(node::wall_ns() - stamp_ns) / 1e6);
}

// A wire value as it arrived: enums straight off the wire may hold any value, so name the known ones
// and print the rest as ?N; a bounded string is printed up to its capacity even without a terminator.
template <class Core, class W>
std::string show(const W& w) {
  using B = std::remove_all_extents_t<W>;
  if constexpr (std::is_same_v<B, char>) {
    return fmt::format("\"{}\"", std::string(w, strnlen(w, sizeof w)));
  } else if constexpr (std::is_array_v<W> && std::is_same_v<B, bool>) {
    std::string s = "[";
    for (bool b : w) s += b ? '1' : '0';
    return s + "]";
  } else if constexpr (std::is_array_v<W> && std::is_integral_v<B>) {
    std::string s = "[";  // device codes and counts: whole numbers (a precision is a format error for them)
    for (std::size_t i = 0; i < std::extent_v<W>; ++i) s += fmt::format("{}{}", i ? "," : "", w[i]);
    return s + "]";
  } else if constexpr (std::is_array_v<W>) {
    std::string s = "[";
    for (std::size_t i = 0; i < std::extent_v<W>; ++i) s += fmt::format("{}{:.4g}", i ? "," : "", w[i]);
    return s + "]";
  } else if constexpr (std::is_enum_v<W>) {
    const std::int32_t v = dds::raw_enum(w);
    if (v < 0 || v >= dds::EnumNames<Core>::kCount) return fmt::format("?{}", v);
    return dds::EnumNames<Core>::name(static_cast<Core>(v));
  } else if constexpr (std::is_same_v<W, bool>) {
    return w ? "true" : "false";
  } else {
    return fmt::format("{}", w);
  }
}

// " INVALID(reason)" when the stack's own conversion refuses the sample, else "".
template <class M>
std::string verdict(const M& m) {
  std::string why;
  return dds::from_msg(m, &why) ? std::string() : " INVALID(" + why + ")";
}

// "<Type> label=value …" from the type's description, then the verdict.
template <class Msg>
std::string format_wire(const Msg& m) {
  using Sample = typename dds::MsgDesc<Msg>::Sample;
  std::string s = dds::MsgDesc<Msg>::kName;
  dds::for_each_field<Msg>([&](const auto& f) {
    using F = std::decay_t<decltype(f)>;
    using Core = std::decay_t<decltype(f.core(std::declval<Sample&>()))>;
    const auto& w = m.*(f.member);
    std::string v;
    if (f.present && !(m.*(f.present))) {
      v = "n/a";
    } else if constexpr (std::is_integral_v<typename F::Wire>) {
      switch (f.tap_style) {
        case dds::TapStyle::kHidden: return;
        case dds::TapStyle::kAge: v = age(static_cast<std::int64_t>(w)); break;
        case dds::TapStyle::kOutOf: v = fmt::format("{}/{}", w, m.*(f.of)); break;
        case dds::TapStyle::kZeroAll: v = w == 0 ? std::string("all") : show<Core>(w); break;
        case dds::TapStyle::kAlarms:
          v = fmt::format("0x{:x}[{}]", w, dds::alarm_names(static_cast<std::uint32_t>(w)));
          break;
        case dds::TapStyle::kValue: v = show<Core>(w); break;
      }
    } else {
      if (f.tap_style == dds::TapStyle::kHidden) return;
      v = show<Core>(w);
    }
    s += fmt::format(" {}={}", f.tap_label(), v);
  });
  return s + verdict(m);
}

}  // namespace

std::string format_sample(const auv_msgs_VehicleState& m) { return format_wire(m); }
std::string format_sample(const auv_msgs_ThrusterCommand& m) { return format_wire(m); }
std::string format_sample(const auv_msgs_ThrusterStatus& m) { return format_wire(m); }
std::string format_sample(const auv_msgs_FaultCommand& m) { return format_wire(m); }
std::string format_sample(const auv_msgs_ControllerStatus& m) { return format_wire(m); }
std::string format_sample(const auv_msgs_HealthStatus& m) { return format_wire(m); }

}  // namespace auv::tap
