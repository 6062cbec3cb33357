#pragma once
/// JSON for every IDL type, driven by its one description (msg_fields.hpp): the JSON Schema of a
/// type and the JSON text of a core sample. MCAP recordings and the Foxglove live view both use
/// them, so a viewer plots any field without the project's IDL. No DDS here: only the table.
///
/// The encoding: one object per message, one member per IDL field, in IDL order, named as in the
/// IDL. Numbers in their shortest round-trip form; integers as integers; enums as their names;
/// arrays as arrays; an optional value that is absent is null (its `*_valid` wire flag is not a
/// field of its own); a non-finite number (never in a validated sample) is null.
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string_view>
#include <string>
#include <type_traits>

#include "auv/dds/msg_fields.hpp"
#include "auv/io/json.hpp"

namespace auv::dds {

/// The IDL module the types live in: schema names are "<module>::<type>".
inline constexpr const char* kIdlModule = "auv_msgs";

/// The schema name of Msg: "auv_msgs::VehicleState".
template <class Msg>
std::string schema_name() {
  return std::string(kIdlModule) + "::" + MsgDesc<Msg>::kName;
}

namespace json_detail {

/// Appends s as a JSON string (quotes and escapes).
inline void append_string(std::string& b, std::string_view s) { io::json::append_quoted(b, s); }

/// Appends one number: shortest round-trip for doubles, null when not finite.
template <class T>
void append_number(std::string& b, T v) {
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(v)) {
      b += "null";
      return;
    }
  }
  char tmp[32];
  const auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
  b.append(tmp, static_cast<std::size_t>(r.ptr - tmp));
}

/// Appends the JSON of one core value whose wire type is W.
template <class W, class C>
void append_value(std::string& b, const C& c) {
  if constexpr (detail::IsOptional<C>::value) {
    if (c) append_value<W>(b, *c);
    else b += "null";
  } else if constexpr (std::is_same_v<C, std::string>) {
    append_string(b, c);
  } else if constexpr (std::is_enum_v<C>) {
    append_string(b, EnumNames<C>::name(c));
  } else if constexpr (std::is_same_v<C, bool>) {
    b += c ? "true" : "false";
  } else if constexpr (std::is_arithmetic_v<C>) {
    append_number(b, c);
  } else if constexpr (detail::IsStdArray<C>::value) {
    b += '[';
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (i) b += ',';
      if constexpr (std::is_same_v<typename C::value_type, bool>) b += c[i] ? "true" : "false";
      else append_number(b, c[i]);
    }
    b += ']';
  } else {  // a fixed-size Eigen vector
    b += '[';
    for (Eigen::Index i = 0; i < c.size(); ++i) {
      if (i) b += ',';
      append_number(b, c[i]);
    }
    b += ']';
  }
}

/// T itself, or the T of std::optional<T>.
template <class T>
struct Unoptional {
  using type = T;
};
template <class T>
struct Unoptional<std::optional<T>> {
  using type = T;
};

/// The JSON Schema type word of a wire scalar W.
template <class W>
const char* scalar_type() {
  if constexpr (std::is_same_v<W, bool>) return "boolean";
  else if constexpr (std::is_integral_v<W>) return "integer";
  else return "number";
}

/// The JSON Schema of one field (wire type W, core type C without its optional).
template <class W, class C>
std::string field_schema(const char* unit, bool optional) {
  std::string b = "{";
  auto type = [&](const char* t) {
    b += "\"type\":";
    if (optional) {
      b += "[\"";
      b += t;
      b += "\",\"null\"]";
    } else {
      b += '"';
      b += t;
      b += '"';
    }
  };
  using E = std::remove_all_extents_t<W>;
  if constexpr (std::is_same_v<E, char>) {
    type("string");
  } else if constexpr (std::is_enum_v<W>) {
    type("string");
    b += ",\"enum\":[";
    for (int i = 0; i < EnumNames<C>::kCount; ++i) {
      if (i) b += ',';
      append_string(b, EnumNames<C>::name(static_cast<C>(i)));
    }
    b += ']';
  } else if constexpr (std::is_array_v<W>) {
    type("array");
    b += ",\"items\":{\"type\":\"";
    b += scalar_type<E>();
    b += "\"},\"minItems\":" + std::to_string(std::extent_v<W>) + ",\"maxItems\":" + std::to_string(std::extent_v<W>);
  } else {
    type(scalar_type<W>());
  }
  if (unit && *unit) {
    b += ",\"description\":";
    append_string(b, std::string("unit: ") + unit);
  }
  return b + '}';
}

/// Reads one number of type T (exactly, from its text); null is NaN for a floating type.
template <class T>
bool read_number(const io::json::Value& v, T* out) {
  if constexpr (std::is_floating_point_v<T>) {
    if (v.type == io::json::Value::Type::kNull) {
      *out = std::numeric_limits<T>::quiet_NaN();  // what the encoder wrote for a non-finite value
      return true;
    }
    if (v.type != io::json::Value::Type::kNumber) return false;
    const auto r = std::from_chars(v.string.data(), v.string.data() + v.string.size(), *out);
    return r.ec == std::errc() && r.ptr == v.string.data() + v.string.size();
  } else {
    return v.as_int(out);
  }
}

/// Reads the core value c from v; false when v does not have c's shape.
template <class C>
bool read_value(const io::json::Value& v, C& c) {
  using T = io::json::Value::Type;
  if constexpr (detail::IsOptional<C>::value) {
    if (v.type == T::kNull) {
      c.reset();
      return true;
    }
    return read_value(v, c.emplace());
  } else if constexpr (std::is_same_v<C, std::string>) {
    if (v.type != T::kString) return false;
    c = v.string;
    return true;
  } else if constexpr (std::is_enum_v<C>) {
    if (v.type != T::kString) return false;
    for (int i = 0; i < EnumNames<C>::kCount; ++i)
      if (v.string == EnumNames<C>::name(static_cast<C>(i))) {
        c = static_cast<C>(i);
        return true;
      }
    return false;
  } else if constexpr (std::is_same_v<C, bool>) {
    if (v.type != T::kBool) return false;
    c = v.boolean;
    return true;
  } else if constexpr (std::is_arithmetic_v<C>) {
    return read_number(v, &c);
  } else if constexpr (detail::IsStdArray<C>::value) {
    if (v.type != T::kArray || v.array.size() != c.size()) return false;
    for (std::size_t i = 0; i < c.size(); ++i)
      if (!read_value(v.array[i], c[i])) return false;
    return true;
  } else {  // a fixed-size Eigen vector
    if (v.type != T::kArray || v.array.size() != static_cast<std::size_t>(c.size())) return false;
    for (Eigen::Index i = 0; i < c.size(); ++i)
      if (!read_number(v.array[static_cast<std::size_t>(i)], &c[i])) return false;
    return true;
  }
}

}  // namespace json_detail

/// Appends the JSON object of sample s (type Msg) to out.
template <class Msg>
void append_json(std::string& out, const typename MsgDesc<Msg>::Sample& s) {
  out += '{';
  bool first = true;
  for_each_field<Msg>([&](const auto& f) {
    using F = std::decay_t<decltype(f)>;
    if (!first) out += ',';
    first = false;
    json_detail::append_string(out, f.name);
    out += ':';
    json_detail::append_value<typename F::Wire>(out, f.core(s));
  });
  out += '}';
}

/// The JSON object of sample s.
template <class Msg>
std::string to_json(const typename MsgDesc<Msg>::Sample& s) {
  std::string out;
  append_json<Msg>(out, s);
  return out;
}

/// JSON object → core sample, through the table, then the table's own validation (decode()), so a
/// recorded message is held to what a DDS sample is. Empty, with *reason ("<Type>: <field> <why>"),
/// when a field is missing, has the wrong shape, or is refused.
template <class Msg>
std::optional<typename MsgDesc<Msg>::Sample> from_json(const io::json::Value& v, std::string* reason) {
  using D = MsgDesc<Msg>;
  typename D::Sample s;
  std::string why;
  if (v.type != io::json::Value::Type::kObject) why = "not a JSON object";
  for_each_field<Msg>([&](const auto& f) {
    if (!why.empty()) return;
    const io::json::Value* m = v.get(f.name);
    if (!m) why = std::string("no field ") + f.name;
    else if (!json_detail::read_value(*m, f.core(s))) why = std::string(f.name) + " has the wrong type or size";
  });
  if (why.empty()) return decode(encode<Msg>(s), reason);
  if (reason) *reason = std::string(D::kName) + ": " + why;
  return std::nullopt;
}

/// The JSON Schema (draft 2020-12) of Msg's JSON objects: every field required, in IDL order.
template <class Msg>
std::string json_schema() {
  using D = MsgDesc<Msg>;
  std::string props, required;
  for_each_field<Msg>([&](const auto& f) {
    using F = std::decay_t<decltype(f)>;
    using C = std::decay_t<decltype(f.core(std::declval<typename D::Sample&>()))>;
    using Core = typename json_detail::Unoptional<C>::type;
    if (!props.empty()) {
      props += ',';
      required += ',';
    }
    json_detail::append_string(props, f.name);
    props += ':';
    props += json_detail::field_schema<typename F::Wire, Core>(f.unit, f.present != nullptr);
    json_detail::append_string(required, f.name);
  });
  std::string b = "{\"$schema\":\"https://json-schema.org/draft/2020-12/schema\",\"title\":";
  json_detail::append_string(b, schema_name<Msg>());
  b += ",\"type\":\"object\",\"properties\":{" + props + "},\"required\":[" + required + "]}";
  return b;
}

}  // namespace auv::dds
