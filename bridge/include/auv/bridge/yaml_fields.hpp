#pragma once
/// Reads any struct with a visit_fields list (io::Field) from a YAML mapping: the bridge's own
/// config, the mock's, and the protocol and link sections the devices define. Errors name the
/// file, the dotted key and the reason (io::ConfigError); keys the list does not have are refused.
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <type_traits>

#include <yaml-cpp/yaml.h>

#include "auv/core/scenario.hpp"
#include "auv/io/config.hpp"
#include "auv/io/config_fields.hpp"

namespace auv::bridge {

/// "within [500, 2500] µs": what a field's range allows.
std::string allowed_text(const io::Field& f);

/// A visitor reading the leaves of one mapping.
class YamlFieldReader {
 public:
  /// map: the mapping; file names it in errors; path is its dotted key ("device", "device.link.udp").
  YamlFieldReader(const YAML::Node& map, std::string file, std::string path)
      : map_(map), file_(std::move(file)), path_(std::move(path)) {
    if (!map_.IsMap()) fail(path_.empty() ? "(top level)" : path_, "expected a mapping of keys to values");
  }

  /// A leaf: a number, whole number, bool, string, enum (with enum_names) or optional of one.
  template <class T>
  void field(const io::Field& f, T& out) {
    known_.insert(f.key);
    const YAML::Node n = map_[f.key];
    const std::string k = key(f.key);
    if (!n) {
      if (f.required) fail(k, std::string("missing: ") + f.doc);
      return;
    }
    if (n.IsNull()) fail(k, "has no value (a key needs one; is the file cut short?)");
    read(n, k, f, out);
  }

  /// A nested mapping whose fields body() visits on this same reader (io's convention); absent:
  /// the defaults stay.
  template <class Body>
  void section(const char* name, const char*, Body&& body) {
    known_.insert(name);
    const YAML::Node n = map_[name];
    if (!n) return;
    const std::string k = key(name);
    if (!n.IsMap()) fail(k, "expected a mapping of keys to values");
    YAML::Node outer_map = map_;
    std::string outer_path = path_;
    std::set<std::string> outer_known;
    outer_known.swap(known_);
    map_.reset(n);
    path_ = k;
    body();
    refuse_unknown();
    map_.reset(outer_map);
    path_ = outer_path;
    known_.swap(outer_known);
  }

  /// Refuses keys the field list does not have (a typo is an error, not a silent default).
  void refuse_unknown(const std::set<std::string>& also_allowed = {}) const {
    for (const auto& kv : map_) {
      const std::string k = kv.first.Scalar();
      if (!known_.count(k) && !also_allowed.count(k)) fail(key(k), "unknown key");
    }
  }

  /// The dotted key of a child.
  std::string key(const std::string& child) const { return path_.empty() ? child : path_ + "." + child; }
  /// The file read.
  const std::string& file() const { return file_; }
  /// Throws io::ConfigError(file, key, reason).
  [[noreturn]] void fail(const std::string& k, const std::string& reason) const {
    throw io::ConfigError(file_, k, reason);
  }

 private:
  double number(const YAML::Node& n, const std::string& k) const {
    if (!n.IsScalar()) fail(k, "expected a number");
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(k, "expected a number, got '" + n.Scalar() + "'");
    }
    if (!std::isfinite(v)) fail(k, "must be a finite number, got '" + n.Scalar() + "'");
    return v;
  }
  double in_range(const YAML::Node& n, const std::string& k, const io::Field& f) const {
    const double v = number(n, k);
    if (!f.range.contains(v)) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.10g", v);
      fail(k, "must be " + allowed_text(f) + ", got " + buf);
    }
    return v;
  }
  void read(const YAML::Node& n, const std::string& k, const io::Field& f, double& out) const {
    out = in_range(n, k, f);
  }
  template <class I, std::enable_if_t<std::is_integral_v<I> && !std::is_same_v<I, bool>, int> = 0>
  void read(const YAML::Node& n, const std::string& k, const io::Field& f, I& out) const {
    const double v = in_range(n, k, f);
    if (v != std::floor(v) || v < static_cast<double>(std::numeric_limits<I>::min()) ||
        v > static_cast<double>(std::numeric_limits<I>::max()))
      fail(k, "expected a whole number");
    out = static_cast<I>(v);
  }
  void read(const YAML::Node& n, const std::string& k, const io::Field&, bool& out) const {
    try {
      out = n.as<bool>();
    } catch (const YAML::Exception&) {
      fail(k, "expected true or false");
    }
  }
  void read(const YAML::Node& n, const std::string& k, const io::Field&, std::string& out) const {
    if (!n.IsScalar()) fail(k, "expected a string");
    out = n.Scalar();
  }
  template <class E, std::enable_if_t<std::is_enum_v<E>, int> = 0>
  void read(const YAML::Node& n, const std::string& k, const io::Field&, E& out) const {
    std::string names;
    for (const auto& e : enum_names(E{})) {
      if (n.IsScalar() && n.Scalar() == e.name) {
        out = e.value;
        return;
      }
      names += (names.empty() ? "" : ", ") + std::string(e.name);
    }
    fail(k, "expected one of " + names + (n.IsScalar() ? ", got '" + n.Scalar() + "'" : ""));
  }
  /// A fixed-length list (e.g. one value per thruster): exactly N elements, each checked like a leaf.
  template <class T, std::size_t N>
  void read(const YAML::Node& n, const std::string& k, const io::Field& f, std::array<T, N>& out) const {
    if (!n.IsSequence() || n.size() != N) fail(k, "expected a list of " + std::to_string(N) + " values");
    std::array<T, N> v{};
    for (std::size_t i = 0; i < N; ++i) read(n[i], k + "[" + std::to_string(i) + "]", f, v[i]);
    out = v;
  }
  template <class T>
  void read(const YAML::Node& n, const std::string& k, const io::Field& f, std::optional<T>& out) const {
    T v{};
    read(n, k, f, v);
    out = v;
  }

  YAML::Node map_;
  std::string file_, path_;
  std::set<std::string> known_;
};

/// Reads a struct's field list from a mapping and refuses unknown keys (also_allowed: keys read elsewhere).
template <class T>
void read_fields(const YAML::Node& map, const std::string& file, const std::string& path, T& out,
                 const std::set<std::string>& also_allowed = {}) {
  YamlFieldReader r(map, file, path);
  visit_fields(r, out);
  r.refuse_unknown(also_allowed);
}

}  // namespace auv::bridge
