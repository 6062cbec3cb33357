#pragma once
/// A minimal strict JSON (RFC 8259) reader, with a nesting depth and size limit, and the string
/// escaper: the Foxglove server's client ops, and recorded messages read back (msg_json.hpp).
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace auv::io::json {

/// A parsed value. Objects keep their members in order (duplicate keys: the first one wins in get()).
struct Value {
  enum class Type { kNull, kBool, kNumber, kString, kArray, kObject };
  Type type = Type::kNull;
  bool boolean = false;
  double number = 0.0;
  std::string string;  ///< a string's text; a number's own text (exact integers: see as_int)
  std::vector<Value> array;
  std::vector<std::pair<std::string, Value>> object;

  /// The member named key of an object, or null when this is not an object or has no such key.
  const Value* get(std::string_view key) const;
  /// An integer number in [0, 2^32) into *out; false otherwise.
  bool as_u32(std::uint32_t* out) const;
  /// A number written as an integer that fits T exactly into *out (from its text, no rounding); false otherwise.
  template <class T>
  bool as_int(T* out) const;
};

/// Limits of parse().
struct Limits {
  std::size_t max_depth = 32;        ///< nested arrays/objects
  std::size_t max_bytes = 1u << 20;  ///< text length
};

/// Parses one JSON text (whitespace around it allowed, nothing else). nullopt and *error (with
/// the byte offset) on a syntax error or a limit.
std::optional<Value> parse(std::string_view text, std::string* error, const Limits& limits = {});

/// text as a quoted JSON string ("", \\, control characters escaped; UTF-8 passed through, a byte
/// that is not part of a UTF-8 character written as U+FFFD so a WebSocket text frame stays valid).
std::string quote(std::string_view text);
/// Appends quote(text) to out.
void append_quoted(std::string& out, std::string_view text);

template <class T>
bool Value::as_int(T* out) const {
  if (type != Type::kNumber) return false;
  const char* b = string.data();
  const char* e = b + string.size();
  T v{};
  const auto r = std::from_chars(b, e, v);
  if (r.ec != std::errc() || r.ptr != e) return false;  // a fraction, an exponent, or out of range
  *out = v;
  return true;
}

}  // namespace auv::io::json
